"""Flights of both signs with low climbs (docs/decisions.md D156 (lowflights)): the climbs' retry of a
staircase of both signs (bipedlab.gaits._mixed_climbs.mixed_retry, D114) run first, before the transit retry,
where the plain search is refused at a climb after a climb inside the low family (below the 0.04 m junction of
the climb families at tread 0.362 m: ``_mixed_climbs.low_run``), under its own share of the budget; and the
regions of both signs this widened. The quick tests simulate nothing (the searches are stand-ins); the slow
one plans and walks the 50-stair flight the gate was drawn from."""

import pytest

from bipedlab import models
from bipedlab.gaits import _mixed_budget as MB
from bipedlab.gaits import _mixed_climbs as MC
from bipedlab.gaits import _mixed_transit as MT
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.planning import PlanRefused

SMALL, HUMAN = models.get("tzafestas-small"), models.get("tzafestas-human")
TREAD = 0.362

#: 50 stairs of both signs (so the retries have shares): descents, then a low climbing run 0.034, 0.032,
#: 0.039, 0.038 m (steps 10-13, all below the 0.04 m junction), then a 0.04 m climb and climbs above it.
LOW = (-0.03,) * 10 + (0.034, 0.032, 0.039, 0.038, 0.04, 0.05) + (-0.03,) * 4 + (0.05,) * 30


def _refused(k, rises=LOW):
    return PlanRefused(f"mixed staircase -0.03, ...: step {k} (onto a rise of {rises[k]:g} m) would slip")


def test_the_gate_admits_a_climb_after_a_climb_below_the_junction_in_a_long_staircase_of_both_signs_only():
    assert MS._climb_junctions(SMALL.name, TREAD) == (0.04,)  # the junction the gate reads
    assert all(MC.low_run(SMALL, LOW, TREAD, _refused(k)) for k in (11, 12, 13))
    assert not MC.low_run(SMALL, LOW, TREAD, _refused(10))  # a climb after a descent
    assert not MC.low_run(SMALL, LOW, TREAD, _refused(14))  # onto 0.04 m: the upper family's
    assert not MC.low_run(SMALL, LOW, TREAD, _refused(9))  # a descent
    assert not MC.low_run(SMALL, LOW, TREAD, PlanRefused("mixed staircase: no step named"))
    climbs = tuple(abs(r) for r in LOW)  # one sign: climb_plan's, not this retry's
    assert not MC.low_run(SMALL, climbs, TREAD, _refused(12, climbs))
    short = LOW[:26]  # the budget's floor: no shares (the change-of-sign grid's 4 stairs too)
    assert MB.share_for(("tzafestas-small", 362), MC.LOW_TIER, 26) is None
    assert not MC.low_run(SMALL, short, TREAD, _refused(12, short))
    assert MC.low_run(SMALL, LOW[:27], TREAD, _refused(12, LOW[:27]))
    assert MS._climb_junctions(HUMAN.name, 0.533) == ()  # no junction: the human's chain as before
    assert not MC.low_run(HUMAN, LOW, 0.533, _refused(12))


