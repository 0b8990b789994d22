"""A change of sign searched over two steps at once (docs/decisions.md D91 (lowcross)): the cross tier of a
refused mixed plan's last retry (bipedlab.gaits._mixed_cross).

Every walk is checked on the simulated trajectory (computed torque, lambda = 150, exact model, mu = 0.66)
by test_stair_designs._check_walk: each impact admissible (Chevallereau eq. (20), (23) recomputed from the
recorded impulse), the reaction inside the cone, no contact event, every foot on its own tread, the swing
foot never below the staircase.
"""

import pytest

from bipedlab.control.computed_torque import ComputedTorque
from bipedlab.gaits import _mixed_budget as MB
from bipedlab.gaits import _mixed_cross as MX
from bipedlab.gaits import _mixed_transit as MT
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.planning import PlanRefused
from bipedlab.sim import simulate
from bipedlab.sim.simulate import InitialState
from bipedlab.terrain import Staircase
from test_stair_designs import SMALL, TREAD, _check_walk, _mixed

#: Two 7 cm climbs onto two -0.06 m descents: refused by every search before D91 (the second search's
#: transitions land, the descent after each slips or lands inadmissibly, arriving at 4.5-4.9 rad/s).
FORMERLY_REFUSED = (0.07, 0.07, -0.06, -0.06)
#: The grid's (c, c, d, d) rows the cross tier turned (D91), given the retry budget they need.
TURNED = ((0.07, 0.07, -0.06, -0.06), (0.02, 0.02, -0.07, -0.07))


def _margins_positive(m):
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


def _walk(plan, rises):
    """The plan walked as ``bipedlab walk`` walks it (computed torque on the exact model, mu = 0.66)."""
    ct = ComputedTorque(SMALL, plan.reference, bandwidth=SD.BANDWIDTH, outputs=plan.outputs)
    return simulate(SMALL, ct, initial=InitialState(plan.theta0, plan.dtheta0, 0, (0.0, 0.0)),
                    terrain=Staircase(rises=rises, tread=TREAD, start=0.2), steps=len(rises), mu=SD.MU,
                    contact="record")  # fmt: skip


def test_the_cross_retry_walks_a_formerly_refused_change_of_sign():
    """The retry alone (its search aimed at the change of sign before the refused step 3): it plans, the
    transition it chose is one of its clean pairs (the step after it clean from the state it leaves), and the
    plan walks every stair clean on the trajectory."""
    refused = PlanRefused("mixed staircase 0.07, 0.07, -0.06, -0.06: step 3 (onto a rise of -0.06 m from one "
                          "of -0.06 m) would land with an inadmissible impact")  # fmt: skip
    MX.CROSSED.clear()
    MX.SEARCHED.clear()
    plan = MX.retry(SMALL, FORMERLY_REFUSED, TREAD, refused)
    assert MX.CROSSED[-1][:2] == (FORMERLY_REFUSED, "planned")
    assert MX.SEARCHED and MX.SEARCHED[0][0] == 2 and MX.SEARCHED[0][3] > 0  # step 2: clean pairs found
    assert len(plan.reference.tables) == len(FORMERLY_REFUSED)
    _margins_positive(_check_walk(_walk(plan, FORMERLY_REFUSED), FORMERLY_REFUSED))


def test_the_retry_aims_at_the_changes_of_sign_before_the_refused_step():
    assert MX.aims((0.07, 0.07, -0.06, -0.06), 3) == {2}
    assert MX.aims((0.07, 0.07, -0.06, -0.06), 2) == {2}
    assert MX.aims((0.07, 0.07, -0.06, -0.06), -1) == frozenset()
    assert MX.aims((0.05, -0.02, -0.02, -0.02, 0.05, 0.05), 4) == {4}  # step 1 is 3 steps before
    assert MX.aims((0.05, -0.02, -0.02, -0.02, 0.05, 0.05), 3) == {1}
    assert MX.aims((0.05, 0.06, 0.07), 2) == frozenset()  # one sign: no change to aim at
    with pytest.raises(PlanRefused, match="first"):  # one sign: the refusal as it was, nothing searched
        MX.retry(SMALL, (0.05, 0.06, 0.07), TREAD, PlanRefused("first"))


