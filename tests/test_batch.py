"""The batched path: many robots in one compiled call give bitwise the Results of `simulate`.

Every comparison is against :func:`bipedlab.simulate` run one by one on the same jobs, field by
field with ``np.array_equal`` (no tolerance): the batch runs the same compiled ``drive`` on
each robot's own memory, so nothing may differ but ``wall_time``.
"""

from __future__ import annotations

import dataclasses

import numba
import numpy as np
import pytest

from bipedlab import models, simulate
from bipedlab.control import AbstractController, ComputedTorque
from bipedlab.scenario import Scenario
from bipedlab.sim import Status
from bipedlab.sim.batch import simulate_batch, simulate_jobs

SERIES = ("t", "theta", "dtheta", "tau", "reference", "reference_rate", "error", "internal", "stance",
          "step", "foot", "reaction")  # fmt: skip


def assert_same(a, b):
    assert a.status == b.status
    for name in SERIES:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=True), name
    assert a.events == b.events
    assert len(a.impacts) == len(b.impacts)
    for i, j in zip(a.impacts, b.impacts, strict=True):
        for f in dataclasses.fields(i):
            u, v = getattr(i, f.name), getattr(j, f.name)
            assert np.array_equal(u, v, equal_nan=True), f.name
    assert a.internal_names == b.internal_names
    assert a.settings == b.settings
    assert a.n_function_evaluations == b.n_function_evaluations


def job(scenario: Scenario, **extra):
    plant, ctrl, kwargs = scenario.build()
    kwargs.update(extra)
    return plant, ctrl, kwargs


@pytest.fixture(scope="module")
def mixed_jobs():
    """Three controller kinds, falls and completed runs, noise, stairs, and a run long enough
    (22 steps, ~12 s > the 4096-sample first log) that its buffers grow mid-run."""
    return [
        job(Scenario(steps=3)),
        job(Scenario(controller="pd", steps=3)),  # the literal PD gains at 2 ms: unstable
        job(Scenario(controller="smc", steps=3)),
        job(Scenario(steps=3, uncertainty=0.3, pattern="random", seed=5), torque_noise=2.0),
        job(Scenario(steps=3, uncertainty=2.0, pattern="heavy")),
        job(Scenario(steps=2, terrain="stairs"), measurement_noise=(1e-3, 1e-2), seed=11),
        job(Scenario(steps=22)),
        job(Scenario(duration=0.4)),
    ]


@pytest.fixture(scope="module")
def one_by_one(mixed_jobs):
    return [simulate(p, c, **kw) for p, c, kw in mixed_jobs]


def test_batch_equals_simulate_one_by_one(mixed_jobs, one_by_one):
    batched = simulate_jobs(mixed_jobs)
    assert len(batched) == len(one_by_one)
    for a, b in zip(one_by_one, batched, strict=True):
        assert_same(a, b)
    # The jobs cover what the test claims: several outcomes, a grown log, several kinds.
    statuses = {r.status for r in batched}
    assert any(s.success for s in statuses) and any(not s.success for s in statuses), statuses
    assert Status.COMPLETED_DURATION in statuses
    assert max(r.t.size for r in batched) > 4096
    assert len({type(c).__name__ for _, c, _ in mixed_jobs}) == 3


def test_thread_count_does_not_change_results(mixed_jobs, one_by_one):
    for a, b in zip(one_by_one, simulate_jobs(mixed_jobs, threads=1), strict=True):
        assert_same(a, b)


def test_simulate_batch_per_robot_initial_and_seed():
    m = models.get("tzafestas-small")
    plants = [m, m.perturbed(mass=1.2), m.perturbed(inertia=0.8)]
    ctrls = [ComputedTorque(m, [0.0, 0.25, 0.25, 0.2], bandwidth=b) for b in (25.0, 30.0, 25.0)]
    th0 = np.array([-0.25, -0.25, 0.0, -0.25, -0.45])
    rates = ([1.4, 1.4, 0, 0, 0], [1.3, 1.3, 0, 0, 0], [0.0] * 5)
    initials = [(th0, np.array(v)) for v in rates]
    common = dict(steps=3, duration=2.0, mu=None, contact="record", torque_noise=0.5)
    batched = simulate_batch(plants, ctrls, initial=initials, seed=[1, 2, 3], **common)
    for p, c, x0, s, b in zip(plants, ctrls, initials, [1, 2, 3], batched, strict=True):
        assert_same(simulate(p, c, initial=x0, seed=s, **common), b)
    # One initial state and one seed for all robots.
    shared = simulate_batch(plants[:2], ctrls[:2], initial=initials[0], seed=4, **common)
    assert_same(simulate(plants[1], ctrls[1], initial=initials[0], seed=4, **common), shared[1])
    # The same controller object twice: each run starts from its reset state.
    twice = simulate_batch([m, m], [ctrls[0], ctrls[0]], initial=initials[0], seed=9, **common)
    assert_same(twice[0], twice[1])


