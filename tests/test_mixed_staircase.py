"""Mixed staircases of both signs (bipedlab.gaits.mixed_staircase.mixed_staircase_gait): the climb -> descent
transition step, random staircases of either sign, long random descents (docs/decisions.md D48).

Every walk is checked on the simulated trajectory (computed torque, lambda = 150, exact model,
mu = 0.66) by test_stair_designs._check_walk: each impact admissible (Chevallereau eq. (20), (23)
recomputed from the recorded impulse), the reaction inside the cone, no contact event, every foot on
its own tread, the swing foot never below the staircase.
"""

import numpy as np
import pytest

from bipedlab.control.computed_torque import torso_vertical_outputs
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits.tzafestas import _descent_posture, transit_step
from test_stair_designs import SMALL, TREAD, _check_walk, _mixed

#: Climbs followed by descents (the transition step, D48), and a landing back onto a climb.
CLIMB_THEN_DESCENT = (
    (0.05, 0.06, -0.02, -0.03),
    (0.08, 0.08, -0.01, -0.02),
    (0.06, 0.06, -0.04, -0.04),
    (0.11, -0.01),
    (0.06, 0.07, -0.02, 0.05, 0.06, -0.01, -0.02),  # up, down, up, down
)


@pytest.mark.parametrize("rises", CLIMB_THEN_DESCENT)
def test_a_climb_then_a_descent_walks_every_stair_with_every_margin(rises):
    m = _check_walk(_mixed(rises), rises)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


def test_the_transition_step_is_the_one_the_plan_uses_after_a_climb():
    """Without a transition step (the descent's own candidates only) the same staircase is refused:
    the step of its own is what makes it walk, not the backtracking."""
    rises = (0.05, 0.06, -0.02, -0.03)
    MS._mixed_plan.cache_clear()
    saved = MS.TRANSITS, MS.LATE_TRANSITS
    try:
        MS.TRANSITS = MS.LATE_TRANSITS = ()  # (D73's late ones, tried after TRANSITS, too)
        with pytest.raises(ValueError, match="step 2 .onto a rise of -0.02 m from one of 0.06 m."):
            MS.mixed_staircase_gait(SMALL, rises, TREAD)
    finally:
        MS.TRANSITS, MS.LATE_TRANSITS = saved
        MS._mixed_plan.cache_clear()
    assert len(MS.mixed_staircase_gait(SMALL, rises, TREAD).reference.tables) == len(rises)


#: Down, up, down (the descent -> climb transition step, D55): seed 1's first four stairs of both signs.
DOWN_UP_DOWN = (-0.016, 0.056, -0.018, -0.017)


def test_a_descent_then_a_climb_then_a_descent_walks_by_the_climb_transition_step():
    """Walked and checked on the simulated trajectory; without the descent -> climb transition steps (the
    climb's own candidates only, re-anchored) the same staircase is refused at the climb."""
    m = _check_walk(_mixed(DOWN_UP_DOWN), DOWN_UP_DOWN)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0
    saved = MS.CLIMB_TRANSITS, MS.CLIMB_SECONDS
    MS._mixed_plan.cache_clear()
    try:
        MS.CLIMB_TRANSITS = MS.CLIMB_SECONDS = ()
        with pytest.raises(ValueError, match="step 1 .onto a rise of 0.056 m from one of -0.016 m."):
            MS.mixed_staircase_gait(SMALL, DOWN_UP_DOWN, TREAD)
    finally:
        MS.CLIMB_TRANSITS, MS.CLIMB_SECONDS = saved
        MS._mixed_plan.cache_clear()