def test_admitted_the_climbs_retry_runs_before_the_transit_retry_under_its_share_counts_afresh(monkeypatch):
    """In ``_transit_retry``: gated, the climbs' retry first, under its own share (134 a stair), the searched
    tier's counts afresh; refused there, the transit retry after it; not gated, the transit retry alone;
    D114's junction gate runs it first under the climbs' share, its counts afresh too (on main, whatever the
    plan before left); and the end of ``_mixed_plan`` does not run it again where it ran first."""
    log, first = [], _refused(12)

    def climbs(model, rises, tread, refused):
        b = MB.current()
        log.append(("climbs", b.cap - b.spent, MT.search_counts()))
        raise refused

    monkeypatch.setattr(MC, "mixed_retry", climbs)
    monkeypatch.setattr(MT, "retry", lambda *a: log.append("transit") or "transit plan")
    saved = MT.search_counts()
    try:
        MT.put_search_counts((9, {3: 2}))  # what a plan before would have left
        with MB.budgeted(MB.limit_for(50)):
            assert MS._transit_retry(SMALL, LOW, TREAD, first) == "transit plan"
        share = MB.share_for(("tzafestas-small", 362), MC.LOW_TIER, 50)
        assert share == 134 * 50 and log == [("climbs", share, (0, {})), "transit"]
        log.clear()
        with MB.budgeted(MB.limit_for(50)):
            assert MS._transit_retry(SMALL, LOW, TREAD, _refused(10)) == "transit plan"
        assert log == ["transit"]
        log.clear()  # D114's run across the junction (0.045 -> 0.036 m): its own share, its counts afresh too
        across = LOW[:10] + (0.045, 0.036, 0.035) + LOW[13:]
        assert MC.across_junction(SMALL, across, TREAD, _refused(11, across))
        MT.put_search_counts((16, {}))
        with MB.budgeted(MB.limit_for(50)):
            assert MS._transit_retry(SMALL, across, TREAD, _refused(11, across)) == "transit plan"
        assert log == [("climbs", MB.share_for(("tzafestas-small", 362), "climbs", 50), (0, {})), "transit"]
    finally:
        MT.put_search_counts(saved)

    def tabled(model, rises, tread):
        log.append("tabled")
        raise first

    def retried(model, rises, tread, refused):
        log.append("retried")
        raise refused

    monkeypatch.setattr(MS, "_mixed_tabled", tabled)
    monkeypatch.setattr(MS, "_mixed_retried", retried)
    for k, after in ((12, []), (10, [("climbs",)])):  # gated: not again at the end; not gated: last
        first = _refused(k)
        log.clear()
        MS._mixed_plan.cache_clear()
        try:
            with MB.budgeted(MB.limit_for(50)), pytest.raises(PlanRefused):
                MS._mixed_plan(SMALL, LOW, TREAD)
        finally:
            MS._mixed_plan.cache_clear()
        assert [x[:1] if isinstance(x, tuple) else x for x in log] == ["tabled", "retried", *after]


#: D156: the 50-stair flight from 0.03 m at seed 6 (-0.05 ... -0.01 / 0.03 ... 0.11 m): refused on main at
#: step 13 (0.039 -> 0.038 m, a climb after a climb in the low family after a descent), by the budget and with
#: 30 000 new steps too (the climbs' retry, run last, refused at step 49 with no searched step left); planned
#: by the climbs' retry run first (5037 new steps of the 7500).
SEED6 = dict(seed=6, sign=0, region=((-0.05, -0.01), (0.03, 0.11)))


@pytest.mark.slow
def test_the_flight_refused_at_a_low_climbing_run_is_planned_by_the_climbs_retry_first_and_walks():
    from stair_checks import walk_plan
    from test_stair_designs import _check_walk

    rises = MS.random_staircase(SMALL.name, TREAD, 50, **SEED6)
    assert rises[9] < 0.0 < rises[10] and all(0.0 < r < 0.04 for r in rises[10:14])  # the run D156 names
    MS._mixed_plan.cache_clear()
    try:
        plan = MS.mixed_staircase_gait(SMALL, rises, TREAD)  # the planner's own budget
        b = MB.LAST[0]
        assert [s["search"] for s in b.searches] == ["plain", "paced"] and b.searches[-1]["refusal"] is None
        assert b.spent <= b.limit
        m = _check_walk(walk_plan(SMALL, plan, rises, TREAD), rises, tread=TREAD, model=SMALL)
        assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0
    finally:
        MS._mixed_plan.cache_clear()


def test_each_plan_starts_with_the_searched_tier_s_counts_afresh(monkeypatch):
    """D163: the searched tier's counts are module state; a plan left them spent (here at the most,
    ``MAX_SEARCHES``), and the next plan's searches start from none, whatever the process planned before
    (a stand-in plain search records them; nothing is simulated)."""
    seen = []

    def tabled(model, rises, tread):
        seen.append(MT.search_counts())
        return "planned"

    monkeypatch.setattr(MS, "_mixed_tabled", tabled)
    MT.put_search_counts((MT.MAX_SEARCHES, {3: MT.MAX_STEP_SEARCHES}))
    small = models.get("tzafestas-small")
    assert MS._mixed_plan.__wrapped__(small, (0.05, -0.02), 0.362) == "planned"
    assert seen == [(0, {})]
