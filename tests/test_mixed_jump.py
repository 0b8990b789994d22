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


#: Seed 7's state at step 41 of its 50 uniform climbs from 0.01 m (0.037 -> 0.098 m, after 0.01, 0.093,
#: 0.025, 0.037 m), as the jump retry's search reached it (D142 (highriser)): the post-impact angles and
#: rates, the stance leg and its foot, 7 cm short of its foothold.
SEED7_STEP41 = ((0.05064939567668514, -0.705140740149943, 0.046085863173940055, -0.2905337855538553,
                 -0.37267955041790757),
                (2.7444831850012736, -1.0888142209763108, 1.1822930920485315, -0.5542687723637317,
                 -1.7612665855949416),
                1, (14.790957469244425, 2.3209999999999904))  # fmt: skip


def _one_step(rises, table, state, k):
    """Step k - 1 of ``rises`` simulated from ``state`` as the mixed plan simulates it: (result, the plan's
    clean margin or None)."""
    from bipedlab.control.computed_torque import ComputedTorque, torso_vertical_outputs
    from bipedlab.gaits.reference import StepReference
    from bipedlab.sim import simulate
    from bipedlab.terrain import Staircase

    ct = ComputedTorque(SMALL, StepReference((table,)), bandwidth=MS.BANDWIDTH,
                        outputs=torso_vertical_outputs(SMALL))  # fmt: skip
    r = simulate(SMALL, ct, initial=state, terrain=Staircase(rises=rises, tread=TREAD, start=0.2), steps=1,
                 mu=MS.MU, contact="record")  # fmt: skip
    return r, MS._clean_margin(r, rises, TREAD, k, 0.1 * SMALL.total_mass * SMALL.gravity)


def test_a_high_riser_after_a_low_stair_trips_by_its_design_and_lands_by_its_own_climbs():
    """D142: from seed 7's step-41 state the plan's own step (the slewed design re-anchored) trips on the
    riser and none of the paced grid lands clean (D136); of the high riser's climbs (slower, the fall later,
    the touchdown at the stride to the foothold) several do."""
    import numpy as np

    from bipedlab.gaits.stair_designs import model_options, stair_design
    from bipedlab.gaits.tzafestas import stair_gait
    from bipedlab.sim.simulate import InitialState

    rises = MS.random_staircase(NAME, TREAD, 50, seed=7, sign=1, lowest=0.01)
    assert rises[38:43] == (0.093, 0.025, 0.037, 0.098, 0.061)
    assert MC.high_riser(rises, 41) and MC.high_riser(rises, 38)  # 6.1 cm up from 0.037 m, 8.3 from 0.01 m
    assert not any(MC.high_riser(rises, j) for j in (39, 40, 42))  # a drop, a 1.2 cm rise, a drop
    th, dth, stance, foot = SEED7_STEP41
    th, dth = np.array(th), np.array(dth)
    state = InitialState(th, dth, stance, foot)
    design = stair_design(NAME, MS._design_rises(rises, MS._junctions(NAME, TREAD))[41], TREAD, bands=False)
    opts = {**model_options(NAME), **design}
    reach = opts.pop("reach", 0.0)
    own = stair_gait(SMALL, rises[41], tread=TREAD + reach, post_impact=(th, dth), **opts).reference.tables[1]
    r, margin = _one_step(rises, own, state, 42)
    assert margin is None and not r.impacts and "TRIP" in {e.kind.name for e in r.events}
    paced = MC.paced_climbs(SMALL, rises[41], TREAD, design, th, dth)
    assert len(paced) >= 48 and all(_one_step(rises, t, state, 42)[1] is None for t in paced)
    stride = 42 * TREAD - foot[0]
    assert 0.41 < stride < 0.42  # 5 cm longer than a tread
    high = MC.high_riser_climbs(SMALL, rises[41], TREAD, design, th, dth, stride)
    assert len(high) == 2 * len(MC.HIGH_PACES) * len(MC.HIGH_SHIFTS)  # its own rise's shape and the design's
    clean = [m for m in (_one_step(rises, t, state, 42)[1] for t in high) if m is not None]
    assert len(clean) >= len(high) // 3 and min(clean) > 0.5  # clean, with a support margin to spare


def test_the_jump_retry_tries_a_high_riser_s_climbs_only_by_a_refused_step(monkeypatch):
    """D142: the jump tier's high riser climbs come in only at a high riser (or the step after one) near a
    refusal of the retry (``_HIGH``); with none there the search's flags are those it had (so the budget's
    repeats read as before) and no high riser climb is built: a plan the retry found with no high riser near
    its refusals is unchanged bit for bit."""
    rises = (0.03, 0.031, 0.09, 0.085, 0.02, 0.021, 0.022)
    assert [MC.high_riser(rises, j) for j in range(len(rises))] == [False, False, True] + [False] * 4
    assert MJ._near_high(rises, 1) == {2} == MJ._near_high(rises, 3)  # two steps after it to one before it
    assert MJ._near_high(rises, 4) == frozenset() == MJ._near_high(rises, 5)
    MJ._AT.update({1, 2})
    try:
        assert MJ.flags() == (MJ.TIER, (1, 2))
        built = []
        monkeypatch.setattr(MC, "high_riser_climbs", lambda *a: built.append(a) or [])
        assert MJ._high_tables(SMALL, rises, TREAD, None, 2, None, None, None) == [] and not built
        MJ._high({2})
        assert MJ.flags() == (MJ.TIER, (1, 2), ("high", (2,)))
        state = type("S", (), {"foot": (0.5, 0.03)})()
        MJ._high_tables(SMALL, rises, TREAD, [None] * 7, 3, "th", "dth", state)  # the step after it too
        assert len(built) == 1 and built[0][1:] == (0.085, TREAD, None, "th", "dth", 4 * TREAD - 0.5)
    finally:
        MJ._AT.clear()
        MJ._clear()
    assert not MJ._HIGH
    # the refusal handed to the retry counts only where the retries before it left less than half the budget
    from bipedlab import models
    from bipedlab.gaits import _mixed_budget as MB

    assert not MJ._high_first(SMALL, TREAD)  # no plan under way: no budget
    with MB.budgeted(7500) as b:
        assert not MJ._high_first(SMALL, TREAD)
        b.spent = 5261  # as seed 7's paced retry leaves it (30 % left)
        assert MJ._high_first(SMALL, TREAD)
        assert not MJ._high_first(models.get("tzafestas-human"), 0.533)  # not measured so: HIGH_FIRST