def test_a_climb_transition_step_starts_at_the_post_impact_state_and_lands_in_the_climb_posture():
    """The reference's outputs and rates at t = 0 are the state's; its torso reaches the climb design's
    lean and holds it, the stance knee straightens, and in the fall (from descent_start of the step
    time) the swing hip and knee pass through the climb's touchdown posture (stair_posture) towards
    their overshoot (retract, knee_retract), which they hold."""
    from bipedlab.gaits.tzafestas import climb_transit_step, stair_posture

    rng = np.random.default_rng(4)
    th = np.array([-0.179, 0.112, 0.0, -0.348, -0.348]) + 0.01 * rng.standard_normal(5)
    dth = np.array([1.65, -3.5, 1.4, 2.0, 2.9])
    design = SD.stair_design(SMALL.name, 0.06, TREAD)
    x = dict(zip(MS._CLIMB_TRANSIT_NAMES, MS.CLIMB_TRANSITS[0], strict=True))
    d0, d1 = x.pop("descent_start"), x.pop("descent_end")
    tread = TREAD + design["reach"]
    table = climb_transit_step(SMALL, 0.06, th, dth, tread=tread, lean=design["lean"],
                               torso_lean=design["torso_lean"], descent=(d0, d1), **x)  # fmt: skip
    R = torso_vertical_outputs(SMALL)
    z, dz, _ = table(0.0)
    assert z == pytest.approx((R @ th)[1:], abs=1e-9) and dz == pytest.approx((R @ dth)[1:], abs=1e-9)
    qh, qk = stair_posture(SMALL, 0.06, tread, design["lean"])
    lean = design["torso_lean"]
    z, dz, _ = table(1.2 * d1 * x["step_time"])
    held = (0.0, lean, lean + qh - x["retract"], qk - x["knee_retract"])
    assert z == pytest.approx(held, abs=1e-9) and np.allclose(dz, 0.0, atol=1e-9)
    # in the fall the hip passes through the touchdown angle, falling
    ts = np.linspace(d0, d1, 200) * x["step_time"]
    hip = np.array([table(t)[0][2] for t in ts])
    assert hip.max() > lean + qh > hip.min() and np.all(np.diff(hip) <= 1e-12)
    with pytest.raises(ValueError, match="rise must be positive, got -0.02"):
        climb_transit_step(SMALL, -0.02, th, dth)


def test_a_transition_step_starts_at_the_post_impact_state_and_ends_held_at_the_descent_posture():
    """The reference's outputs and rates at t = 0 are the state's (R_out theta+, R_out dtheta+), and from
    the end of the swing on it holds the descent design's touchdown: stance knee bend, torso vertical,
    swing hip and knee at descent_posture's angles, at rest."""
    rng = np.random.default_rng(3)
    th = np.array([0.031, -0.751, 0.401, -0.26, -0.26]) + 0.01 * rng.standard_normal(5)
    dth = np.array([3.183, -0.805, 1.03, -0.563, -2.306])
    design = SD.stair_design(SMALL.name, -0.03, TREAD)
    x = dict(zip(MS._TRANSIT_NAMES, MS.TRANSITS[0], strict=True))
    table = transit_step(SMALL, -0.03, th, dth, tread=TREAD, swing_knee=design["swing_knee"],
                         stance_knee=design["stance_knee"], **x)  # fmt: skip
    R = torso_vertical_outputs(SMALL)
    z, dz, _ = table(0.0)
    assert z == pytest.approx((R @ th)[1:], abs=1e-9) and dz == pytest.approx((R @ dth)[1:], abs=1e-9)
    qh, qk = _descent_posture(SMALL, -0.03, TREAD, design["swing_knee"], design["stance_knee"])
    held = (design["stance_knee"], 0.0, qh, qk)
    T = x["step_time"]
    for t in (max(x["swing_fraction"], x["knee_fraction"], x["torso_fraction"]) * T, 1.5 * T):
        z, dz, _ = table(t)
        assert z == pytest.approx(held, abs=1e-9) and np.allclose(dz, 0.0, atol=1e-9)
    # the peak: the swing knee flexes past the descent design's lift, early
    knee = [table(t)[0][3] for t in np.linspace(0.0, x["swing_fraction"] * T, 50)]
    assert max(knee) == pytest.approx(x["knee_lift"], abs=0.05) and max(knee) > design["knee_lift"]


def test_a_transition_step_is_for_a_step_down():
    with pytest.raises(ValueError, match="rise must be negative, got 0.02"):
        transit_step(SMALL, 0.02, np.zeros(5), np.zeros(5))


def test_a_planned_step_keeps_its_swing_foot_clear_of_every_stair_edge():
    """corner_clearance (the plan's check, D48) against the swing foot placed by the model's own
    kinematics at every sample, and the walk's value above the plan's threshold."""
    from bipedlab import Scenario
    from test_stair_designs import SMALL as m

    rises = CLIMB_THEN_DESCENT[0]
    r = Scenario(model="tzafestas-small", terrain="stairs", stair_height=list(rises), steps=len(rises)).run(
        contact="record")
    h = np.concatenate([[0.0], np.cumsum(rises)])
    cx, cy = 0.2 + TREAD * np.arange(len(rises)), np.maximum(h[:-1], h[1:])
    feet = np.array([r.foot[k] + m.swing_foot(r.theta[k], int(r.stance[k])) for k in range(len(r.t))])
    direct = np.min(np.hypot(feet[:, :1] - cx, feet[:, 1:] - cy))
    assert SD.corner_clearance(r, rises, TREAD) == pytest.approx(direct, abs=1e-9)
    assert direct > MS.CORNER_CLEARANCE


