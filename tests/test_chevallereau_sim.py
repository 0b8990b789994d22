"""Chevallereau et al. (2004) in simulation: the theorems of §IV-V on the full 5-DOF RABBIT.

The closed loop runs the law (30) sampled at 0.5 ms (a Python controller), so the robot stays
on the path to ~1e-4 rad and the 1-DOF predictions hold to ~1e-6 (measured, see
docs/reproductions/chevallereau.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import models
from bipedlab.analysis import CyclicAnalysis
from bipedlab.control.time_scaling import TimeScaling
from bipedlab.paths import UNSTABLE_PARAMETERS, path_from_parameters, reference_path
from bipedlab.studies.chevallereau import measured_sdot, tracking_error, walk

RABBIT = models.get("rabbit")


@pytest.fixture(scope="module")
def analysis():
    return CyclicAnalysis(RABBIT, reference_path(), n=801)


def _run(path, sdot0, steps, **kw):
    return walk(RABBIT, TimeScaling(RABBIT, path), path, sdot0, steps, **kw)


def test_step_to_step_prediction_and_convergence(analysis):
    """Acceptance: s_dot(k+1) = (37)/(46) of s_dot(k) to 1e-4 relative; s_dot(k) -> s_dot_c (40)."""
    p = reference_path()
    sdot0 = 0.98 * analysis.admissible_interval[1]
    r = _run(p, sdot0, 25)
    assert r.status.success and r.n_steps == 25
    sd = measured_sdot(r, analysis)
    pred = analysis.next_sdot(sd[:-1])
    assert np.max(np.abs(sd[1:] - pred) / pred) < 1e-4
    e = np.abs(sd - analysis.sdot_cycle) / analysis.sdot_cycle
    # monotone convergence, as (47) bounds it, down to the floor of the sampled loop: its
    # prediction error b ~ -2e-5 per step puts its own fixed point at b/(1 - ratio) ~ -6e-5
    far = e[:-1] > 1e-3
    assert np.all(np.diff(e)[far] < 0)
    assert np.all(e[-3:] < 1e-4)
    assert tracking_error(r, p).max() < 1e-3
    assert not [ev for ev in r.events if ev.kind.name in ("SLIP", "LIFTOFF")]


def test_contraction_near_the_cycle_is_the_linear_ratio(analysis):
    """Acceptance: d e(k+1)/d e(k) at the cycle = (f(0+)/f(1-))^2 to 1e-3 (Remark 1).

    Two runs at e(0) = +-0.004: their central difference cancels the quadratic term of (46).
    """
    p = reference_path()
    sc, h = analysis.sdot_cycle, 0.004
    ends = []
    for sign in (1, -1):
        sd = measured_sdot(_run(p, sc * (1 + sign * h), 2), analysis)
        ends.append((sd[1] - sc) / sc)
    slope = (ends[0] - ends[1]) / (2 * h)
    assert slope == pytest.approx(analysis.ratio, rel=1e-3)


def test_theorem1_falls_back_below_sdot_min_and_steps_above(analysis):
    p = reference_path()
    sm = analysis.sdot_min
    above = _run(p, 1.01 * sm, 1)
    assert above.status.success and above.impacts[0].step_length > 0.4  # a forward step
    below = _run(p, 0.99 * sm, 1, contact="record")
    s = below.internal[:, 0]
    assert s.max() < analysis.s_g  # never passes the saddle
    assert below.internal[:, 1].min() < 0  # s_dot turns negative: falls back along the path


def test_theorem3_unstable_cycle_drifts_away():
    """A path with f(0+) > f(1-) (its cycle exists, Theorem 2) leaves it: |e| grows by ~ the ratio."""
    p = path_from_parameters(RABBIT, UNSTABLE_PARAMETERS)
    a = CyclicAnalysis(RABBIT, p, mu=None, n=401)
    assert a.f0 > a.f1 and a.theorem2 > 0 and not a.stable
    sc = a.sdot_cycle
    # sampled at 0.1 ms: on this faster path the loop's error in e(k+1) is O(dt), measured
    # 3e-4, 1e-4, 5e-5 at 0.5, 0.2, 0.1 ms
    r = walk(RABBIT, TimeScaling(RABBIT, p), p, sc * 1.01, 3, mu=None, control_period=0.0001)
    assert r.status.success
    e = (measured_sdot(r, a) - sc) / sc
    assert np.all(np.diff(e) > 0) and np.all(e[1:] / e[:-1] > 1.15)  # drifts away (ratio 1.2)
    # each step as (46) predicts from the measured e(k)
    np.testing.assert_allclose(e[1:], a.return_map(e[:-1]), atol=1e-4)


def test_friction_monitor_reports_slip_where_predicted(analysis):
    """From above the sliding bound of §V.C, the simulator's friction monitor (mu = 0.66) reports
    the slip over the s interval where J_j s_dot(k)^2 + L_j < 0 (eq. (51))."""
    p = reference_path()
    sdot0 = 1.03 * analysis.admissible_interval[1]
    (pred_start, pred_end), *_ = analysis.violations(sdot0)
    r = _run(p, sdot0, 1, contact="record")
    slips = [ev for ev in r.events if ev.kind.name == "SLIP"]
    assert len(slips) == 1
    s_of_t = lambda t: float(np.interp(t, r.t, r.internal[:, 0]))  # noqa: E731
    ds = 2 * sdot0 * 0.0005  # the monitor samples every 0.5 ms substep: two samples of s
    assert s_of_t(slips[0].time) == pytest.approx(pred_start, abs=ds)
    assert s_of_t(slips[0].end_time) == pytest.approx(pred_end, abs=ds)


def test_liftoff_monitor_reports_takeoff_where_predicted(analysis):
    """Above the take-off bound (mu = None), R_z < 0 first at the predicted interior s."""
    p = reference_path()
    a = CyclicAnalysis(RABBIT, p, mu=None, n=801)
    sdot0 = 1.03 * a.reaction.interval()[1]
    pred = a.first_violation(sdot0)
    assert 0.1 < pred < 0.9
    r = _run(p, sdot0, 1, mu=None, contact="record")
    lift = [ev for ev in r.events if ev.kind.name == "LIFTOFF"]
    assert lift
    s_ev = float(np.interp(lift[0].time, r.t, r.internal[:, 0]))
    assert s_ev == pytest.approx(pred, abs=2 * sdot0 * 0.0005)