#: The retries' budget (simulated steps, D89 (budget)) the turned rows need: 3030-3760 spent (the cross
#: search 1510-3170 of it), above D89's floor of 2000 for 4 stairs (under which they are refused), within
#: the floor since D91 (4000): they plan under the default budget.
TURNED_BUDGET = 4000
assert MB.limit_for(len(TURNED[0])) >= TURNED_BUDGET


@pytest.mark.slow
@pytest.mark.parametrize("rises", TURNED)
def test_the_grid_rows_the_cross_tier_turned_walk_and_are_refused_without_it(rises, monkeypatch):
    """D91's rows as D91 measured them: without D115's deep transitions (``_mixed_transit.DEEP_TRANSITS``;
    with them D83's second search plans both, before the cross retry)."""
    monkeypatch.setattr(MT, "DEEP_TRANSITS", ())
    MS._mixed_plan.cache_clear()
    MX.CROSSED.clear()  # what this plan records, not an earlier test's
    plan = MS.mixed_staircase_gait(SMALL, rises, TREAD)  # the default budget (D91's floor)
    assert MX.CROSSED[-1][:2] == (rises, "planned")
    _margins_positive(_check_walk(_walk(plan, rises), rises))
    saved = MX.retry
    MS._mixed_plan.cache_clear()
    try:
        MX.retry = lambda model, rises, tread, refused: (_ for _ in ()).throw(refused)
        with pytest.raises(PlanRefused, match=r"mixed staircase .*: step [23] \(onto a rise of -0.0[67] m"):
            MS.mixed_staircase_gait(SMALL, rises, TREAD, retry_budget=TURNED_BUDGET)
    finally:
        MX.retry = saved
        MS._mixed_plan.cache_clear()


@pytest.mark.slow
def test_a_plan_the_second_search_finds_is_not_the_cross_retry_s():
    """(0.09, 0.09, -0.05, -0.05) plans by D83's second search: the cross retry is not reached."""
    MS._mixed_plan.cache_clear()
    MX.CROSSED.clear()
    MT.RETRIED.clear()
    MS.mixed_staircase_gait(SMALL, (0.09, 0.09, -0.05, -0.05), TREAD)
    assert not MX.CROSSED and MT.RETRIED[-1][:2] == ((0.09, 0.09, -0.05, -0.05), "planned")
    MS._mixed_plan.cache_clear()


# -- D100 (cross2): MIXED_REGION's descents to -0.045 m (re-measured after D89-D91); -0.05 m since D104 ------
#: The region's descents before D100 (D73) and before D104 (region3, D100's): the widened parts lie below.
OLD_MIXED_DEEPEST, D100_MIXED_DEEPEST = -0.04, -0.045
#: The region D100 set (its staircases below are drawn in it, as they were verified).
D100_REGION = ((-0.045, -0.01), (0.05, 0.10))
#: The region's lowest climb before D108 (lowclimbmix), and its highest before D120 (budgetsplit).
D104_CLIMB_LOWEST, D108_CLIMB_HIGHEST = 0.05, 0.10


