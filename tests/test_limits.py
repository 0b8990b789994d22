"""Bad or extreme input to the simulator: bounded memory, honest statuses, the data kept.

Issue 17: a fine control period, a 100000-step walk, a user's controller that raises or
returns a wrong shape, a 1e300 torque, a singular model, a body point below the ground, Zeno
behaviour.
"""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import models, simulate
from bipedlab.control.base import AbstractController
from bipedlab.dynamics import kernels as K
from bipedlab.scenario import Scenario
from bipedlab.sim import EventKind, Status
from bipedlab.sim.simulate import MIN_PERIOD, log_estimate

MODEL = models.get("tzafestas-small")
TH0 = np.array([0.05, 0.05, 0.0, 0.3, -0.2])


def _walk(**options):
    plant, ctrl, kw = Scenario(steps=options.pop("steps", 12)).build()
    kw.update(options)
    return simulate(plant, ctrl, **kw)


# -- periods and the log ------------------------------------------------------------------
@pytest.mark.parametrize("field", ["control_period", "substep"])
@pytest.mark.parametrize("value", [1e-9, 1e-300, MIN_PERIOD / 2])
def test_a_period_below_the_floor_is_refused_with_the_reason(field, value):
    kw = {"control_period": 0.002, "substep": 0.0005}
    kw[field] = value
    if field == "control_period":
        kw["substep"] = value  # substep <= control_period
    with pytest.raises(ValueError, match=rf"{field} must be at least 1e-06 s.*resolves times"):
        simulate(MODEL, Zero(), initial=(TH0, np.zeros(5)), duration=1.0, exchange=None, **kw)


def test_the_floor_itself_is_accepted():
    r = simulate(MODEL, Zero(), initial=(TH0, np.zeros(5)), duration=2e-4, exchange=None,
                 control_period=MIN_PERIOD, substep=MIN_PERIOD, contact="record")  # fmt: skip
    assert r.status == Status.COMPLETED_DURATION and r.t.size == 201


def test_a_log_over_its_budget_keeps_every_kth_sample_exactly():
    """Decimation keeps samples 0, k, 2k ... and the final one, bit for bit those of the run
    with the whole log; the impacts and events are kept whole, so the step count, the last
    impact and the status are the full run's."""
    full = _walk()
    small = _walk(max_log_bytes=2**16)
    k = small.settings["log_stride"]
    assert k > 1 and "log_stride" not in full.settings
    idx = np.arange(0, full.t.size, k)
    if idx[-1] != full.t.size - 1:
        idx = np.r_[idx, full.t.size - 1]
    for name in ("t", "theta", "dtheta", "tau", "error", "foot", "step", "reaction"):
        np.testing.assert_array_equal(getattr(small, name), getattr(full, name)[idx], err_msg=name)
    assert small.status == full.status and small.n_steps == full.n_steps
    assert [i.time for i in small.impacts] == [i.time for i in full.impacts]
    assert small.events == full.events
    # the log stays within its budget: at most 2**16 bytes of rows (256 rows here)
    assert small.t.size * (small.theta.shape[1] * 2 + 4 * 4 + 7) * 8 <= 2**16 + 8 * 64


def test_decimation_is_the_same_for_a_python_controller():
    """A Python controller's run goes through the same buffers: the same rows kept."""
    a = simulate(MODEL, Zero(), initial=(TH0, np.zeros(5)), duration=1.5, exchange=None, contact="record",
                 fall_hip_height=-10, fall_torso_angle=10, max_log_bytes=2**16)  # fmt: skip
    b = simulate(MODEL, Zero(), initial=(TH0, np.zeros(5)), duration=1.5, exchange=None, contact="record",
                 fall_hip_height=-10, fall_torso_angle=10)  # fmt: skip
    k = a.settings["log_stride"]
    idx = np.arange(0, b.t.size, k)
    idx = idx if idx[-1] == b.t.size - 1 else np.r_[idx, b.t.size - 1]
    np.testing.assert_array_equal(a.theta, b.theta[idx])


def test_a_noisy_decimated_run_is_deterministic():
    kw = dict(max_log_bytes=2**16, seed=7, torque_noise=0.05, measurement_noise=1e-5)
    a, b = _walk(**kw), _walk(**kw)
    np.testing.assert_array_equal(a.theta, b.theta)
    assert a.status == Status.COMPLETED_STEPS and a.settings["log_stride"] > 1
    c = _walk(**{**kw, "seed": 8})
    assert not np.array_equal(a.tau[:50], c.tau[:50])  # the noise is there


def test_the_log_estimate_matches_a_run():
    r = _walk(steps=4)
    est = log_estimate(MODEL, duration=r.duration, control_period=0.002)
    # the log has one row per sample, and one more at each impact
    assert est["samples"] <= r.t.size <= est["samples"] + r.n_steps + 1
    assert est["stride"] == 1
    big = log_estimate(MODEL, steps=100000, control_period=0.002)
    assert big["samples"] == pytest.approx(100000 * 0.5 / 0.002, rel=1e-6)
    assert big["kept_bytes"] <= 128 * 2**20 < big["full_bytes"]


def test_a_long_walk_runs_in_bounded_memory():
    """400 steps (about 200 s, 1e5 samples) with a 1 MiB log: the kept rows stay under the
    budget and the run completes, as a 100000-step walk does with the default 128 MiB."""
    r = _walk(steps=400, max_log_bytes=2**20)
    assert r.status == Status.COMPLETED_STEPS and r.n_steps == 400
    assert r.settings["log_stride"] >= 16
    assert r.t.nbytes * 43 <= 2**20 + 43 * 8 * 4
    assert r.t[-1] == pytest.approx(r.impacts[-1].time, abs=0.003)  # the final state is kept


