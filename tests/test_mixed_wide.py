"""Random staircases over the wider region (docs/decisions.md D73): descents to -0.04 m at random, both
signs over -0.04 ... -0.01 m and 0.05 ... 0.10 m, and the transitions from 0.10-0.11 m climbs onto -0.03
and -0.04 m descents.

Every walk is checked on the simulated trajectory (computed torque, lambda = 150, exact model,
mu = 0.66) by test_stair_designs._check_walk: each impact admissible (Chevallereau eq. (20), (23)
recomputed from the recorded impulse), the reaction inside the cone, no contact event, every foot on
its own tread, the swing foot never below the staircase.
"""

import numpy as np
import pytest

from bipedlab.gaits import mixed_staircase as MS
from test_stair_designs import SMALL, TREAD, _check_walk, _mixed

KEY = ("tzafestas-small", 362)
#: The region verified before D73 (D44, D48): the staircases drawn in it stay verified.
OLD_DEEPEST, OLD_REGION = -0.03, ((-0.03, -0.015), (0.05, 0.07))


def test_random_descents_are_drawn_down_to_the_verified_depth():
    rises = np.array(MS.random_staircase(KEY[0], TREAD, 400, seed=3))
    deepest = MS.RANDOM_DESCENT_DEEPEST[KEY]
    assert deepest <= -0.04 and rises.min() >= deepest and rises.min() < deepest + 0.002
    assert rises.max() <= -0.01
    walk = np.array(MS.random_staircase(KEY[0], TREAD, 400, seed=3, step=0.01))
    walk_deepest = MS.RANDOM_WALK_DESCENT_DEEPEST[KEY]  # the walks' own depth (D90, D177)
    assert walk.min() >= walk_deepest and np.abs(np.diff(walk)).max() <= 0.01 + 0.001 + 1e-9
    old = np.array(MS.random_staircase(KEY[0], TREAD, 400, seed=3, deepest=OLD_DEEPEST))
    assert old.min() >= OLD_DEEPEST and old.min() < OLD_DEEPEST + 0.002
    (dlo, dhi), (ulo, uhi) = MS.MIXED_REGION[KEY]
    both = np.array(MS.random_staircase(KEY[0], TREAD, 400, seed=3, sign=0))
    assert np.all(((both >= dlo) & (both <= dhi)) | ((both >= ulo) & (both <= uhi)))
    assert both.min() < dlo + 0.002 and both.max() > uhi - 0.002 and uhi >= 0.10 and dlo <= -0.04
    old = np.array(MS.random_staircase(KEY[0], TREAD, 400, seed=3, sign=0, region=OLD_REGION))
    assert old.min() >= -0.03 and old.max() <= 0.07


def test_a_design_rise_stops_on_a_junction_of_two_families():
    """The design rise moves by SLEW a step, and does not cross a tabulated descent where two
    DESCENT_BRANCHES intervals (two families of designs) meet: it stops on its row for a step."""
    junctions = MS._junctions(SMALL.name, TREAD)
    assert junctions == (-0.05, -0.04, -0.03)
    out = MS._design_rises((-0.037, -0.046, -0.046, -0.02, -0.02, 0.06, -0.03), junctions)
    assert out == pytest.approx([-0.037, -0.04, -0.046, -0.04, -0.03, 0.06, -0.03])
    # without junctions, SLEW alone
    assert MS._design_rises((-0.037, -0.046, -0.046), ()) == pytest.approx([-0.037, -0.046, -0.046])
    assert MS._junctions(SMALL.name, 0.42) == ()


def test_a_random_descent_of_10_steps_below_the_old_range_walks_every_stair_with_every_margin():
    rises = MS.random_staircase(KEY[0], TREAD, 10, seed=4, deepest=-0.0475)  # as verified (D90's depth)
    assert min(rises) < OLD_DEEPEST  # a stair the old range did not draw
    m = _check_walk(_mixed(rises), rises)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_seeded_random_walks_of_descents_of_50_steps_over_the_wider_range_walk(seed):
    """Random walks of 1 cm to D81's -0.045 m, the walks' default until D177 (the uniform draws over the same
    range: test_stair_designs.py's 50-step random descents at seeds 0-9, and test_mixed_staircase.py's
    100-step ones at seeds 0-7, draw in it too; the default's -0.07 m: tests/test_mixed_deep.py)."""
    rises = MS.random_staircase(KEY[0], TREAD, 50, seed=seed, step=0.01, deepest=-0.045)
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
@pytest.mark.parametrize("kind", ["down", "flights", "walk"])
def test_the_staircases_verified_before_d73_still_walk(seed, kind):
    """The random descents and both-signs staircases of the old region (D44, D48, D55: 50 steps, seeds
    0-9), planned with the D73 planner (junctions, the wide tier, the spent steps' tiers, LATE_TRANSITS)."""
    if kind == "down":
        rises = MS.random_staircase(KEY[0], TREAD, 50, seed=seed, deepest=OLD_DEEPEST)
    else:
        flight = 4 if kind == "flights" else None
        lowest = None if flight else OLD_REGION[1][0]  # the walks' climbs from 0.05 m as verified (D114 moved
        rises = MS.random_staircase(KEY[0], TREAD, 50, seed=seed, sign=0, flight=flight, deepest=OLD_DEEPEST,
                                    region=OLD_REGION, lowest=lowest)  # BOTH_SIGNS_CLIMB_LOWEST's default)
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
@pytest.mark.parametrize("rises", [(0.10, 0.10, -0.03, -0.03), (0.10, 0.10, -0.03, -0.03, -0.03, -0.03),
                                   (0.11, 0.11, -0.03, -0.03), (0.11, 0.11, -0.04, -0.04),
                                   (0.10, 0.10, -0.04, -0.04)])
def test_the_transitions_refused_before_d73_walk(rises):
    """0.10 m onto -0.03 m and 0.11 m onto -0.03 and -0.04 m (refused by D55: the descent after the
    transition scuffed, or no transition landed): the wide tier slowed by SETTLE_PACES after the
    transition, and for 0.11 -> -0.04 m a LATE_TRANSITS row."""
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
def test_the_late_transition_is_what_plans_0_11_onto_minus_0_04_without_a_retry():
    """With LATE_TRANSITS the plain search plans (0.11, 0.11, -0.04, -0.04) and no retry simulates a step;
    without it the plain search is refused there and the transit retry plans it (334 new steps, measured on
    main at ceea2b2 and after D114-D117; this test asserted a refusal without the late rows until then,
    written before the transit retry could reach the step)."""
    from bipedlab.gaits import _mixed_budget as MB

    rises = (0.11, 0.11, -0.04, -0.04)
    MS._mixed_plan.cache_clear()
    saved = MS.LATE_TRANSITS
    try:
        MS.mixed_staircase_gait(SMALL, rises, TREAD)
        assert MB.LAST[0].spent == 0 and set(MB.LAST[0].by) == {"plain"}
        MS._mixed_plan.cache_clear()
        MS.LATE_TRANSITS = ()
        MS.mixed_staircase_gait(SMALL, rises, TREAD)
        assert MB.LAST[0].spent > 0 and MB.LAST[0].by.get("transit", 0) > 0
    finally:
        MS.LATE_TRANSITS = saved
        MS._mixed_plan.cache_clear()
