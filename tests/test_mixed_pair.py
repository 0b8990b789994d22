"""Random descents deeper than the deep tier's: two descents of the mixed plan searched jointly
(docs/decisions.md D90 (deepjoint), bipedlab.gaits._mixed_pair): where the deep retry is refused, the
search once more, a step with no clean candidate sending the step before it into a joint search.

Every walk is checked on the simulated trajectory (computed torque, lambda = 150, exact model,
mu = 0.66) by test_stair_designs._check_walk: each impact admissible (Chevallereau eq. (20), (23)
recomputed from the recorded impulse), the reaction inside the cone, no contact event, every foot on
its own tread, the swing foot never below the staircase.
"""

import numpy as np
import pytest

from bipedlab.gaits import _mixed_deep as MD
from bipedlab.gaits import _mixed_pair as MP
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.planning import PlanRefused
from test_stair_designs import SMALL, TREAD, _check_walk, _mixed

KEY = ("tzafestas-small", 362)
#: The deepest random descent verified before D90 (D81 (mixdeep)).
OLD_DEEPEST = -0.045
#: The depth the 100-step staircases were verified at, seeds 0-7 (D90 (deepjoint)); deeper since D122
#: (uniformedge), verified at 50 steps, seeds 0-9.
D90_DEEPEST = -0.0475
#: An 8-step uniform random descent over the whole range (-0.07 ... -0.01 m): after the -0.067 m stair a jump
#: of 2 cm up (-0.047 m), then -0.045 m; refused by the tabled plan and by the deep retry, planned by the
#: joint search (~5 s of CPU for the three searches; quick).
QUICK_SEED = 5
#: The retries' budget (simulated steps, D89 (budget)) it is planned with: the default for 8 stairs, 2000, is
#: spent by the deep retry and the joint search before the plan is made.
QUICK_BUDGET = 3000


def test_the_joint_draws_are_reproducible_and_differ_between_the_two_steps():
    rises = MS.random_staircase(KEY[0], TREAD, 12, seed=2, deepest=-0.07)
    a = list(MP.pair_options(5, rises))
    assert a == list(MP.pair_options(5, rises)) and len(a) == MP.PAIR_DRAWS
    assert a != list(MP.pair_options(5, rises, salt=1)) and a != list(MP.pair_options(6, rises))
    x = np.array([[o[n] for n in MD.DEEP_NAMES] for o in a])
    assert np.all(x >= 0.0) and np.all(x[:, 6] <= 1.2)
    box = x[1::2]  # every other draw is uniform in the deep tier's box
    assert np.all(box >= MD.DEEP_LO) and np.all(box <= MD.DEEP_HI)
    own = MP._own(KEY[0], -0.03, TREAD)
    assert [o["step_time"] / own[0]["step_time"] for o in own] == pytest.approx(MP.OWN_PACES)


def test_only_a_descent_between_descents_is_searched_jointly():
    rises = (-0.02, -0.05, -0.02, 0.05, -0.03)
    assert [MP.wanted(rises, j) for j in range(len(rises))] == [False, True, False, False, False]


def test_random_descents_are_drawn_down_to_the_new_depth():
    deepest = MS.RANDOM_DESCENT_DEEPEST[KEY]
    assert deepest < OLD_DEEPEST
    rises = np.array(MS.random_staircase(KEY[0], TREAD, 400, seed=3))
    assert rises.min() >= deepest and rises.min() < deepest + 0.002 and rises.max() <= -0.01