@pytest.mark.parametrize("bad", [0, 100, -5, 2.5, True])
def test_max_log_bytes_is_checked(bad):
    with pytest.raises(ValueError, match="max_log_bytes"):
        _walk(steps=1, max_log_bytes=bad)


@pytest.mark.parametrize("seed", [-1, 1.5, "x"])
def test_a_bad_seed_names_seed(seed):
    with pytest.raises(ValueError, match="seed must be a non-negative integer"):
        _walk(steps=1, seed=seed)


# -- a user's controller ------------------------------------------------------------------
class Zero(AbstractController):
    n_inputs = 4

    def compute(self, m):
        return np.zeros(4)


class FailsAt(AbstractController):
    """Zero torques, then at t >= t_bad: raise, or return something that is not 4 numbers."""

    n_inputs = 4

    def __init__(self, t_bad, output):
        self.t_bad, self.output = t_bad, output

    def compute(self, m):
        if m.t < self.t_bad:
            return np.zeros(4)
        if isinstance(self.output, str) and self.output == "raise":
            raise ZeroDivisionError("gain table empty")
        return self.output


@pytest.mark.parametrize(
    "output, words",
    [
        ("raise", "ZeroDivisionError: gain table empty"),
        (np.zeros(3), "shape (4,), got (3,)"),
        (["a", "b", "c", "d"], "must return 4 numbers"),
        (None, "must return shape (4,), got ()"),
    ],
)
def test_a_failing_controller_ends_with_a_status_and_keeps_the_run(output, words):
    kw = dict(initial=(TH0, np.zeros(5)), duration=1.0, exchange=None, contact="record",
              fall_hip_height=-10, fall_torso_angle=10)  # fmt: skip
    r = simulate(MODEL, FailsAt(0.1, output), **kw)
    assert r.status == Status.CONTROLLER_ERROR and not r.success
    assert "t = 0.1 s" in r.detail and words in r.detail and r.detail in r.message
    # every sample before the failure, as a run whose controller never fails has them
    good = simulate(MODEL, Zero(), **{**kw, "duration": 0.1})
    assert r.t[-1] == pytest.approx(0.1 - 0.002)
    np.testing.assert_array_equal(r.theta, good.theta[: r.t.size])
    assert r.metrics()["status"] == "controller_error" and r.metrics()["error"] == r.detail


def test_a_failing_controller_in_a_sweep_row_keeps_its_metrics():
    from bipedlab.sweep.runner import _outcome, simulate_many

    kw = dict(initial=(TH0, np.zeros(5)), duration=1.0, exchange=None, contact="record",
              fall_hip_height=-10, fall_torso_angle=10)  # fmt: skip
    [(m, _)] = simulate_many([(MODEL, FailsAt(0.2, "raise"), kw)], metrics=True)
    row = _outcome(m)
    assert row["status"] == "controller_error" and "ZeroDivisionError" in row["error"]
    assert row["sim_time"] == pytest.approx(0.2 - 0.002)


# -- honest statuses -----------------------------------------------------------------------
class Huge(AbstractController):
    n_inputs = 4

    def compute(self, m):
        return np.full(4, 1e300)


def test_a_huge_torque_is_nonfinite_not_singular():
    r = simulate(MODEL, Huge(), initial=(TH0, np.zeros(5)), duration=0.1, exchange=None, contact="record")
    assert r.status == Status.NONFINITE
    assert r.events_of(EventKind.NONFINITE) and not r.events_of(EventKind.SINGULAR)


def _singular(model):
    """A copy of ``model`` whose packed mass matrix has D_44 = 0 at every state (a link with
    no inertia about its joint): genuinely singular."""
    m = model.perturbed()
    eng = m.engine
    packed = eng.packed
    oM = K._off(m.n_links)[2]

    def singular(stance):
        P = packed(stance).copy()
        P[oM + 4 * m.n_links + 4] = 0.0
        return P

    eng.packed = singular
    return m


def test_a_singular_model_ends_singular():
    m = _singular(MODEL)
    r = simulate(m, Zero(), initial=(TH0, np.zeros(5)), duration=0.1, exchange=None, contact="record")
    assert r.status == Status.SINGULAR and r.events_of(EventKind.SINGULAR)
    assert r.t.size >= 1 and np.isfinite(r.theta).all()


def test_the_penetration_monitor_fires_when_the_body_goes_through_the_ground():
    """No torques, falls disabled: the robot collapses and a knee or the hip goes below the
    ground. Recorded as PENETRATION events with contact='record'; COLLISION with 'stop'."""
    kw = dict(initial=(TH0, np.zeros(5)), duration=3.0, exchange=None, fall_hip_height=-10,
              fall_torso_angle=10, mu=None)  # fmt: skip
    rec = simulate(MODEL, Zero(), contact="record", **kw)
    pen = rec.events_of(EventKind.PENETRATION)
    assert pen and all(e.value < 0 for e in pen)
    stop = simulate(MODEL, Zero(), contact="stop", **kw)
    assert stop.status == Status.COLLISION
    assert stop.t[-1] == pytest.approx(pen[0].time, abs=0.003)


def test_zeno_is_detected_within_bounded_wall_time():
    """A walk whose steps are all 'too short' (min_step_time above any step, below max_step_time as
    D169 requires): five in a row end it as ZENO at once, long before the 10000 steps asked for. The
    wall time is bounded by the work done, which is bounded: five steps' samples (no timing assertion,
    D17)."""
    r = _walk(steps=10000, min_step_time=4.0)
    assert r.status == Status.ZENO and r.n_steps == 5
    assert r.duration < 5 * 1.0 and r.t.size < 5 * 1.0 / 0.002 + 10