class Hold(AbstractController):
    n_inputs = 4

    def compute(self, measurement):
        return np.zeros(4)


def test_bad_batches_are_refused_with_the_field_named():
    m = models.get("tzafestas-small")
    ct = ComputedTorque(m, [0.0, 0.25, 0.25, 0.2], bandwidth=25.0)
    x0 = (np.array([-0.25, -0.25, 0.0, -0.25, -0.45]), np.zeros(5))
    with pytest.raises(ValueError, match="use bipedlab.simulate"):
        simulate_batch([m, m], [ct, Hold()], initial=x0, steps=2)
    with pytest.raises(ValueError, match="2 plants but 1 controllers"):
        simulate_batch([m, m], [ct], initial=x0, steps=2)
    with pytest.raises(ValueError, match="plants is empty"):
        simulate_batch([], [], initial=x0, steps=2)
    with pytest.raises(ValueError, match="initial has 3 entries for 2 robots"):
        simulate_batch([m, m], [ct, ct], initial=[x0, x0, x0], steps=2)
    with pytest.raises(ValueError, match="seed has 1 entries for 2 robots"):
        simulate_batch([m, m], [ct, ct], initial=x0, seed=[1], steps=2)
    with pytest.raises(ValueError, match=r"robot 1: substep \(0.01 s\) must not exceed"):
        simulate_jobs([(m, ct, dict(initial=x0, steps=2)), (m, ct, dict(initial=x0, steps=2, substep=0.01))])
    with pytest.raises(ValueError, match="threads must be an integer in 1.."):
        simulate_batch([m], [ct], initial=x0, steps=2, threads=numba.config.NUMBA_NUM_THREADS + 1)
    with pytest.raises(ValueError, match="python_loop is for simulate"):
        simulate_batch([m], [ct], initial=x0, steps=2, python_loop=True)
    with pytest.raises(ValueError, match="job 0 must be"):
        simulate_jobs([(m, ct)])
    yang = models.get("yang-kneeless")
    from bipedlab.control import JointPD

    pd = JointPD(yang, np.zeros(yang.n_inputs), bandwidth=5.0)
    with pytest.raises(ValueError, match="robot 1: model 'yang-kneeless' .* another structure"):
        yang_job = (yang, pd, dict(initial=(np.zeros(3), np.zeros(3)), duration=0.1, exchange=None))
        simulate_jobs([(m, ct, dict(initial=x0, steps=2)), yang_job])


def test_sweep_simulate_many_batches_compiled_jobs_and_the_rest_alone(monkeypatch, mixed_jobs, one_by_one):
    """The runner's seam: compiled jobs go through one advance_batch call (per structure), a
    Python controller and a refused job do not, and every outcome is simulate's."""
    import bipedlab.sim.batch as B
    from bipedlab.sweep import runner

    calls = []
    real = B.advance_batch

    def spy(runs, **kw):
        calls.append(len(runs))
        return real(runs, **kw)

    monkeypatch.setattr(B, "advance_batch", spy)
    m = models.get("tzafestas-small")
    x0 = (np.array([-0.25, -0.25, 0.0, -0.25, -0.45]), np.zeros(5))
    python_job = (m, Hold(), dict(initial=x0, duration=0.05, exchange=None))
    bad_job = (m, ComputedTorque(m, np.zeros(4), bandwidth=5.0), dict(initial=x0, steps=2, substep=0.01))
    jobs = [*mixed_jobs[:3], python_job, bad_job, *mixed_jobs[3:]]
    out = runner.simulate_many(jobs)
    assert calls == [len(mixed_jobs)]
    assert len(out) == len(jobs) and all(wall >= 0 for _, wall in out)
    results = [r for r, _ in out]
    for a, b in zip(one_by_one, results[:3] + results[5:], strict=True):
        assert_same(a, b)
    assert_same(simulate(python_job[0], python_job[1], **python_job[2]), results[3])
    assert isinstance(results[4], ValueError) and "substep" in str(results[4])