@pytest.mark.parametrize("joins", [False, True], ids=["deep-as-D90", "deep-turns-joint"])
def test_a_deep_stair_then_a_shallower_one_walks_by_the_joint_search_or_the_deep_retrys_splice(monkeypatch,
                                                                                                 joins):
    """The plan's own chain of searches, recorded: the tabled search and the deep retry refuse it (from the
    deep stair's clean steps no step onto the shallower ones is clean), the joint search plans it, and the
    plan walks clean. Since D122 (uniformedge) the deep retry of descents only splices where it stalls, and
    then it plans it itself (``joins``; without it, with ``JOIN_TIER`` empty, the chain as D90 measured)."""
    if not joins:
        monkeypatch.setattr(MP, "JOIN_TIER", set())
    rises = MS.random_staircase(KEY[0], TREAD, 8, seed=QUICK_SEED, deepest=-0.07)
    assert min(rises) < MS.RANDOM_DESCENT_DEEPEST[KEY] and max(np.diff(rises)) > 0.015  # deep, then up
    searched, search = [], MS._mixed_search

    def recorded(*args, **kw):
        try:
            out = search(*args, **kw)
        except PlanRefused:
            searched.append((kw.get("deep", False), kw.get("pair", False), "refused"))
            raise
        searched.append((kw.get("deep", False), kw.get("pair", False), "planned"))
        return out

    monkeypatch.setattr(MS, "_mixed_search", recorded)
    MS._mixed_plan.cache_clear()
    try:
        # D89's default retry budget for 8 stairs (2000 simulated steps) is spent before the joint search
        # ends; with QUICK_BUDGET the plan is made, cached, and the walk below walks it
        MS.mixed_staircase_gait(SMALL, rises, TREAD, retry_budget=QUICK_BUDGET)
        _check_walk(_mixed(rises), rises)  # every impact admissible, the reaction in the cone, no event
    finally:
        MS._mixed_plan.cache_clear()
    if joins:
        assert searched == [(False, False, "refused"), (True, False, "planned")]
    else:
        assert searched == [(False, False, "refused"), (True, False, "refused"), (True, True, "planned")]


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_seeded_uniform_random_descents_of_50_steps_in_the_new_range_walk(seed):
    rises = MS.random_staircase(KEY[0], TREAD, 50, seed=seed)
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(8))
def test_seeded_uniform_random_descents_of_100_steps_in_the_new_range_walk(seed):
    rises = MS.random_staircase(KEY[0], TREAD, 100, seed=seed, deepest=D90_DEEPEST)  # D90's staircases
    _check_walk(_mixed(rises), rises)


def test_the_random_walks_of_descents_draw_to_the_depth_they_were_verified_at():
    """The 1 cm walks to -0.0475 m were refused at seeds 7 and 9 (D90), so they drew to D81's -0.045 m; since
    D177 they draw to the table's deepest held row, -0.07 m (D175's measurement), deeper than the uniform
    draws; an explicit depth still draws to it."""
    walk = np.array(MS.random_staircase(KEY[0], TREAD, 400, seed=3, step=0.01))
    deepest = MS.RANDOM_WALK_DESCENT_DEEPEST[KEY]
    assert deepest == -0.07 < MS.RANDOM_DESCENT_DEEPEST[KEY]
    assert walk.min() >= deepest and walk.min() < deepest + 0.002
    old = np.array(MS.random_staircase(KEY[0], TREAD, 400, seed=3, step=0.01, deepest=OLD_DEEPEST))
    assert old.min() >= OLD_DEEPEST and old.min() < OLD_DEEPEST + 0.002


def test_the_deep_retry_turns_joint_only_in_a_staircase_of_descents_only():
    """D122 (uniformedge): where the deep retry's furthest step stalls it splices as the joint search does,
    only in a staircase of descents of the small biped at 0.362 m and, since D147 (tiers), 0.40 m (a
    staircase with a climb keeps its plans bit for bit), after JOIN_STALL simulated steps a stair."""
    down = (-0.02, -0.05, -0.03)
    assert MP.joins(KEY[0], down, TREAD) and not MP.joins(KEY[0], (*down, 0.05), TREAD)
    assert MP.joins(KEY[0], down, 0.4) and not MP.joins(KEY[0], (*down, 0.05), 0.4)  # D147
    assert not MP.joins(KEY[0], down, 0.42) and not MP.joins("tzafestas-human", down, 0.533)
    assert MP.stalled(MP.JOIN_STALL * 50, 50) and not MP.stalled(MP.JOIN_STALL * 50 - 1, 50)


def test_the_joint_retry_resumes_from_the_deep_retrys_frames_only_past_50_stairs_of_descents():
    """D129 (hundred): a staircase of descents only longer than RESUME_STAIRS has its joint retry resume
    from the deep retry's furthest frames (kept per plan); 50 stairs, a climb or another biped keep the
    joint retry searching from step 1 (their plans bit for bit)."""
    down = tuple(-0.02 - 0.001 * (i % 7) for i in range(MP.RESUME_STAIRS + 1))
    assert MP.resumes(KEY[0], down, TREAD) and not MP.resumes(KEY[0], down[:MP.RESUME_STAIRS], TREAD)
    assert not MP.resumes(KEY[0], (*down, 0.05), TREAD) and not MP.resumes(KEY[0], down, 0.42)
    assert not MP.resumes("tzafestas-human", down, 0.533)


