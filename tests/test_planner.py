"""The step planner (bipedlab.planning): its designed motion against an independent integration,
its fixed point against the walking gait's, its impact conditions' linearity in the stance rate,
and its refusals naming the limit."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import models
from bipedlab.gaits import tzafestas as tz
from bipedlab.planning import Margins, PlanRefused, StepPlanner
from bipedlab.planning.planner import _uniform_foothold

SMALL = models.get("tzafestas-small")
WALK = dict(q_h=0.40, q_k=0.30, step_time=0.4, swing_fraction=0.6, knee_fraction=0.6, knee_lift=0.7)


@pytest.fixture(scope="module")
def cycle():
    return tz.walking_cycle(SMALL, **WALK)


def test_compiled_zero_dynamics_match_the_gaits_integration(cycle):
    """The planner's compiled zero dynamics and gaits.tzafestas._stance_fall (numpy) agree on
    the walking gait's steady step: touchdown time and stance rate."""
    pl = StepPlanner(SMALL)
    R = pl.R
    z = (R @ cycle.theta_plus)[1:]
    table = tz._launched_step_table((z[0], z[2], z[3]), cycle.start_rates, (0.0, 0.40, 0.30), 0.24, 0.24,
                                    0.7, 0.5, cycle.start_accels)  # fmt: skip
    x0, dx0 = (R @ cycle.theta_plus)[0], (R @ cycle.dtheta_plus)[0]
    t_ref, w_ref = tz._stance_fall(SMALL, table, R, x0, dx0, cycle.theta_minus[0], 0.24, 4.0)
    out, t, w, rec = pl._fall(table, x0, dx0, cycle.theta_minus[0], 0.24)
    assert out == 0
    assert t == pytest.approx(t_ref, abs=1e-9) and w == pytest.approx(w_ref, abs=1e-9)
    # The recorded reaction is the engine's at the recorded state (Chevallereau eq. (11)-(12)):
    # compare at a mid-step row, accelerations by the model's own forward dynamics of CT's torque.
    k = len(rec) // 2
    th, dth = rec[k, 1:6], rec[k, 6:11]
    ddth = (rec[k + 1, 6:11] - rec[k - 1, 6:11]) / (rec[k + 1, 0] - rec[k - 1, 0])
    reaction = SMALL.engine.ground_reaction(th, dth, ddtheta=ddth)
    assert np.allclose(reaction, rec[k, 11:13], rtol=0.02, atol=2.0)


def test_the_planners_fixed_point_is_the_walking_cycle(cycle):
    """On level ground with the walking gait's posture and timing, the planner's step-to-step
    fixed point (its own bracketing) is walking_cycle's omega (Chevallereau eq. (22))."""
    pl = StepPlanner(SMALL)
    th, stride = tz.touchdown_posture(SMALL, 0.40, 0.30)
    fh = _uniform_foothold(0.0, stride, 0.0)
    p = np.array([th[0], 0.0, 0.24, 0.24, 0.7, 0.5, 0.0])
    d, why, _ = pl._cycle(p, 0.0, fh, 1.2)
    assert d is not None, why
    assert d.omega == pytest.approx(cycle.omega, rel=1e-6)
    assert d.step_time == pytest.approx(cycle.step_time, abs=2e-3)
    # The held posture lands the foot exactly on the foothold.
    assert np.allclose(SMALL.engine.swing_foot(d.theta_minus), [stride, 0.0], atol=1e-12)


def test_impact_margins_are_linear_in_the_stance_rate():
    """Held outputs: dtheta- = omega R^-1 e1, so Chevallereau eq. (20)'s margins scale with
    omega and their signs are the posture's alone (checked against model.impact at 1.7 rad/s)."""
    pl = StepPlanner(SMALL)
    th = pl.posture(0.3, 0.2, 0.0, 0.05, 0.362)
    (cone, lift, desc), _, _ = pl.impact_margins(th)
    imp = SMALL.impact(th, 1.7 * pl.Rinv[:, 0])
    m = imp.margins(0.66)
    ML = SMALL.total_mass * pl.L
    assert min(m[0], m[1]) / (1.7 * ML) == pytest.approx(cone, rel=1e-12)
    assert m[2] / (1.7 * pl.L) == pytest.approx(lift, rel=1e-12)
    assert -imp.swing_foot_velocity[1] / (1.7 * pl.L) == pytest.approx(desc, rel=1e-12)


def test_posture_puts_the_swing_foot_on_the_foothold():
    pl = StepPlanner(SMALL)
    for rise, d in ((0.08, 0.36), (-0.1, 0.3), (0.0, 0.4)):
        found = [pl.posture(lean, 0.1, 0.0, rise, d) for lean in np.arange(-0.2, 0.8, 0.05)]
        found = [th for th in found if th is not None]
        assert found
        for th in found:
            assert np.allclose(SMALL.engine.swing_foot(th), [d, rise], atol=1e-12)
            assert th[3] - th[4] >= 0.0  # swing knee not hyperextended (knee forward)


