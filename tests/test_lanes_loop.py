"""The lane loop (``advance_batch(..., lanes=True)``): plants in SIMD lanes, the scalar loop's
monitors and events.

Against :func:`bipedlab.simulate` run one by one: the same statuses, sample counts, events and
impacts, and trajectories equal to rounding. The lane derivative pairs its operations
differently (FMA contraction in vector code) and takes the accepted state's sine and cosine
from a polynomial rather than libm, so per substep the two differ by an ulp or so; over a
stable closed loop of a few seconds that stays ~1e-11 rad (measured: theta 2.5e-13 over
3 steps, 1.1e-11 over 22 steps). The tolerances below leave two to three orders of magnitude
over that; a real error of the loop (a substep dropped, a monitor skipped, the wrong
torques) moves the states by far more.
"""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import models, simulate
from bipedlab.control import JointPD
from bipedlab.scenario import Scenario
from bipedlab.sim import Status
from bipedlab.sim._lanes_loop import X_NO_SCREEN
from bipedlab.sim.batch import _lane_key, advance_batch, simulate_batch, simulate_jobs
from bipedlab.sim.simulate import prepare
from test_batch import SERIES, assert_same, job, mixed_jobs  # noqa: F401, F811 (a fixture)

#: Largest differences accepted between a lane run and simulate() (see the module notes).
TOL = {"t": 1e-9, "theta": 1e-9, "dtheta": 1e-7, "tau": 1e-6, "reaction": 1e-6, "reference": 1e-9}