def test_random_staircases_of_both_signs_alternate_flights_inside_the_mixed_region():
    (dlo, dhi), (ulo, uhi) = MS.MIXED_REGION[("tzafestas-small", 362)]
    rises = MS.random_staircase("tzafestas-small", TREAD, 200, seed=5, sign=0)
    assert len(rises) == 200 and rises == MS.random_staircase("tzafestas-small", TREAD, 200, seed=5, sign=0)
    assert all(dlo <= r <= dhi or ulo <= r <= uhi for r in rises)
    signs = np.sign(rises)
    runs = np.diff(np.flatnonzero(np.diff(signs) != 0))  # flight lengths (the inner ones)
    assert runs.min() >= 1 and runs.max() <= 4 and len(runs) > 40
    steps = np.abs(np.diff(rises))[signs[1:] == signs[:-1]]  # within a flight: a random walk of 1 cm
    assert steps.max() <= MS.SLEW + 0.001 + 1e-9  # (rounded to the millimetre)
    with pytest.raises(ValueError, match="no region of both signs is measured for tzafestas-small at tread"):
        MS.random_staircase("tzafestas-small", 0.42, 5, sign=0)  # 0.30 m verified since D143


#: Seeded random staircases of both signs (random_staircase(sign=0)) whose first 12 stairs plan and walk
#: (D48: seeds 0-9 tried, 6 and 7 walked; since D73 drawn in the wider MIXED_REGION, and all of 0-9 walk
#: their 50 stairs, below).
BOTH_SIGNS_12 = (6, 7)


@pytest.mark.parametrize("seed", BOTH_SIGNS_12)
def test_a_seeded_random_staircase_of_both_signs_walks_every_stair_with_every_margin(seed):
    rises = MS.random_staircase("tzafestas-small", TREAD, 12, seed=seed, sign=0)
    assert any(r > 0 for r in rises) and any(r < 0 for r in rises)
    m = _check_walk(_mixed(rises), rises)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


def test_the_command_line_walks_a_staircase_of_both_signs_exit_0(tmp_path, capsys):
    import json

    from bipedlab.cli import main

    code = main(["walk", "--terrain", "stairs", "--stair-height", "0.05,0.06,-0.02,-0.03", "--steps", "4",
                 "--out", str(tmp_path / "x"), "--quiet", "--no-animation"])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    summary = json.loads((tmp_path / "x" / "summary.json").read_text())
    assert summary["status"] == "completed_steps" and summary["steps"] == 4
    assert summary["all_impacts_admissible"]


@pytest.mark.slow
@pytest.mark.parametrize("rises", [(0.10, 0.10, -0.02, -0.03), (0.10, 0.10, -0.02, -0.03, -0.03, -0.02),
                                   (0.10, 0.10, -0.01, -0.01), (0.11, 0.11, -0.01, -0.01),
                                   (0.11, 0.11, -0.02, -0.03)])
def test_descents_after_a_transition_from_a_high_climb_walk(rises):
    """The descent after a transition step from 0.10-0.11 m, refused before D55: the transition arrives
    slow and the descents after it are the step before's shape slowed (SETTLE_PACES)."""
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
@pytest.mark.parametrize("rises", [(0.08, 0.11, 0.05), (-0.01, -0.01, 0.05)])
def test_staircases_refused_before_the_climb_transition_steps_walk(rises):
    """A 6 cm jump down within a climb, and -0.01 m onto 0.05 m, were refused before D55."""
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(8))
def test_seeded_random_descents_of_100_steps_plan_and_walk(seed):
    """Seeds 2 and 4 were refused late before D48 (a slip after deep stairs): the backtracking picks
    another candidate a few steps before."""
    rises = MS.random_staircase("tzafestas-small", TREAD, 100, seed=seed, deepest=-0.0475)  # verified (D90)
    _check_walk(_mixed(rises), rises)


