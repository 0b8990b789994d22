"""Random descents over more of the small biped's descent range: the "deep" tier of the mixed plan
(docs/decisions.md D81 (mixdeep), bipedlab.gaits._mixed_deep): where the plan of the tabulated shapes is
refused, the search again with a held descent step searched for the post-impact state.

Every walk is checked on the simulated trajectory (computed torque, lambda = 150, exact model,
mu = 0.66) by test_stair_designs._check_walk: each impact admissible (Chevallereau eq. (20), (23)
recomputed from the recorded impulse), the reaction inside the cone, no contact event, every foot on
its own tread, the swing foot never below the staircase.
"""

import numpy as np
import pytest

from bipedlab.gaits import _mixed_deep as MD
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.planning import PlanRefused
from test_stair_designs import SMALL, TREAD, _check_walk, _mixed

KEY = ("tzafestas-small", 362)
#: The deepest random descent verified before D81 (D73): the tabled plan's.
OLD_DEEPEST = -0.04
#: The depth D81 verified its 50- and 100-step staircases at (deeper since D90 (deepjoint)).
D81_DEEPEST = -0.045
#: A 10-step uniform random descent over the whole range (-0.07 ... -0.01 m) that the tabled plan refuses
#: at step 2 (-0.011 -> -0.051 m) and the deep retry plans in ~1.2 s of CPU (quick). No 10-step staircase
#: drawn to -0.045 m at seeds 0-9 needs the retry (their first refusals come later).
QUICK_SEED = 8


def test_the_deep_draws_are_reproducible_and_inside_what_a_step_takes():
    rises = MS.random_staircase(KEY[0], TREAD, 12, seed=2, deepest=-0.07)
    a = list(MD.deep_options(5, rises))
    b = list(MD.deep_options(5, rises))
    assert a == b and len(a) == len(MD.DEEP_COVER) + MD.DEEP_DRAWS
    assert a != list(MD.deep_options(6, rises))  # seeded by the step and its rises
    x = np.array([[o[n] for n in MD.DEEP_NAMES] for o in a])
    assert np.all(x >= 0.0) and np.all(x[:, 6] <= 1.2)
    box = x[len(MD.DEEP_COVER) + 1::2]  # every other draw is uniform in the box
    assert np.all(box >= MD.DEEP_LO) and np.all(box <= MD.DEEP_HI)
    assert MD.haste(_Arrival(MD.DEEP_CALM - 0.1)) == 0.0
    assert MD.haste(_Arrival(MD.DEEP_CALM + 0.2)) == pytest.approx(0.2 * MD.DEEP_HASTE)
    assert MD.hasty(_Arrival(MD.DEEP_FASTEST + 0.01)) and not MD.hasty(_Arrival(MD.DEEP_FASTEST - 0.01))


class _Arrival:
    """A result whose one impact arrives at ``rate`` (rad/s)."""

    def __init__(self, rate):
        imp = type("Impact", (), {"dtheta_minus": np.array([rate, 0.0, 0.0, 0.0, 0.0])})
        self.impacts = (imp,)


def test_random_descents_are_drawn_down_to_the_new_depth():
    deepest = MS.RANDOM_DESCENT_DEEPEST[KEY]
    assert deepest < OLD_DEEPEST
    rises = np.array(MS.random_staircase(KEY[0], TREAD, 400, seed=3))
    assert rises.min() >= deepest and rises.min() < deepest + 0.002 and rises.max() <= -0.01


def test_a_10_step_random_descent_over_the_whole_range_is_walked_by_the_deep_tier():
    """Refused by the tabulated shapes (a jump of 4 cm down: the foot comes down on the stance tread before
    its nose), planned by the retry with the searched step, and walked clean."""
    rises = MS.random_staircase(KEY[0], TREAD, 10, seed=QUICK_SEED, deepest=-0.07)
    assert min(rises) < MS.RANDOM_DESCENT_DEEPEST[KEY] and max(np.abs(np.diff(rises))) > 0.03
    MS._mixed_plan.cache_clear()
    try:
        with pytest.raises(PlanRefused, match="on the nominal model"):
            MS._mixed_tabled(SMALL, rises, TREAD)
        m = _check_walk(_mixed(rises), rises)
    finally:
        MS._mixed_plan.cache_clear()
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