def test_refusal_names_the_limit_and_the_limit_is_the_boundary():
    pl = StepPlanner(SMALL, mu=0.66)
    words = r"rise 0\.300 m is beyond tzafestas-small at mu = 0\.66 \(max ~ 0\.\d+ m at tread 0\.362 m"
    with pytest.raises(PlanRefused, match=words):
        pl.refuse_outside(0.30, 0.362)
    down, up = pl.rise_limits(0.362)
    assert down < 0.0 < up
    # The bisection's limit separates admissible from inadmissible touchdowns.
    assert pl.touchdown_margin(up - 0.005, 0.362, step=0.04)[0] >= 0.0
    assert pl.touchdown_margin(up + 0.005, 0.362, step=0.04)[0] < 0.0
    assert pl.touchdown_margin(down + 0.005, 0.362, step=0.04)[0] >= 0.0
    with pytest.raises(PlanRefused, match="descent 0.400 m is beyond"):
        pl.refuse_outside(-0.40, 0.362)


def test_more_friction_never_shrinks_the_region():
    ups = [StepPlanner(SMALL, mu=mu).rise_limits(0.362)[1] for mu in (0.66, 1.0, None)]
    assert ups[0] <= ups[1] + 1e-9 <= ups[2] + 2e-9


def test_margins_shrink_the_region():
    """Requiring margins can only shrink the admissible region (the uncertainty's allowance)."""
    strict = StepPlanner(SMALL, margins=Margins(impulse=0.03, liftoff=0.03))
    loose = StepPlanner(SMALL, margins=Margins(impulse=1e-6, liftoff=1e-6, descent=1e-6))
    assert strict.rise_limits(0.362)[1] < loose.rise_limits(0.362)[1]


def test_the_planner_refuses_other_models():
    with pytest.raises(ValueError, match="5-link bipeds"):
        StepPlanner(models.get("yang-kneeless"))


def test_terrain_envelope_quick_study(quick_study):
    r, folder = quick_study("terrain-envelope")
    rows = {row.quantity: row.ours for row in r.rows}
    for short in ("small", "human"):
        up66 = rows[f"max rise, {short}, mu = 0.66, tread {0.362 if short == 'small' else 0.533} m"]
        upinf = rows[f"max rise, {short}, mu = inf, tread {0.362 if short == 'small' else 0.533} m"]
        assert 0.0 < up66 <= upinf
        # The ramps' rows: -5 % and +5 % walked live (CT exact and the four 45 % corners), both
        # clean under CT on the exact model, and the limit the planner refuses beyond.
        assert rows[f"walk-verified slopes, CT exact, {short}"] == "-0.05-0.05 (2 of 2)"
        assert rows[f"ramp -5 %, {short}: worst margin (CT exact, SMC corners)"] > 0.0
        assert "to" in rows[f"slope limits (refused beyond), {short}"]
    assert (folder / "terrain_envelope.png").is_file()
    assert (folder / "slope_envelope.png").is_file()


@pytest.fixture(scope="module")
def downhill():
    from bipedlab.planning.walk import plan_slope_walk

    return plan_slope_walk(SMALL, -0.05, steps=20)


def _swing_clearance(r, terrain):
    """Swing-foot height above the ramp, along the simulated trajectory, away from the feet's
    contacts (the first and last 15 % of each step)."""
    out = []
    for k in range(r.n_steps):
        rows = np.flatnonzero(r.step == k)
        if rows.size < 10:
            continue
        a, b = rows[0] + int(0.15 * rows.size), rows[-1] - int(0.15 * rows.size)
        for i in range(a, b):
            foot = r.foot[i] + SMALL.engine.swing_foot(r.theta[i], int(r.stance[i]))
            out.append(foot[1] - terrain.height(foot[0]))
    return np.array(out)


@pytest.mark.parametrize("controller, pattern", [("ct", None), ("smc", "heavy"), ("smc", "light")])
def test_planned_downhill_walk_on_the_simulated_trajectory(downhill, controller, pattern):
    """20 steps down a 5 % ramp: every impact admissible in the ramp's frame, no contact event,
    the swing foot above the ramp through mid-swing, on the simulated (not designed) motion."""
    from bipedlab import simulate
    from bipedlab.control import ComputedTorque, SlidingMode
    from bipedlab.models.uncertainty import perturb

    wp = downhill
    if controller == "ct":
        plant, ctrl = SMALL, ComputedTorque(SMALL, wp.reference, bandwidth=150.0, outputs=wp.outputs)
    else:
        plant = perturb(SMALL, 0.45, pattern=pattern)
        ctrl = SlidingMode(SMALL, wp.reference, bandwidth=150.0, outputs=wp.outputs)
    r = simulate(plant, ctrl, initial=(wp.theta0, wp.dtheta0), terrain=wp.terrain, steps=20, mu=0.66,
                 contact="record")  # fmt: skip
    assert r.status.success and r.n_steps == 20, r.status
    assert r.all_impacts_admissible()
    assert all(min(i.margins) > 0.0 for i in r.impacts)
    for kind in ("slip", "liftoff", "scuff", "penetration", "trip"):
        assert not r.events_of(kind), kind
    gap = _swing_clearance(r, wp.terrain)
    assert gap.size and gap.min() > 0.0
    # Each touchdown one stride further down the ramp.
    heights = np.array([i.foot[1] for i in r.impacts])
    assert np.allclose(np.diff(heights), -0.05 * wp.tread, atol=2e-3)


def test_slope_terrain_and_planned_gait_through_the_scenario():
    from bipedlab.scenario import Scenario

    s = Scenario(terrain="slope", terrain_options={"slope": -0.02}, steps=3)
    assert s.gait_name() == "planned"
    assert s.terrain_object().height(1.0) == pytest.approx(-0.02)
    with pytest.raises(ValueError, match="slope must be within"):
        Scenario(terrain="slope", terrain_options={"slope": 2.0})