#: Seeds of 0-9 whose 50-step staircase of both signs plans and walks (D55; D48: 0 and 5); since D73 drawn
#: in MIXED_REGION's -0.04 ... -0.01 / 0.05 ... 0.10 m (the old region's: tests/test_mixed_wide.py), since
#: D100 -0.045 ... -0.01 / 0.05 ... 0.10 m, since D104 (region3) -0.05 ... -0.01 / 0.05 ... 0.10 m, since D108
#: (lowclimbmix) -0.05 ... -0.01 / 0.04 ... 0.10 m, since D120 (budgetsplit) -0.05 ... -0.01 / 0.04 ... 0.11 m
#: (and BOTH_SIGNS_12; the 100-step flights below keep D108's region).
BOTH_SIGNS_50 = tuple(range(10))
#: MIXED_REGION before D120 (budgetsplit), D108's: the 100-step flights of seeds 0-3 verified in it.
D108_REGION = ((-0.05, -0.01), (0.04, 0.10))


@pytest.mark.slow
@pytest.mark.parametrize("seed", BOTH_SIGNS_50)
def test_seeded_random_staircases_of_both_signs_of_50_steps_walk(seed):
    rises = MS.random_staircase("tzafestas-small", TREAD, 50, seed=seed, sign=0)
    changes = sum(1 for a, b in zip(rises, rises[1:], strict=False) if (a > 0) != (b > 0))
    assert changes > 15
    _check_walk(_mixed(rises), rises)


def test_a_random_walk_of_both_signs_crosses_level_ground_in_one_step():
    """random_staircase(sign=0, flight=None): one random walk of 1 cm over the region of both signs (the
    descents next to level ground, the tabulated climbs), the gap taken in one step."""
    down, up = SD.tabulated("tzafestas-small", TREAD, -1), SD.tabulated("tzafestas-small", TREAD)
    up = [MS.BOTH_SIGNS_CLIMB_LOWEST[("tzafestas-small", 362)], up[-1]]  # their verified climbs (D82)
    # 800 stairs (400 until D114): from 0.02 m (lowmix2) the climbs' span is half as long again, and seed 2's
    # first 400 stairs climb to 0.086 m only
    rises = np.array(MS.random_staircase("tzafestas-small", TREAD, 800, seed=2, sign=0, flight=None))
    deepest = MS.BOTH_SIGNS_DESCENT_DEEPEST[("tzafestas-small", 362)]  # its own depth (D81)
    assert np.all(((rises >= deepest) & (rises <= down[-1])) | ((rises >= up[0]) & (rises <= up[-1])))
    # the step between neighbours, with the gap (down[-1], up[0]) contracted, is at most 1 cm
    contracted = np.where(rises > 0, rises - (up[0] - down[-1]), rises)
    assert np.abs(np.diff(contracted)).max() <= MS.SLEW + 0.001 + 1e-9
    assert (np.diff(np.sign(rises)) != 0).sum() > 10 and rises.max() > 0.1 and rises.min() < deepest + 0.001


#: Seeds of 0-9 whose 50-step random walk of both signs plans and walks (D55: all ten; before it 0, 6
#: and 9 were refused, climbs at 0.06-0.11 m whose feet had drifted 7-14 cm along their treads). Since D109
#: (bothsigns) drawn to BOTH_SIGNS_DESCENT_DEEPEST's -0.05 m (D73-D109: -0.04 m); since D114 (lowmix2) with
#: climbs from BOTH_SIGNS_CLIMB_LOWEST's 0.02 m (0.05 m before): seeds 3 and 8 descend to -0.05 m, 2, 3 and
#: 8 change sign 2-3 times (8 and 2 by the climbs' retry of a staircase of both signs), 0, 1, 6, 7 climb
#: below 0.04 m only, the others climb only.
BOTH_SIGNS_WALK_50 = tuple(range(10))
#: The walks D109 verified (climbs from 0.05 m) that change sign at -0.01 ... -0.02 m, which the walks from
#: 0.02 m at the same seeds do not (their climbs' span is longer): still walked.
D109_BOTH_SIGNS_WALK_50 = (1, 6, 7)
#: The deepest descent the random walks of both signs drew before D109 (D73's -0.04 m), and their lowest
#: climb before D114 (lowmix2).
D73_BOTH_SIGNS_DEEPEST, D109_BOTH_SIGNS_LOWEST = -0.04, 0.05


