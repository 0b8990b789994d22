"""A same-sign jump searched over two steps at once (docs/decisions.md D99 (jumpclimb)): the jump tier of a
refused staircase of climbs' last retry (bipedlab.gaits._mixed_jump).

Every walk is checked on the simulated trajectory (computed torque, lambda = 150, exact model, mu = 0.66)
by test_stair_designs._check_walk: each impact admissible (Chevallereau eq. (20), (23) recomputed from the
recorded impulse), the reaction inside the cone, no contact event, every foot on its own tread, the swing
foot never below the staircase.
"""

import pytest

from bipedlab.gaits import _mixed_climbs as MC
from bipedlab.gaits import _mixed_jump as MJ
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.planning import PlanRefused
from test_mixed_cross import _margins_positive, _walk  # the cross tier's walk, as the walk walks it
from test_stair_designs import SMALL, TREAD, _check_walk

NAME = "tzafestas-small"


def test_jumps_and_the_climbs_the_retry_aims_at():
    rises = (0.03, 0.031, 0.09, 0.085, 0.02, 0.021, 0.022)
    jumps = [False, False, True, False, True, False, False]
    assert [MJ.is_jump(rises, j) for j in range(len(rises))] == jumps
    # the jump and the climb before it (a jump no candidate lands clean is chosen for by the step before),
    # never the starting step nor the last one (no step after it to pair with)
    assert [MJ.near_jump(rises, j) for j in range(len(rises))] == [False, True, True, True, True, False,
                                                                   False]  # fmt: skip
    assert MJ.aims(rises, 4) == {2, 3, 4} and MJ.aims(rises, 6) == {4} and MJ.aims(rises, -1) == frozenset()
    assert MJ.aims(rises, 6, before=4) == {2, 3, 4}
    assert not MJ.is_jump((0.05, -0.05), 1)  # a change of sign is the cross tier's (D91), not a jump
    # a 1 cm random walk has no jump: the retry refuses it as it was, simulating nothing
    walk = MS.random_staircase(NAME, TREAD, 50, seed=2, sign=1, step=0.01, lowest=0.01)
    refused = PlanRefused("mixed staircase ...: step 3 (onto a rise of 0.02 m from one of 0.02 m) would slip")
    with pytest.raises(PlanRefused) as e:
        MJ.retry(SMALL, walk, TREAD, refused)
    assert e.value is refused


#: Seed 8's stairs 13-17 of the 50 uniform climbs from 0.01 m: a 6.2 cm jump onto 0.091 m from a 0.029 m
#: stair. The plain search refuses the jump (a trip), and so do the paced and stopped retries (D82); the
#: jump retry plans it, the jump chosen with the climb after it (D99 (jumpclimb)).
SHORT_JUMP = MS.random_staircase(NAME, TREAD, 50, seed=8, sign=1, lowest=0.01)[13:18]


def test_the_jump_retry_walks_a_formerly_refused_jump():
    """The retry alone (aimed at the climbs up to the refused step 1): it plans, with a clean pair found at
    the jump, and the plan walks every stair clean on the trajectory."""
    assert SHORT_JUMP == (0.029, 0.091, 0.052, 0.036, 0.069)
    refused = PlanRefused("mixed staircase 0.029, 0.091, 0.052, 0.036, 0.069: step 1 (onto a rise of 0.091 m "
                          "from one of 0.029 m) would trip")  # fmt: skip
    MJ.JUMPED.clear()
    MJ.SEARCHED.clear()
    plan = MJ.retry(SMALL, SHORT_JUMP, TREAD, refused)
    assert MJ.JUMPED[-1][:2] == (SHORT_JUMP, "planned")
    assert any(s[0] == 1 and s[3] > 0 for s in MJ.SEARCHED)  # a clean pair at the jump
    assert not MJ._KEPT and not MJ._PAIRED and not MJ._DONE  # the retry's memory cleared
    assert len(plan.reference.tables) == len(SHORT_JUMP)
    _margins_positive(_check_walk(_walk(plan, SHORT_JUMP), SHORT_JUMP))


@pytest.mark.slow
def test_the_short_jump_was_refused_by_every_retry_before_the_jump_retry():
    saved = MJ.retry
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    try:
        MJ.retry = lambda model, rises, tread, refused: (_ for _ in ()).throw(refused)
        with pytest.raises(PlanRefused, match=r"step 1 \(onto a rise of 0.091 m from one of 0.029 m\)"):
            MS.mixed_staircase_gait(SMALL, SHORT_JUMP, TREAD)
    finally:
        MJ.retry = saved
        MS._mixed_plan.cache_clear()
        MC.climb_plan.cache_clear()
    plan = MS.mixed_staircase_gait(SMALL, SHORT_JUMP, TREAD)  # by the jump retry, under the default budget
    _margins_positive(_check_walk(_walk(plan, SHORT_JUMP), SHORT_JUMP))


#: The retries' budget seed 8's plan needs (D99: the paced 2738, stopped 4671 and jump 2991 simulated steps,
#: 10400 in all, over the default 7500 for 50 stairs; 9026 new ones with D97's memo), with a tenth more.
SEED8_BUDGET = 11500


@pytest.mark.slow
def test_uniform_climbs_from_1cm_seed_8_walk_by_the_jump_retry_given_its_budget():
    rises = MS.random_staircase(NAME, TREAD, 50, seed=8, sign=1, lowest=0.01)
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    plan = MS.mixed_staircase_gait(SMALL, rises, TREAD, retry_budget=SEED8_BUDGET)
    _margins_positive(_check_walk(_walk(plan, rises), rises))