def test_the_flights_of_both_signs_draw_into_the_widened_descents():
    """The 50-step flights of seeds 0-9 (test_mixed_staircase.py's slow BOTH_SIGNS_50, which walks them all)
    draw below D100's region at most seeds (and below D73's at all), so that test verifies the widened part
    (D104 (region3): descents to -0.05 m; D108 (lowclimbmix): climbs from 0.04 m; D120 (budgetsplit): climbs
    to 0.11 m)."""
    (dlo, dhi), (ulo, uhi) = MS.MIXED_REGION[(SMALL.name, 362)]
    assert dlo == -0.05 and (ulo, uhi) == (0.04, 0.11)
    flights = [MS.random_staircase(SMALL.name, TREAD, 50, seed=s, sign=0) for s in range(10)]
    # and into the widened climbs (D108 (lowclimbmix): from 0.04 m, 0.05 m before): the lowest climb of
    # most flights is below 0.05 m, and one is on the 0.04 m junction of the climb families
    lowest = [min(r for r in rises if r > 0.0) for rises in flights]
    assert all(x >= ulo for x in lowest) and sum(x < D104_CLIMB_LOWEST for x in lowest) >= 6
    assert min(lowest) < ulo + 0.001
    deepest = [min(rises) for rises in flights]
    assert all(d >= dlo for d in deepest) and all(d < OLD_MIXED_DEEPEST for d in deepest)
    assert sum(d < D100_MIXED_DEEPEST for d in deepest) >= 6 and min(deepest) < dlo + 0.001
    # and into the widened climbs (D120 (budgetsplit): to 0.11 m, 0.10 m before): nine of ten climb above
    highest = [max(rises) for rises in flights]
    assert all(x <= uhi for x in highest) and sum(x > D108_CLIMB_HIGHEST for x in highest) >= 8


@pytest.mark.parametrize("seed", [0, 9])
def test_a_change_of_sign_from_the_widened_descents_walks(seed):
    """Seed 0's first 6 stairs (drawn in D100's region) climb 0.096 m out of a -0.045 m stair, seed 9's
    descend -0.044 m after a 0.099 m climb: both below the region before D100, each walked clean on the
    trajectory."""
    rises = MS.random_staircase(SMALL.name, TREAD, 6, seed=seed, sign=0, region=D100_REGION)
    assert any((a > 0) != (b > 0) and min(a, b) < OLD_MIXED_DEEPEST  # a change of sign at a widened descent
               for a, b in zip(rises, rises[1:], strict=False))  # fmt: skip
    _margins_positive(_check_walk(_mixed(rises), rises))


# -- D100 (cross2): where the pair search finds no clean pair, the descent after the transition searched --
#: The grid's (c, c, d, d) rows refused by D91's cross tier (best pair scores -0.91, -0.77) that the search of
#: the next descent turns, and the retries' budget they spend (5389, 5228 simulated steps: above the floor of
#: 4000 for 4 stairs, so refused by default).
NEXT_TURNED = ((0.01, 0.01, -0.06, -0.06), (0.01, 0.01, -0.07, -0.07))
NEXT_BUDGET = 5600


class _Result:
    """A stand-in for a simulated step: ``s`` is the score step_score gives it."""

    def __init__(self, s):
        self.s = s


def test_the_next_descent_is_searched_for_the_best_transitions_states_within_its_evaluations(monkeypatch):
    """next_searched's logic alone (no simulation): the NEXT_SEARCHED best transitions by pair score, each
    searched from its own next state, at most NEXT_EVALS simplex evaluations beside the starts; a clean next
    step (scored > 0 and clean by the plan's check) gives the pair min(transition alone, next)."""
    starts = [(0.1 * i, 1.0) for i in range(5)]
    monkeypatch.setattr(MT, "_parametrised", lambda *a: ((lambda x: tuple(x)), starts))
    monkeypatch.setattr(MT, "step_score", lambda model, r, *a: r.s)
    calls = {}

    def try_next(table, nxt):  # state "good": clean once x0 passes 0.55; state "bad": never clean
        calls[nxt.name] = calls.get(nxt.name, 0) + 1
        s = table[0] - 0.55 if nxt.name == "good" else -0.5 - abs(table[0])
        return _Result(s), (0.1 if s > 0.0 else None)

    class State:
        def __init__(self, name):
            self.name, self.theta, self.dtheta = name, (0.0,), (0.0,)

    near = [(-0.3, 0.2, ("t-good",), State("good")), (-0.2, 0.3, ("t-bad",), State("bad")),
            (-0.9, 0.1, ("t-worst",), State("worst")), (-0.95, 0.1, ("t-4",), State("fourth"))]
    MX.NEXT_FOUND.clear()
    out = MX.next_searched(SMALL, (0.01, 0.01, -0.07, -0.07), TREAD, None, 1, near, try_next)
    assert set(calls) == {"good", "bad", "worst"}  # the three best by pair score, not the fourth
    assert all(n <= len(starts) + MX.NEXT_EVALS for n in calls.values())
    assert calls["bad"] > len(starts)  # no clean start: its simplex ran
    assert len(out) == 1 and out[0][1] == ("t-good",)
    assert all(t[0] > 0.55 for t in out[0][2])  # the clean next tables only, the best first
    assert out[0][0] == pytest.approx(min(0.2, out[0][2][0][0] - 0.55))  # min(alone, the best next)
    assert MX.NEXT_FOUND[-1][:3] == (1, 3, 1)


