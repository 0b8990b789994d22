"""The sign-joint retry of a mixed plan (docs/decisions.md D127 (signtier), bipedlab.gaits._mixed_signjoint):
a climb onto a deep descent and the descents after it searched in one search, with the transit retry's
posed and searched steps and the deep retry's held descents; the plan's last retry, after the resumed ones,
and since D135 (smallchain) also early, before the deep retry, where the refusals' features call for it.
The quick tests simulate nothing (one search draws its first step from a budget of none and stops); the
slow one plans and walks the 50-step flight D127 measured it to turn, under the default budget (D135)."""

import pytest

from bipedlab import models
from bipedlab.gaits import _mixed_budget as MB
from bipedlab.gaits import _mixed_signjoint as SJ
from bipedlab.gaits import _mixed_transit as MT
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.planning import PlanRefused

SMALL, HUMAN = models.get("tzafestas-small"), models.get("tzafestas-human")
TREAD = 0.362


def test_the_retry_is_wanted_only_at_a_climb_onto_a_deep_descent_followed_by_a_descent():
    assert SJ.wanted(SMALL, (0.06, -0.05, -0.05, 0.04), TREAD)
    assert SJ.wanted(HUMAN, (0.06, -0.05, -0.05, 0.04), 0.533)  # the human has the deep tier too
    assert not SJ.wanted(SMALL, (0.06, -0.05, 0.04, 0.04), TREAD)  # no descent after the deep one
    assert not SJ.wanted(SMALL, (0.06, -0.04, -0.05, 0.04), TREAD)  # the transition's descent not deep
    assert not SJ.wanted(SMALL, (-0.05, -0.05, -0.05), TREAD)  # one sign: no climb before it
    assert not SJ.wanted(SMALL, (0.06, -0.05, -0.05, 0.04), 0.42)  # no deep tier at this tread
    assert -0.05 < MS.DEEP_BELOW  # the staircases above are deep where they say


def test_a_staircase_it_does_not_want_is_refused_with_the_first_refusal_and_no_search(monkeypatch):
    def no_search(*a, **k):
        raise AssertionError("searched")

    monkeypatch.setattr(MS, "_mixed_search", no_search)
    first = PlanRefused("mixed staircase 0.06, ...: step 1")
    with pytest.raises(PlanRefused) as e:
        SJ.retry(SMALL, (0.06, -0.04, -0.04), TREAD, first)
    assert e.value is first


def test_its_search_has_the_posed_and_deep_tiers_under_its_own_name_and_its_refusal_is_the_first(monkeypatch):
    calls = []

    def search(model, rises, tread, junction, **kw):
        calls.append((junction, kw))
        raise PlanRefused("mixed staircase ...: step 7 (the search's own)")

    monkeypatch.setattr(MS, "_mixed_search", search)
    first = PlanRefused("mixed staircase 0.06, ...: step 1")
    with pytest.raises(PlanRefused) as e:
        SJ.retry(SMALL, (0.06, -0.05, -0.05), TREAD, first)
    assert e.value is first
    assert calls == [(False, dict(posed=1, deep=True, name=SJ.TIER))]


def test_it_runs_last_after_the_resumed_retries_and_not_where_they_plan(monkeypatch):
    rises = (0.06, -0.05, -0.05, 0.04)
    first = PlanRefused("mixed staircase 0.06, ...: step 1")
    log = []

    def refused(name):
        def run(*a, **k):
            log.append(name)
            raise first

        return run

    monkeypatch.setattr(MS, "_mixed_tabled", refused("tabled"))
    monkeypatch.setattr(MS, "_mixed_retried", refused("retried"))
    monkeypatch.setattr("bipedlab.gaits._mixed_climbs.mixed_retry", refused("climbs"))
    monkeypatch.setattr(MS, "_resumed", refused("resumed"))
    monkeypatch.setattr(SJ, "retry", lambda *a: log.append("signjoint") or "plan")
    MS._mixed_plan.cache_clear()
    try:
        assert MS._mixed_plan(SMALL, rises, TREAD) == "plan"
        assert log == ["tabled", "retried", "climbs", "resumed", "signjoint"]
        log.clear()
        MS._mixed_plan.cache_clear()
        monkeypatch.setattr(MS, "_resumed", lambda f: log.append("resumed") or "resumed plan")
        assert MS._mixed_plan(SMALL, rises, TREAD) == "resumed plan"  # a plan found before: not retried
        assert log == ["tabled", "retried", "climbs", "resumed"]
    finally:
        MS._mixed_plan.cache_clear()