def test_the_deep_retrys_kept_frames_are_the_plans_own_and_copied():
    """D129: :func:`keep` copies each frame (the search goes on changing its own), :func:`resumed` hands a
    copy again, only to a search of the same staircase of the same plan; none without a plan under way,
    and none once that plan has ended (:func:`kept_for` drops them)."""
    from bipedlab.gaits import _mixed_budget as MB

    rises = (-0.02, -0.03, -0.04)
    frames = [["s0", ["a", "b"], 0, None], ["s1", ["c"], 1, ("ctx",)]]
    MP.keep(frames, (2, None), rises)  # no plan under way: nothing kept
    assert MP.resumed(rises) is None
    with MB.budgeted(100) as b, MP.kept_for(b):
        MP.keep(frames, (2, "walk"), rises)
        frames[1][2] += 1  # the search goes on with its own frames
        frames[0][1] = ["z"]
        got, fail = MP.resumed(rises)
        assert got == [["s0", ["a", "b"], 0, None], ["s1", ["c"], 1, ("ctx",)]] and fail == (2, "walk")
        got[1][2] += 5  # a resumed search's steps leave the kept frames as they were
        assert MP.resumed(rises)[0][1][2] == 1
        assert MP.resumed(rises[:2]) is None  # another staircase's search
        with MB.budgeted(100):  # a plan inside the plan: its own
            assert MP.resumed(rises) is None
    assert MP.resumed(rises) is None and b not in MP._KEPT


#: D129 (hundred): the seeds of 0-3 whose 100 uniform descents to RANDOM_DESCENT_DEEPEST (-0.055 m, verified
#: at 50 steps) plan and walk: 0 and 3 by the deep retry (as on main), 2 by the joint retry resumed from the
#: prefix the deep retry's whole-plan walk verified (refused on main: the joint retry, afresh, stopped by its
#: own bound at step 96). Seed 1 is refused with the budget spent (it plans with 17 450 of the 15 000).
DEEPEST_100_SEEDS = (0, 2, 3)


@pytest.mark.slow
@pytest.mark.parametrize("seed", DEEPEST_100_SEEDS)
def test_seeded_uniform_random_descents_of_100_steps_at_the_50_step_depth_walk(seed):
    from bipedlab.gaits import _mixed_budget as MB

    assert MS.RANDOM_DESCENT_DEEPEST[KEY] == -0.055
    rises = MS.random_staircase(KEY[0], TREAD, 100, seed=seed)
    MS._mixed_plan.cache_clear()  # planned here, so that LAST is this plan's budget
    r = _mixed(rises)
    chain = [(s["search"], s["refusal"] is None) for s in MB.LAST[0].searches]
    deep = [("plain", False), ("deep", True)]
    assert chain == ([("plain", False), ("deep", False), ("pair", True)] if seed == 2 else deep)
    _check_walk(r, rises)


def test_random_walks_of_descents_of_other_steps_keep_their_draws_of_before_d177():
    """review20: D177 moved the 1 cm walks' default to -0.07 m (measured for 1 cm only), and with it every
    step's; the 2 cm walks drawn to -0.07 m plan 7 of 10 (seed 4 refused at step 48), to -0.045 m 9 of 10. A
    walk of another step draws to ``OTHER_STEP_WALK_DESCENT_DEEPEST`` (-0.045 m, its draws before D177);
    seed 4's 2 cm walk, refused when drawn to -0.07 m, plans and walks clean."""
    assert MS.OTHER_STEP_WALK_DESCENT_DEEPEST[KEY] == OLD_DEEPEST
    for step in (0.02, 0.005):
        walk = MS.random_staircase(KEY[0], TREAD, 400, seed=3, step=step)
        assert walk == MS.random_staircase(KEY[0], TREAD, 400, seed=3, step=step, deepest=OLD_DEEPEST)
        assert OLD_DEEPEST <= min(walk) < OLD_DEEPEST + 0.002
    assert min(MS.random_staircase(KEY[0], TREAD, 400, seed=3, step=0.01)) < -0.068  # 1 cm: D177's depth
    rises = MS.random_staircase(KEY[0], TREAD, 50, seed=4, step=0.02)
    _check_walk(_mixed(rises), rises)