def test_advance_batch_refuses_a_run_that_has_already_run():
    from bipedlab.sim.batch import advance_batch
    from bipedlab.sim.simulate import prepare

    m = models.get("tzafestas-small")
    ct = ComputedTorque(m, [0.0, 0.25, 0.25, 0.2], bandwidth=25.0)
    run = prepare(m, ct, initial=(np.array([-0.25, -0.25, 0.0, -0.25, -0.45]), np.zeros(5)), steps=1)
    run.advance()
    with pytest.raises(ValueError, match="robot 0: advance_batch takes freshly prepared runs"):
        advance_batch([run])


def same_metrics(a: dict, b: dict) -> bool:
    """The same keys and values, floats bit for bit (NaN included), the same types."""
    if a.keys() != b.keys():
        return False
    for k in a:
        x, y = a[k], b[k]
        if type(x) is not type(y):
            return False
        if isinstance(x, float) and np.float64(x).tobytes() != np.float64(y).tobytes():
            return False
        if not isinstance(x, float) and x != y:
            return False
    return True


@pytest.mark.parametrize("lanes", [False, True])
def test_row_path_metrics_equal_the_results_metrics(mixed_jobs, lanes):
    """PreparedRun.metrics (the sweep's row, no Result built) is finish().metrics() bit for bit
    on falls, completed runs, noise, stairs, a grown log, a duration run, and without impacts."""
    from bipedlab.sim.batch import advance_batch
    from bipedlab.sim.simulate import prepare

    m = models.get("tzafestas-small")
    x0 = (np.array([-0.25, -0.25, 0.0, -0.25, -0.45]), np.zeros(5))
    no_impacts = (m, ComputedTorque(m, [0.0, 0.25, 0.25, 0.2], bandwidth=25.0),
                  dict(initial=x0, duration=0.1, exchange=None))  # fmt: skip
    jobs = [*mixed_jobs, no_impacts]
    runs = [prepare(p, c, **kw) for p, c, kw in jobs]
    advance_batch(runs, lanes=lanes)
    rows = [r.metrics() for r in runs]
    results = [r.finish() for r in runs]
    for row, res in zip(rows, results, strict=True):
        assert same_metrics(row, res.metrics()), (row, res.metrics())
    assert results[-1].n_steps == 0 and rows[-1]["mean_speed"] == 0.0
    # Alone (simulate's path, the run's own buffers) as well.
    run = prepare(*jobs[3][:2], **jobs[3][2])
    run.advance()
    assert same_metrics(run.metrics(), run.finish().metrics())


@pytest.mark.parametrize("lanes", [False, True])
def test_a_kept_workspace_gives_the_fresh_buffers_results(mixed_jobs, lanes):
    """advance_batch in a Workspace whose buffers hold garbage (NaN: an earlier batch's data)
    gives the Results of fresh zeroed buffers, batch after batch; the noise stays zero."""
    from bipedlab.sim.batch import Workspace, advance_batch
    from bipedlab.sim.simulate import prepare

    jobs = [j for j in mixed_jobs if "torque_noise" not in j[2] and "measurement_noise" not in j[2]]
    fresh = [prepare(p, c, **kw) for p, c, kw in jobs]
    advance_batch(fresh, lanes=lanes)
    expected = [r.finish() for r in fresh]
    ws = Workspace()
    for _ in range(2):
        runs = [prepare(p, c, **kw) for p, c, kw in jobs]
        advance_batch(runs, lanes=lanes, workspace=ws)
        for a, r in zip(expected, runs, strict=True):
            assert_same(a, r.finish())
        assert ws.nbytes > 0
        assert len(ws._parts) == (3 if lanes else 1)  # lanes: one call per log width
        for part in ws._parts.values():
            for name, buf in part._buffers.items():
                if name.startswith("noise"):
                    assert not buf.any(), name
                else:
                    buf.fill(np.nan)
    # A noisy batch copies its drawn noise and leaves the kept zeros alone.
    runs = [prepare(p, c, **kw) for p, c, kw in mixed_jobs]
    advance_batch(runs, lanes=lanes, workspace=ws)
    for a, r in zip(simulate_jobs(mixed_jobs, lanes=lanes), runs, strict=True):
        assert_same(a, r.finish())
    assert not any(p._buffers["noise_tau"].any() for p in ws._parts.values() if "noise_tau" in p._buffers)