def test_its_simulations_draw_from_the_plan_s_budget_under_its_name():
    # a real search, stopped by a budget of none (the plain search's refusal noted first, so the retries'
    # draws count) at its first simulated step, the starting one, on a short staircase the retry wants
    rises = (0.06, -0.05, -0.05, -0.05)
    first = PlanRefused("mixed staircase 0.06, ...: step 1")
    with MB.budgeted(0) as b:
        MB.refused(first)
        with pytest.raises(MB.BudgetSpent):
            SJ.retry(SMALL, rises, TREAD, first)
    assert b.spent == 1 and b.by == {SJ.TIER: 1}  # the draw past the limit raised
    assert [s["search"] for s in b.searches] == [SJ.TIER]


#: D127: the 50-step flight (climbs from 0.03 m, descents to -0.05 m, seed 9) that every retry before this one
#: refuses with no budget (10 748 new steps, refused at step 4: 0.103 -> -0.049 m) and this one plans (14 081
#: with no budget, run last). D135 (smallchain): run early (:func:`SJ.early`: the plain search refused at that
#: change of sign, the transit retry at step 35), it plans under the default budget, 6327 of 7500.
SEED9 = dict(seed=9, sign=0, region=((-0.05, -0.01), (0.03, 0.11)))


@pytest.mark.slow
def test_the_flight_the_retries_before_refuse_is_planned_by_it_early_under_the_default_budget_and_walks():
    from stair_checks import walk_plan
    from test_stair_designs import _check_walk

    rises = MS.random_staircase("tzafestas-small", TREAD, 50, **SEED9)
    assert rises[3] > 0.1 and rises[4] < -0.048 and rises[5] < -0.048  # the change of sign D127 names
    MS._mixed_plan.cache_clear()
    try:
        plan = MS.mixed_staircase_gait(SMALL, rises, TREAD)  # the planner's own budget
        b = MB.LAST[0]
        assert b.searches[-1]["search"] == SJ.TIER and b.by[SJ.TIER] > 0 and b.spent <= b.limit
        assert {s["search"] for s in b.searches} == {"plain", "transit", SJ.TIER}  # before the deep retry
        _check_walk(walk_plan(SMALL, plan, rises, TREAD), rises, tread=TREAD, model=SMALL)
    finally:
        MS._mixed_plan.cache_clear()


# -- D135 (smallchain): early, after the transit retry, before the deep one, where its features hold ----

#: 50 stairs (so the retries have shares and the stall clock): a climb onto a deep descent at step 5, the
#: descents after it to step 7, climbs after.
EARLY = (0.05,) * 4 + (0.1, -0.05, -0.05, -0.05) + (0.05,) * 42


def _refused(k, transit=None):
    first = PlanRefused(f"mixed staircase 0.05, ...: step {k} (onto a rise of {EARLY[k]:g} m)")
    if transit is not None:
        first.furthest_refusal = PlanRefused(f"mixed staircase 0.05, ...: step {transit} (a transit search)")
    return first


def test_it_runs_early_where_the_plain_search_is_refused_at_the_change_of_sign_and_the_transit_one_past_it():
    assert SJ.early(SMALL, EARLY, TREAD, _refused(5, transit=20))
    assert not SJ.early(SMALL, EARLY, TREAD, _refused(5, transit=7))  # the transit retry on its deep stairs
    assert not SJ.early(SMALL, EARLY, TREAD, _refused(6, transit=20))  # the plain search one step after it
    assert not SJ.early(SMALL, EARLY, TREAD, _refused(5))  # no transit retry's refusal
    assert not SJ.early(SMALL, EARLY[:20], TREAD, _refused(5, transit=12))  # the budget's floor: no clock
    assert not SJ.early(HUMAN, EARLY, 0.533, _refused(5, transit=20))  # no shares, no clock
    assert SJ.wanted(SMALL, EARLY, TREAD)
    with MB.budgeted(MB.limit_for(50)) as b:
        assert SJ.early(SMALL, EARLY, TREAD, _refused(5, transit=20))
        b.stopped.append((20, 0, "transit", None))  # the transit retry stopped (its share or clock)
        assert not SJ.early(SMALL, EARLY, TREAD, _refused(5, transit=20))