def test_the_random_walks_of_both_signs_draw_into_the_widened_descents_and_climbs():
    """The 50-step walks of seeds 0-9 (the slow test below walks them all) draw below D73's -0.04 m at two
    seeds, to the region's -0.05 m (D109 (bothsigns)), and below D109's 0.05 m climbs at six, to
    BOTH_SIGNS_CLIMB_LOWEST's 0.02 m (D114 (lowmix2)), so that test verifies the widened parts; two of the
    walks that climb below 0.04 m change sign too."""
    deepest = MS.BOTH_SIGNS_DESCENT_DEEPEST[("tzafestas-small", 362)]
    lowest = MS.BOTH_SIGNS_CLIMB_LOWEST[("tzafestas-small", 362)]
    assert deepest == -0.05 and lowest == 0.02
    walks = [MS.random_staircase("tzafestas-small", TREAD, 50, seed=s, sign=0, flight=None)
             for s in range(10)]
    below = [s for s, w in enumerate(walks) if min(w) < D73_BOTH_SIGNS_DEEPEST]
    assert below == [3, 8] and min(min(w) for w in walks) == pytest.approx(deepest)
    climbs = [min(r for r in w if r > 0) for w in walks]
    assert all(min(w) >= deepest and c >= lowest for w, c in zip(walks, climbs, strict=True))
    low = [s for s, c in enumerate(climbs) if c < 0.04]
    assert low == [0, 1, 2, 3, 6, 7, 8] and min(climbs) == pytest.approx(lowest)
    assert [s for s in low if min(walks[s]) < 0.0] == [2, 3, 8]


@pytest.mark.slow
@pytest.mark.parametrize("seed", BOTH_SIGNS_WALK_50)
def test_seeded_random_walks_of_both_signs_of_50_steps_walk(seed):
    rises = MS.random_staircase("tzafestas-small", TREAD, 50, seed=seed, sign=0, flight=None)
    if seed in (2, 3, 8):
        assert any(r > 0 for r in rises) and any(r < 0 for r in rises)
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", D109_BOTH_SIGNS_WALK_50)
def test_the_walks_of_both_signs_from_5cm_that_change_sign_still_walk(seed):
    rises = MS.random_staircase("tzafestas-small", TREAD, 50, seed=seed, sign=0, flight=None,
                                lowest=D109_BOTH_SIGNS_LOWEST)
    assert any(r > 0 for r in rises) and any(r < 0 for r in rises)
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("flight", [4, None])
def test_seeded_random_staircases_of_both_signs_of_100_steps_walk(seed, flight):
    """The issue's 100-step random staircase, of both signs (D55: seeds 0-3 each way plan in 1-4 s of CPU;
    the random walks drawn to -0.05 m since D109 (bothsigns): seed 2 by the deep retry, 4083 new steps of
    the 15000). The random walks with D109's climbs from 0.05 m: from D114's 0.02 m seeds 2 and 3 are
    refused at 100 steps (the budget spent across the 0.04 m junction; below). The flights in D108's region
    (D120's climbs to 0.11 m: 3 of 4 at 100 steps, below)."""
    lowest = D109_BOTH_SIGNS_LOWEST if flight is None else None
    region = D108_REGION if flight is not None else None
    rises = MS.random_staircase("tzafestas-small", TREAD, 100, seed=seed, sign=0, flight=flight,
                                lowest=lowest, region=region)
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", (1, 2, 3))
def test_seeded_random_flights_of_both_signs_of_100_steps_in_the_widened_climbs_walk(seed):
    """MIXED_REGION's flights, climbs to 0.11 m since D120 (budgetsplit), at seeds 1-3 of 0-3 at 100 steps
    (1 by the plain search, 2 and 3 by the transit retry: 604 and 2449 new steps of the 15000). Seed 0,
    refused at step 55 (0.105 -> -0.049 m) until D144, is planned by the paced transit search and walked by
    tests/test_mixed_signjoint.py's slow test (not repeated here: 8193 new steps)."""
    rises = MS.random_staircase("tzafestas-small", TREAD, 100, seed=seed, sign=0)
    assert max(rises) > D108_REGION[1][1]
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", (0, 1))
def test_seeded_random_walks_of_both_signs_of_100_steps_from_2cm_walk(seed):
    """BOTH_SIGNS_CLIMB_LOWEST's 100-step walks (D114 (lowmix2)) at the two of seeds 0-3 that plan: 2 and 3
    are refused (step 42, 0.035 -> 0.041 m; step 71, 0.034 -> 0.043 m: the retries' budget spent)."""
    rises = MS.random_staircase("tzafestas-small", TREAD, 100, seed=seed, sign=0, flight=None)
    assert min(r for r in rises if r > 0) < 0.04
    _check_walk(_mixed(rises), rises)