def assert_close(a, b):
    """b (lanes) equals a (simulate) to rounding: statuses, samples, events, impacts, series."""
    assert a.status == b.status, (a.status, b.status)
    assert a.t.size == b.t.size
    for name, tol in TOL.items():
        x, y = getattr(a, name), getattr(b, name)
        assert np.array_equal(np.isnan(x), np.isnan(y)), name
        diff = np.abs(np.nan_to_num(x) - np.nan_to_num(y))
        assert diff.max(initial=0.0) <= tol, (name, diff.max())
    for name in ("stance", "step"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert [(e.kind, e.step) for e in a.events] == [(e.kind, e.step) for e in b.events]
    for e, f in zip(a.events, b.events, strict=True):
        assert abs(e.time - f.time) <= TOL["t"] and abs(e.end_time - f.end_time) <= TOL["t"]
    assert len(a.impacts) == len(b.impacts)
    for i, j in zip(a.impacts, b.impacts, strict=True):
        assert abs(i.time - j.time) <= TOL["t"]
        assert np.allclose(i.dtheta_plus, j.dtheta_plus, rtol=0, atol=TOL["dtheta"])
        assert i.admissible == j.admissible


def _differs(a, b) -> bool:
    return any(not np.array_equal(getattr(a, s), getattr(b, s), equal_nan=True) for s in SERIES)


@pytest.fixture(scope="module")
def lane_jobs(mixed_jobs):  # noqa: F811 (the fixture imported above)
    """The batch tests' mix (three laws, falls, lift-off, slip, torque and measurement noise,
    stairs, a log grown mid-run, a duration run) and two runs the lanes cannot take."""
    return [
        *mixed_jobs,
        job(Scenario(steps=3), method="adaptive"),  # not RK4: the scalar loop
        job(Scenario(steps=3), substep=0.0003),  # 2 ms is not whole substeps: the scalar loop
    ]


@pytest.fixture(scope="module")
def one_by_one(lane_jobs):
    return [simulate(p, c, **kw) for p, c, kw in lane_jobs]


@pytest.fixture(scope="module")
def in_lanes(lane_jobs):
    return simulate_jobs(lane_jobs, lanes=True)


def test_lanes_agree_with_simulate_to_rounding(one_by_one, in_lanes):
    for a, b in zip(one_by_one, in_lanes, strict=True):
        assert_close(a, b)
    # The runs cover what the test claims: several outcomes, touchdowns, a grown log.
    statuses = {r.status for r in in_lanes}
    assert {Status.COMPLETED_STEPS, Status.COMPLETED_DURATION, Status.SLIPPED} <= statuses, statuses
    assert any(not s.success for s in statuses)
    assert max(r.t.size for r in in_lanes) > 4096
    assert sum(len(r.impacts) for r in in_lanes) >= 30


def test_the_lanes_change_the_arithmetic_of_the_runs_they_take(lane_jobs, one_by_one, in_lanes):
    """Not a no-op: the eligible runs differ from simulate at the last bits, the two runs the
    lanes cannot take (adaptive method, 2 ms not a whole number of substeps) are bitwise
    simulate's."""
    runs = [prepare(p, c, **kw) for p, c, kw in lane_jobs]
    eligible = [_lane_key(r) is not None for r in runs]
    assert eligible == [True] * 8 + [False, False]
    for ok, a, b in zip(eligible, one_by_one, in_lanes, strict=True):
        if ok and a.t.size > 50:
            assert _differs(a, b)
        elif not ok:
            assert_same(a, b)


def _walkers(count):
    m = models.get("tzafestas-small")
    plants = [m.perturbed(mass=1.0 + 0.03 * (i % 5), inertia=1.0 - 0.02 * (i % 3)) for i in range(count)]
    plant, ctrl, kwargs = Scenario(steps=2).build()
    kwargs.pop("initial", None)
    x0 = Scenario(steps=2).build()[2]["initial"]
    return plants, ctrl, x0, kwargs


def test_a_lane_result_does_not_depend_on_its_group_or_lane():
    """Robot 2 alone, as lane 2 of 8 and as lane 6 of 8 (other robots around it): bitwise the
    same Result. The lanes' arithmetic is elementwise; this is what makes a sweep's rows
    independent of how its runs are chunked and grouped."""
    plants, ctrl, x0, kw = _walkers(8)
    alone = simulate_batch([plants[2]], [ctrl], initial=x0, lanes=True, **kw)[0]
    grouped = simulate_batch(plants, [ctrl] * 8, initial=x0, lanes=True, **kw)
    order = [7, 0, 1, 3, 4, 5, 2, 6]
    moved = simulate_batch([plants[i] for i in order], [ctrl] * 8, initial=x0, lanes=True, **kw)
    assert alone.n_steps == 2
    assert_same(alone, grouped[2])
    assert_same(alone, moved[6])
    assert _differs(grouped[0], grouped[2])  # the group really held different robots


def test_a_group_may_hold_runs_of_any_length_and_the_rest_finish_alone():
    """Nine robots (a full group and one more), with runs of 1 to 3 steps: each as simulate."""
    plants, ctrl, x0, kw = _walkers(9)
    jobs = [(p, ctrl, {**kw, "initial": x0, "steps": 1 + i % 3}) for i, p in enumerate(plants)]
    for a, b in zip([simulate(p, c, **k) for p, c, k in jobs], simulate_jobs(jobs, lanes=True), strict=True):
        assert_close(a, b)
        assert b.status == Status.COMPLETED_STEPS


def test_the_screen_skips_only_what_the_replay_would_not_change(lane_jobs, in_lanes):
    """The lane loop skips the scalar replay of a sample whose substeps its vectorised screen
    finds clearly routine; with the screen switched off (every sample replayed), every Result is
    bitwise the same. The mix has touchdowns, arming, a slip, falls and stairs (not screened)."""
    runs = [prepare(p, c, **kw) for p, c, kw in lane_jobs]
    for r in runs:
        r.X[X_NO_SCREEN] = 1.0
    advance_batch(runs, lanes=True)
    for r, b in zip(runs, in_lanes, strict=True):
        assert_same(r.finish(), b)


def test_lanes_with_one_thread_or_two_give_the_same_results(lane_jobs, in_lanes):
    runs = [prepare(p, c, **kw) for p, c, kw in lane_jobs]
    advance_batch(runs, threads=1, lanes=True)
    for r, b in zip(runs, in_lanes, strict=True):
        assert_same(r.finish(), b)


def test_the_three_link_biped_runs_in_lanes_too(three_link_lanes):
    """The generated 3-link kernel (Yang's kneeless biped): joint PD holding the joints at zero
    from a moving start, no exchange; the lanes take it and agree with simulate."""
    m = models.get("yang-kneeless")
    pd = JointPD(m, np.zeros(m.n_inputs), bandwidth=8.0)
    kw = dict(initial=(np.zeros(3), np.array([0.4, -0.6, 0.3])), duration=0.5, exchange=None, mu=None,
              contact="record")  # fmt: skip
    assert _lane_key(prepare(m, pd, **kw)) is not None
    a = simulate(m, pd, **kw)
    b = simulate_batch([m, m.perturbed(mass=1.2)], [pd, pd], lanes=True, **kw)
    assert a.status == Status.COMPLETED_DURATION and a.t.size == 251
    assert_close(a, b[0])
    assert _differs(a, b[0]) and _differs(b[0], b[1])


def test_the_lane_loop_refuses_a_size_it_has_no_code_for():
    """The size is chosen in Python before anything compiles: one without generated lane
    code (only 5/4 and 3/3 exist) is refused by name, not run through the other's code."""
    from bipedlab.sim import _lanes_loop

    Ps = np.zeros((1, 2, 8))
    Ps[0, 0, 0], Ps[0, 0, 3] = 4, 3
    args = [None] * 34
    args[2] = Ps
    with pytest.raises(ValueError, match=r"\(5, 4\) and \(3, 3\), got \(4, 3\)"):
        _lanes_loop.drive_lanes(*args)


def _ramp_pair(mu):
    p, c, kw = Scenario(terrain="slope", terrain_options={"slope": -0.05}, steps=4).build()
    kw["mu"] = mu
    assert _lane_key(prepare(p, c, **kw)) is not None  # a run the lanes take
    return simulate(p, c, **kw), simulate_jobs([(p, c, kw)], lanes=True)[0]


@pytest.mark.parametrize("mu", [0.66, 0.12])
def test_on_a_ramp_the_lanes_test_the_cone_in_the_ground_s_frame(mu):
    """The replay's contact monitor is simulate's, in the frame of the ground under the stance
    foot (D29): on a 5 % ramp the world frame's tangential force is off by ~5 % of the normal
    one, which moves a slip's instant (mu = 0.12 slips) or flags one that is not there."""
    a, b = _ramp_pair(mu)
    assert_close(a, b)
    assert (a.status == Status.SLIPPED) == (mu < 0.5), a.status


@pytest.mark.slow
@pytest.mark.numba
def test_on_a_ramp_numba_s_lanes_test_the_cone_in_the_ground_s_frame_too():
    from test_c_core import core

    with core("numba"):
        a, b = _ramp_pair(0.12)
    assert_close(a, b)
    assert a.status == Status.SLIPPED