def test_the_d67_staircase_with_a_7_cm_middle_stair_now_walks():
    """(-0.02, -0.07, -0.02): refused at step 2 (D67, D73: the foot slipped onto -0.02 m after -0.07 m),
    planned by the deep retry since D81."""
    rises = (-0.02, -0.07, -0.02)
    MS._mixed_plan.cache_clear()
    try:
        with pytest.raises(PlanRefused, match=r"step 2 \(onto a rise of -0.02 m from one of -0.07 m\)"):
            MS._mixed_tabled(SMALL, rises, TREAD)
        _check_walk(_mixed(rises), rises)
    finally:
        MS._mixed_plan.cache_clear()


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_seeded_uniform_random_descents_of_50_steps_in_the_new_range_walk(seed):
    rises = MS.random_staircase(KEY[0], TREAD, 50, seed=seed, deepest=D81_DEEPEST)  # D81's staircases
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(8))
def test_seeded_uniform_random_descents_of_100_steps_in_the_new_range_walk(seed):
    rises = MS.random_staircase(KEY[0], TREAD, 100, seed=seed, deepest=D81_DEEPEST)  # D81's staircases
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_seeded_random_walks_of_1_cm_down_to_the_deepest_row_walk(seed):
    """Over the whole tabulated range -0.07 ... -0.01 m; seed 7 was refused at step 29 before D81."""
    rises = MS.random_staircase(KEY[0], TREAD, 50, seed=seed, step=0.01, deepest=-0.07)
    _check_walk(_mixed(rises), rises)


def test_the_braking_search_brakes_only_onto_a_stair_before_a_deep_one():
    """D138 (brake): step j brakes where stair j + 1 is deeper than BRAKE_BELOW, never at the last stair."""
    rises = (-0.02, -0.03, -0.05, -0.058, -0.02, -0.046)
    assert [MD.brakes(rises, j) for j in range(len(rises))] == [False, True, True, False, True, False]
    assert MD.BRAKE_BELOW == MS.DEEP_BELOW  # the deep stairs' own bound (D73)


def test_the_braking_search_runs_last_after_the_joint_retry(monkeypatch):
    """D138 (brake): in a refused random descent the braking search is the last retry, after the deep and
    the joint ones (so a plan found before is unchanged bit for bit), its refusal the plain search's."""
    calls = []
    first = PlanRefused("the plain search's refusal")

    def search(model, rises, tread, junction, **kw):
        calls.append(tuple(sorted(k for k, v in kw.items() if v)))
        raise PlanRefused(f"refused {calls[-1]}")

    monkeypatch.setattr(MS, "_mixed_search", search)
    monkeypatch.setattr(MS._mixed_cross, "retry", lambda *a: (_ for _ in ()).throw(PlanRefused("cross")))
    rises = (-0.02, -0.05, -0.03, -0.05, -0.02)
    with pytest.raises(PlanRefused, match="the plain search's refusal"):
        MS._mixed_retried(SMALL, rises, TREAD, first)
    assert calls == [("deep",), ("deep", "pair"), ("brake", "deep")]


@pytest.mark.slow
def test_a_random_descent_to_6_cm_refused_before_is_planned_by_the_braking_search_and_walks():
    """D138 (brake): -0.06 m, seed 2 (D137: the deep retry stopped at step 49 by its own bound, the joint
    retry at step 49 by its own, refused under any budget) is planned by the braking search when the
    budget leaves it 3804 new steps (10 939 in all: under 15 000, not under the planner's own 7500), and
    walks clean."""
    from bipedlab.gaits import _mixed_budget as MB

    rises = MS.random_staircase(KEY[0], TREAD, 50, seed=2, sign=-1, deepest=-0.06)
    MS._mixed_plan.cache_clear()
    try:
        plan = MS.mixed_staircase_gait(SMALL, rises, TREAD, retry_budget=15000)
        assert [e["search"] for e in MB.LAST[0].searches][-1] == "brake"
        from stair_checks import walk_plan

        m = _check_walk(walk_plan(SMALL, plan, rises, TREAD), rises, tread=TREAD, model=SMALL)
    finally:
        MS._mixed_plan.cache_clear()
    assert m["impulse"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0