def test_prepared_buffers_are_made_on_first_use():
    """A batch never makes a run's own log; a noise-free run reads shared zeros; a noisy run
    draws its noise at the first use, the same stream as simulate's."""
    from bipedlab.sim.simulate import prepare

    m = models.get("tzafestas-small")
    x0 = (np.array([-0.25, -0.25, 0.0, -0.25, -0.45]), np.zeros(5))
    ct = ComputedTorque(m, [0.0, 0.25, 0.25, 0.2], bandwidth=25.0)
    run = prepare(m, ct, initial=x0, steps=1)
    assert not {"Lg", "Ev", "Im", "noise_meas", "noise_tau"} & set(vars(run))
    assert run.Lg.shape == run.shapes["Lg"] and not run.Ev.any() and not run.noisy
    other = prepare(m, ct, initial=x0, steps=1)
    assert other.noise_tau is run.noise_tau and not run.noise_tau.any()
    with pytest.raises(AttributeError, match="no attribute 'nonsense'"):
        run.nonsense  # noqa: B018
    noisy = prepare(m, ct, initial=x0, steps=1, torque_noise=1.0, seed=3)
    again = prepare(m, ct, initial=x0, steps=1, torque_noise=1.0, seed=3)
    assert noisy.noisy and np.array_equal(noisy.noise_tau, again.noise_tau) and noisy.noise_tau.any()
    draws = np.random.Generator(np.random.PCG64(np.random.SeedSequence(3))).random(noisy.shapes["noise_tau"])
    assert np.array_equal(noisy.noise_tau, (draws * 2.0 - 1.0) * 1.0)


def test_sweep_simulate_many_metrics_are_the_results_metrics(mixed_jobs):
    from bipedlab.sweep import runner

    rows = runner.simulate_many(mixed_jobs, lanes=True, metrics=True)
    results = runner.simulate_many(mixed_jobs, lanes=True)
    for (row, _), (res, _) in zip(rows, results, strict=True):
        assert same_metrics(row, res.metrics())


def test_sweep_simulate_many_keeps_each_structure_in_its_own_buffers(mixed_jobs, three_link_lanes):
    """Two model structures in one chunk are two batches, read together at the end: the kept
    workspace gives each its own buffers, and a second call reuses them."""
    from bipedlab.control import JointPD
    from bipedlab.sweep import runner

    yang = models.get("yang-kneeless")
    pd = JointPD(yang, np.zeros(yang.n_inputs), bandwidth=5.0)
    yang_job = (yang, pd, dict(initial=(np.zeros(3), np.zeros(3)), duration=0.3, exchange=None))
    jobs = [mixed_jobs[0], yang_job, mixed_jobs[4]]
    for lanes in (False, True):
        # Each structure alone, in fresh buffers.
        five = simulate_jobs([jobs[0], jobs[2]], lanes=lanes)
        expected = [five[0], *simulate_jobs([yang_job], lanes=lanes), five[1]]
        for _ in range(2):
            out = runner.simulate_many(jobs, lanes=lanes)
            for a, (b, _) in zip(expected, out, strict=True):
                assert_same(a, b)
            rows = runner.simulate_many(jobs, lanes=lanes, metrics=True)
            for a, (row, _) in zip(expected, rows, strict=True):
                assert same_metrics(row, a.metrics())


@pytest.mark.parametrize("text", ["0", "-3"])
def test_a_non_positive_numba_num_threads_is_named_on_the_c_core(monkeypatch, text):
    """numba refuses NUMBA_NUM_THREADS below 1 at its import; the C core's count read without numba
    names the variable (it said "threads must be an integer in 1..0, got 0" of threads never given)."""
    from bipedlab.sim import batch

    monkeypatch.setenv("NUMBA_NUM_THREADS", text)
    with pytest.raises(ValueError, match=rf"NUMBA_NUM_THREADS must be a positive integer, got '{text}'"):
        batch._thread_limit()
    monkeypatch.setenv("NUMBA_NUM_THREADS", "2")
    assert batch._thread_limit() == 2
