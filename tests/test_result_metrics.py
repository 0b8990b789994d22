"""The metrics' fast forms (column sums and maxima) give numpy's bits, and Result.metrics the
values of the formulas it had before (written out here as the oracle)."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.scenario import Scenario
from bipedlab.sim import result as M


def old_average_tracking_error(r):
    t, e = r.t, np.abs(r.error).sum(axis=1)
    keep = np.isfinite(e)
    t, e = t[keep], e[keep]
    return float(np.trapezoid(e, t) / (t[-1] - t[0]))


def old_peak_torque(tau):
    finite = np.isfinite(tau).all(axis=1)
    return float(np.abs(tau[finite]).max()) if finite.any() else 0.0


def old_cost_of_transport(r):
    dq = r.dtheta @ r.joint_map.T
    power = np.abs(r.tau * dq[:, r.actuated]).sum(axis=1)
    keep = (r.t <= r.impacts[-1].time) & np.isfinite(power)
    work = np.trapezoid(power[keep], r.t[keep])
    distance = r.impacts[-1].foot[0] - r.foot[0, 0]
    return float(work / (r.total_mass * r.gravity * distance))


def bits(x) -> bytes:
    return np.float64(x).tobytes()


@pytest.mark.parametrize("cols", [1, 2, 3, 4, 5, 6])
def test_row_sum_and_max_are_numpys(cols):
    rng = np.random.default_rng(cols)
    a = rng.normal(size=(3000, cols)) * 10.0 ** rng.integers(-8, 8, size=(3000, cols))
    a[::97, rng.integers(cols)] = np.nan
    a[5::101, 0] = np.inf
    a[7::103, -1] = -np.inf
    assert M._row_sum(a).tobytes() == a.sum(axis=1).tobytes()
    assert np.array_equal(M._row_max(a), a.max(axis=1), equal_nan=True)
    assert bits(M.peak_torque(a)) == bits(old_peak_torque(a))
    assert M.peak_torque(np.full((4, cols), np.nan)) == 0.0 == old_peak_torque(np.full((4, cols), np.nan))


def test_result_metrics_are_the_former_formulas():
    r = Scenario(steps=4, uncertainty=0.2, pattern="random", seed=2).run()
    assert r.success and r.n_steps == 4
    assert bits(r.average_tracking_error()) == bits(old_average_tracking_error(r))
    assert bits(r.peak_torque()) == bits(old_peak_torque(r.tau))
    assert bits(r.cost_of_transport()) == bits(old_cost_of_transport(r))
    speed = float((r.impacts[-1].foot[0] - r.foot[0, 0]) / (r.impacts[-1].time - r.t[0]))
    assert bits(r.mean_speed()) == bits(speed)
    m = r.metrics()
    assert m["status"] == "completed_steps" and m["steps"] == 4
    assert bits(m["duration"]) == bits(float(r.t[-1] - r.t[0]))
    assert bits(m["cost_of_transport"]) == bits(r.cost_of_transport())
    assert m["all_impacts_admissible"] is True
