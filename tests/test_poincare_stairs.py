"""The return map on a uniform flight of stairs (the stance foot's place on the tread in the
section) and on the step planner's ramp, against long simulated walks (issue 21, validation 3).

The stair gaits are the tabulated in-motion designs (bipedlab.gaits.stair_designs) under computed
torque. They are sampled at 0.5 ms here instead of the scenario's 2 ms: a continuous walk's
control clock meets each impact at another phase, and at 2 ms that jitters the climb's
post-impact state by ~1e-4 step to step (measured), the level a perturbation decaying by ~0.5 a
stair reaches in 3 stairs; at 0.5 ms the jitter is ~5e-6 and a decay is seen over 7 stairs.
"""

import numpy as np
import pytest

from bipedlab.analysis.poincare import analyze, walk_decay
from bipedlab.scenario import Scenario

CP = 0.0005


def _stairs(rise):
    return Scenario(terrain="stairs", stair_height=rise, control_period=CP)


@pytest.fixture(scope="module", params=[0.08, 0.10])
def climb(request):
    sc = _stairs(request.param)
    return sc, analyze(sc, steps=(1e-4, 1e-5))


def _post_impact(result):
    """The walk's post-impact states (theta, dtheta), one per step after the first."""
    starts = [int(np.flatnonzero(result.step == k)[0]) for k in range(1, int(result.step.max()) + 1)]
    return np.array([np.concatenate([result.theta[i], result.dtheta[i]]) for i in starts])


def test_stair_fixed_point_is_where_a_long_climb_converges(climb):
    """Newton's x* (from the scenario's first step and 4 steps of P) against the post-impact
    states of one 40-stair climb from the scenario's own start: it comes within ~1e-5 of x*
    (the clock-phase jitter) from 0.3-0.5 away after its first stair."""
    sc, res = climb
    assert res.verdict == "stable" and res.fixed_point.converged
    r = sc.replace(steps=40, stair_count=45).run()
    assert r.status.name == "COMPLETED_STEPS"
    assert all(abs(i.step_height - sc.stair_height) < 1e-9 for i in r.impacts)  # one stair a step
    xs = _post_impact(r)
    n = 5
    dev = np.abs(xs - res.fixed_point.x[: 2 * n]).max(axis=1)
    assert dev[0] > 0.1  # the climb starts far from the cycle ...
    assert dev[-10:].max() < 1e-4, dev  # ... and ends on it


def test_stair_tread_offset_is_carried_and_drifts_as_the_climb(climb):
    """On stairs the section has the stance foot's place on its tread, u. The stair gait runs on
    time and touches down wherever the tread meets the foot, so P's other coordinates do not
    depend on u (dP_x/du = 0) and du'/du = 1: a multiplier exactly 1. The drift u' - u at x* is
    L* - d: the long climb's strides, minus the tread, are that drift (to the jitter, ~5e-7 m)."""
    sc, res = climb
    t = res.extras["tread_offset"]
    assert res.names[-1] == "tread_offset" and 0.0 < res.fixed_point.x[-1] < sc.stair_tread
    assert abs(t["multiplier"] - 1.0) < 1e-9 and t["feedback"] < 1e-9
    # the multipliers are those of the rest of the state: 2 x 5 angles and rates - 1 constraint
    assert res.multipliers.size == 9
    r = sc.replace(steps=40, stair_count=45).run()
    strides = np.array([i.step_length for i in r.impacts[-15:]])
    assert abs(np.mean(strides - sc.stair_tread) - t["drift"]) < 1e-5
    assert abs(t["drift"]) > 1e-4  # a drift the check resolves
    # the window of offsets that climb holds the cycle's; from the tread's far end no step climbs
    # one stair
    lo, hi = t["window"]
    assert lo <= res.fixed_point.x[-1] <= hi < sc.stair_tread
    assert not t["climbed"][-1]


def test_stair_climb_perturbation_decays_at_the_dominant_multiplier(climb):
    """Validation 3 on stairs: one continuous climb from x* perturbed along the dominant
    eigenvector decays at |lambda_1| within 5 %."""
    _, res = climb
    d = walk_decay(res.return_map, res, steps=30)
    print(f"walk decay {d['rate']:.6f}, dominant multiplier {res.spectral_radius:.6f}")
    assert d["status"] == "COMPLETED_STEPS" and d["steps_used"] >= 5
    assert abs(d["rate"] - res.spectral_radius) / res.spectral_radius < 0.05, d


def test_stair_gait_sensitivity_step_down_is_a_lower_tread():
    """Hobbelen & Wisse's step down on stairs: the next tread lower; in the linear regime."""
    from bipedlab.analysis.robustness import gait_sensitivity

    res = analyze(Scenario(terrain="stairs", stair_height=0.10), steps=(1e-5,))
    a = gait_sensitivity(res.return_map, res, step_down=1e-3, push=1e-2, steps=15)
    b = gait_sensitivity(res.return_map, res, step_down=5e-4, push=5e-3, steps=15)
    assert a["step_down"]["completed"] == 15 and a["step_down"]["gsn"] > 0
    assert abs(a["step_down"]["gsn"] - b["step_down"]["gsn"]) / a["step_down"]["gsn"] < 0.05


def test_planned_ramp_walk_decays_at_the_dominant_multiplier():
    """The step planner's walk down a 5 % ramp (Slope: shift-invariant along the ramp). Its
    reference has one table per planned step, converging to the periodic step: the analysis
    walks the scenario through them to the last (21 steps), the step P repeats."""
    sc = Scenario(terrain="slope", gait="planned", terrain_options={"slope": -0.05})
    res = analyze(sc, steps=(1e-4, 1e-5))
    assert res.verdict == "stable" and "tread_offset" not in res.names
    assert res.settings["terrain"].startswith("Slope(")
    d = walk_decay(res.return_map, res, steps=30)
    assert d["status"] == "COMPLETED_STEPS" and d["steps_used"] >= 5
    assert abs(d["rate"] - res.spectral_radius) / res.spectral_radius < 0.05, d