def test_run_early_it_runs_under_its_share_and_clock_before_the_deep_retry(monkeypatch):
    log = []
    first = _refused(5, transit=20)

    def tabled(*a):
        log.append("tabled")
        raise first

    def retry(model, rises, tread, refused):
        b = MB.current()
        log.append(("signjoint", b.cap - b.spent, b.stall[0]))
        return "plan"

    monkeypatch.setattr(MS, "_mixed_tabled", tabled)
    monkeypatch.setattr(MS, "_mixed_retried", lambda *a: log.append("retried") or "retried plan")
    monkeypatch.setattr(SJ, "retry", retry)
    MS._mixed_plan.cache_clear()
    try:
        with MB.budgeted(MB.limit_for(50)):
            assert MS._mixed_plan(SMALL, EARLY, TREAD) == "plan"
        key = ("tzafestas-small", 362)
        share, clock = MB.share_for(key, SJ.TIER, 50), MB.stall_for(key, SJ.TIER, 50)
        assert log == ["tabled", ("signjoint", share, clock)]
        log.clear()
        first.furthest_refusal = _refused(7)  # refused on the deep stairs: not early, the chain as before
        MS._mixed_plan.cache_clear()
        with MB.budgeted(MB.limit_for(50)):
            assert MS._mixed_plan(SMALL, EARLY, TREAD) == "retried plan"
        assert log == ["tabled", "retried"]
    finally:
        MS._mixed_plan.cache_clear()


def test_refused_early_the_retries_after_it_get_the_searched_tier_s_counts_of_the_transit_one(monkeypatch):
    first = _refused(5, transit=20)
    seen = []

    def tabled(*a):  # the transit retry's searches left these counts (D83's MAX_SEARCHES)
        MT._searches[0] = 5
        MT._step_searches.clear()
        MT._step_searches.update({7: 2})
        raise first

    def retry(*a):  # as the real one: its counts afresh, then its own searches
        MT._searches[0] = 3
        MT._step_searches.clear()
        raise first

    monkeypatch.setattr(MS, "_mixed_tabled", tabled)
    monkeypatch.setattr(SJ, "retry", retry)
    monkeypatch.setattr(MS, "_mixed_retried",
                        lambda *a: seen.append((MT._searches[0], dict(MT._step_searches))) or "plan")
    saved = MT._searches[0], dict(MT._step_searches)
    MS._mixed_plan.cache_clear()
    try:
        with MB.budgeted(MB.limit_for(50)):
            assert MS._mixed_plan(SMALL, EARLY, TREAD) == "plan"
        assert seen == [(5, {7: 2})]
    finally:
        MS._mixed_plan.cache_clear()
        MT._searches[0] = saved[0]
        MT._step_searches.clear()
        MT._step_searches.update(saved[1])


# -- D144 (long100): the paced transit search after the transit retry, at a lone deep stair between climbs --

#: 50 stairs (so the retries have shares): a climb onto a deep descent at step 5 that a climb follows.
LONE = (0.05,) * 4 + (0.1, -0.05, 0.1) + (0.05,) * 43


def _lone_refused(k, transit=None):
    first = PlanRefused(f"mixed staircase 0.05, ...: step {k} (onto a rise of {LONE[k]:g} m)")
    if transit is not None:
        first.furthest_refusal = PlanRefused(f"mixed staircase 0.05, ...: step {transit} (a transit search)")
    return first


def test_the_paced_transit_search_is_wanted_at_a_lone_deep_stair_the_transit_retry_got_past():
    assert MT.lone_deep(LONE, 5) and not MT.lone_deep(LONE, 4) and not MT.lone_deep(LONE, 6)
    assert not MT.lone_deep(EARLY, 5)  # a descent after the deep stair: the sign-joint retry's (D135)
    assert not MT.lone_deep((0.05, -0.04, 0.05), 1)  # not deeper than DEEP_BELOW
    assert MT.paced_wanted(SMALL, LONE, TREAD, _lone_refused(5, transit=20))
    assert not MT.paced_wanted(SMALL, LONE, TREAD, _lone_refused(5, transit=5))  # not got past it
    assert not MT.paced_wanted(SMALL, LONE, TREAD, _lone_refused(5))  # no transit retry's refusal
    assert not MT.paced_wanted(SMALL, LONE, TREAD, _lone_refused(6, transit=20))  # refused after it
    assert not MT.paced_wanted(SMALL, LONE[:20], TREAD, _lone_refused(5, transit=12))  # the floor: no share
    assert not MT.paced_wanted(HUMAN, LONE, 0.533, _lone_refused(5, transit=20))  # no share for it
    assert not MT.paced_wanted(SMALL, EARLY, TREAD, _refused(5, transit=20))  # the early sign-joint's case
    assert not SJ.early(SMALL, LONE, TREAD, _lone_refused(5, transit=20))  # and that gate not this one's