@pytest.mark.slow
@pytest.mark.parametrize("rises", NEXT_TURNED)
def test_the_grid_rows_the_next_descent_search_turns_walk(rises, monkeypatch):
    """D100's rows as D100 measured them: without D115's deep transitions (``_mixed_transit.DEEP_TRANSITS``;
    with them the second search plans both under the default budget, tests/test_mixed_deep_transits.py)."""
    monkeypatch.setattr(MT, "DEEP_TRANSITS", ())
    MS._mixed_plan.cache_clear()
    MX.CROSSED.clear()
    MX.NEXT_FOUND.clear()
    try:
        plan = MS.mixed_staircase_gait(SMALL, rises, TREAD, retry_budget=NEXT_BUDGET)
        assert MX.CROSSED[-1][:2] == (rises, "planned")
        assert MX.NEXT_FOUND and MX.NEXT_FOUND[0][0] == 2 and MX.NEXT_FOUND[0][2] > 0  # the next search's
        _margins_positive(_check_walk(_walk(plan, rises), rises))
        MS._mixed_plan.cache_clear()
        with pytest.raises(PlanRefused, match=r"step 2 \(onto a rise of -0.0[67] m from one of 0.01 m\)"):
            MS.mixed_staircase_gait(SMALL, rises, TREAD)  # the default budget (4000) is spent first
    finally:
        MS._mixed_plan.cache_clear()


# -- D114 (lowmix2): the cross retry's two defects D108 found, mended ---------------------------------------
def test_the_cross_retry_aims_at_the_first_refusal_s_changes_and_its_second_search_is_its_own(monkeypatch):
    """The retry's logic alone (no simulation: each search's start refused at once). Where no change of sign
    lies within AIM_BEFORE steps before the furthest refusal (step 4, the change at 1), it aims at those
    before the plain search's refusal (step 1) instead of returning unsearched; and the search's flags carry
    its aims, so that a second search aimed at other changes of sign is not taken for a repeat of the first
    (D108: its flags lacked them and the budget's repeat check returned the first one's refusal)."""
    rises = (0.047, -0.046, -0.048, -0.048, -0.045, 0.038, 0.04, -0.02, -0.02)
    first = PlanRefused("mixed staircase: step 1 (onto a rise of -0.046 m from one of 0.047 m) would scuff")
    first.furthest_refusal = PlanRefused("mixed staircase: step 4 (onto a rise of -0.045 m) would scuff")
    seen = []  # (aims, flags) of each search begun

    def begin(search, flags, design_rises, designs):
        seen.append((frozenset(MX._AT), flags))
        return PlanRefused(f"mixed staircase: step {6 if len(seen) == 1 else 7} (onto a rise) would slip")

    monkeypatch.setattr(MB, "begin", begin)
    with pytest.raises(PlanRefused) as e:
        MX.retry(SMALL, rises, TREAD, first)
    assert e.value is first  # refused: the plain search's refusal, unchanged
    assert [a for a, _ in seen] == [{1}, {5}]  # aimed at step 1 (the first's), then before step 6's refusal
    assert seen[0][1] != seen[1][1] and seen[0][1][-1] == (1,) and seen[1][1][-1] == (5,)
    assert MX.aims(rises, 4) == frozenset() and MX.aims(rises, 1) == {1}