def test_the_paced_transit_search_is_the_transit_retry_s_first_with_the_paced_tier_and_raises_the_first(
        monkeypatch):
    calls = []

    def search(model, rises, tread, junction, **kw):
        calls.append((junction, kw, MT._searches[0]))
        raise PlanRefused("mixed staircase ...: step 30 (the search's own)")

    monkeypatch.setattr(MS, "_mixed_search", search)
    saved = MT.search_counts()
    MT._searches[0] = 7  # the transit retry's count: started afresh, as each transit search's
    first = _lone_refused(5, transit=20)
    try:
        with pytest.raises(PlanRefused) as e:
            MT.paced_retry(SMALL, LONE, TREAD, first)
    finally:
        MT.put_search_counts(saved)
    assert e.value is first
    start = max(1, 5 - MS.BACKTRACK)  # where the transit retry's first search starts its tiers
    assert calls == [(False, dict(paced=True, posed=start, name=MT.PACED_TIER), 0)]


def test_it_runs_after_the_transit_retry_under_its_share_and_refused_the_chain_goes_on_as_before(monkeypatch):
    log = []
    first = _lone_refused(5, transit=20)

    def tabled(*a):
        log.append("tabled")
        MT._searches[0] = 5  # the transit retry's counts, as it left them
        raise first

    def paced(model, rises, tread, refused, plans=True):
        b = MB.current()
        log.append(("paced", b.cap - b.spent, b.stall))
        MT._searches[0] = 2
        if plans:
            return "plan"
        raise refused

    monkeypatch.setattr(MS, "_mixed_tabled", tabled)
    monkeypatch.setattr(MS, "_mixed_retried",
                        lambda *a: log.append(("retried", MT._searches[0])) or "retried")
    monkeypatch.setattr(MT, "paced_retry", paced)
    monkeypatch.setattr(SJ, "retry", lambda *a: log.append("signjoint") or "signjoint plan")
    saved = MT.search_counts()
    MS._mixed_plan.cache_clear()
    try:
        with MB.budgeted(MB.limit_for(50)):
            assert MS._mixed_plan(SMALL, LONE, TREAD) == "plan"
        share = MB.share_for(("tzafestas-small", 362), MT.PACED_TIER, 50)
        assert share is not None and log == ["tabled", ("paced", share, None)]  # no stall clock
        log.clear()
        MS._mixed_plan.cache_clear()
        monkeypatch.setattr(MT, "paced_retry", lambda *a: paced(*a, plans=False))
        with MB.budgeted(MB.limit_for(50)):
            assert MS._mixed_plan(SMALL, LONE, TREAD) == "retried"
        assert log == ["tabled", ("paced", share, None), ("retried", 5)]  # the transit retry's counts back
        log.clear()
        first.furthest_refusal = _lone_refused(5)  # the transit retry refused at the stair: not run
        MS._mixed_plan.cache_clear()
        with MB.budgeted(MB.limit_for(50)):
            assert MS._mixed_plan(SMALL, LONE, TREAD) == "retried"
        assert log == ["tabled", ("retried", 5)]
    finally:
        MS._mixed_plan.cache_clear()
        MT.put_search_counts(saved)


#: D144: the 100-stair flight of `MIXED_REGION` (climbs to 0.11 m) at seed 0, refused on main at step 55
#: (0.105 -> -0.049 -> 0.107 m, a lone deep stair) with the budget spent (with 30 000 too); the paced transit
#: search plans it (8193 new steps of the 15 000: transit 5531, pacedtransit 2662).
LONE_100 = dict(seed=0, sign=0)


@pytest.mark.slow
def test_the_100_stair_flight_refused_at_a_lone_deep_stair_is_planned_by_the_paced_transit_search_and_walks():
    from stair_checks import walk_plan
    from test_stair_designs import _check_walk

    rises = MS.random_staircase("tzafestas-small", TREAD, 100, **LONE_100)  # MIXED_REGION's draw
    assert MT.lone_deep(rises, 55) and rises[54] > 0.1  # the stair D144 names
    MS._mixed_plan.cache_clear()
    try:
        plan = MS.mixed_staircase_gait(SMALL, rises, TREAD)  # the planner's own budget
        b = MB.LAST[0]
        assert [s["search"] for s in b.searches] == ["plain", "transit", "transit", "transit", MT.PACED_TIER]
        assert b.spent <= b.limit and b.by[MT.PACED_TIER] > 0
        _check_walk(walk_plan(SMALL, plan, rises, TREAD), rises, tread=TREAD, model=SMALL)
    finally:
        MS._mixed_plan.cache_clear()
