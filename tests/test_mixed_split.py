"""The retries' shares of the budget in a staircase of both signs (docs/decisions.md D120 (budgetsplit),
bipedlab.gaits._mixed_budget.shared, mixed_staircase._shared / _resumed): a retry that has drawn its share
is stopped, the next one runs, the stopped ones are resumed with the rest; a staircase of one sign, or of
up to 26 stairs, is planned as before; of tzafestas-human's retries the transit one alone has a share
(D134). D135 (smallchain): the transit and sign-joint retries also stopped where their furthest step stalls
(the stall clock), and resumed as a share-stopped one. No simulation here: the retries are stand-ins that
draw from the plan's budget as a search does."""

import pytest

from bipedlab import models
from bipedlab.gaits import _mixed_budget as MB
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.planning import PlanRefused

SMALL, HUMAN = models.get("tzafestas-small"), models.get("tzafestas-human")
TREAD, KEY = 0.362, ("tzafestas-small", 362)
#: 50 stairs of both signs; 50 descents.
BOTH = tuple([0.05, -0.02] * 25)
DOWN = tuple([-0.02] * 50)


def _first(rises, k):
    return PlanRefused(f"mixed staircase {rises[0]:g}, ...: step {k} (onto a rise of {rises[k]:g} m)")


def _retry(name, steps, plans=False, log=None):
    """A stand-in retry: a search (recorded as ``name``) that draws ``steps`` simulated steps, then plans
    ("plan") or is refused; ``log`` gets its name each time it runs. Run again (resumed), the steps it drew
    before are recalled, not drawn, as the plan's memo hands a search the steps simulated before."""
    done = [0]

    def run():
        if log is not None:
            log.append(name)
        MB.begin(name, (name,), [], [None])
        for k in range(steps):
            if k >= done[0]:
                done[0] = k + 1
                MB.draw(1, step=k)
        if plans:
            return "plan"
        raise MB.noted(PlanRefused(f"{name}: step {steps} (refused)"))

    return run


def test_the_shares_are_per_stair_and_a_staircase_on_the_budget_s_floor_or_of_the_human_is_not_split():
    for retry, per_stair in MB.RETRY_SHARES[KEY].items():
        assert MB.share_for(KEY, retry, 26) is None  # the floor (4000 for up to 26 stairs): the whole budget
        assert MB.share_for(KEY, retry, 50) == per_stair * 50 < MB.limit_for(50)
        # D134 (humanshare): the human's entry names its transit retry only; the others draw no share
        assert MB.share_for(("tzafestas-human", 533), retry, 50) == (3750 if retry == "transit" else None)
        assert MB.share_for(("tzafestas-human", 533), retry, 26) is None
    assert MB.share_for(KEY, "cross", 50) == 2500 and MB.share_for(KEY, "transit", 100) == 12000


def test_the_human_s_retries_but_the_transit_one_run_without_a_share():
    first = _first(BOTH, 3)
    with MB.budgeted(MB.limit_for(50)) as b:
        assert MS._shared("deep", _retry("deep", 7000, plans=True), HUMAN, BOTH, 0.533, first) == "plan"
        assert b.stopped == [] and b.spent == 7000


def test_a_share_stops_its_retry_and_the_budget_s_limit_comes_first():
    with MB.budgeted(100) as b:
        MB.begin("transit", (), [], [None])
        with MB.shared(10):
            with MB.shared(50):  # nested: the smaller holds
                assert b.cap == 10
            MB.draw(10)
            with pytest.raises(MB.ShareSpent):
                MB.draw(1)
        assert b.cap is None and b.spent == 11
        with MB.shared(500):  # past the plan's limit: the budget is spent, not the share
            with pytest.raises(MB.BudgetSpent):
                MB.draw(90)


def test_a_staircase_of_one_sign_runs_its_retry_without_a_share():
    first = _first(DOWN, 3)
    with MB.budgeted(MB.limit_for(50)) as b:
        assert MS._shared("deep", _retry("deep", 7000, plans=True), SMALL, DOWN, TREAD, first) == "plan"
        assert b.stopped == [] and b.spent == 7000


def test_a_retry_past_its_share_is_stopped_the_next_plans_and_the_stopped_one_is_resumed_last():
    first = _first(BOTH, 3)
    log = []
    with MB.budgeted(MB.limit_for(50)) as b:
        share = MB.share_for(KEY, "deep", 50)
        with pytest.raises(PlanRefused) as e:  # stopped: the plain search's refusal, the next retry runs
            MS._shared("deep", _retry("deep", share + 500, plans=True, log=log), SMALL, BOTH, TREAD, first)
        assert e.value is first and b.spent == share + 1 and len(b.stopped) == 1
        assert b.stopped[0][0] == share  # its reach, where it stopped
        with pytest.raises(PlanRefused):  # the next one is refused within its own share
            MS._shared("cross", _retry("cross", 100, log=log), SMALL, BOTH, TREAD, first)
        assert MS._resumed(first) == "plan"  # resumed with the rest (no share), it plans
        assert log == ["deep", "cross", "deep"] and b.stopped == []


def test_the_furthest_reaching_stopped_retry_is_resumed_first_and_all_refused_raise_the_first():
    first = _first(BOTH, 3)
    log = []
    with MB.budgeted(10**6):
        for name in ("pair", "transit"):
            with pytest.raises(PlanRefused):
                run = _retry(name, MB.share_for(KEY, name, 50) + 1, log=log)
                MS._shared(name, run, SMALL, BOTH, TREAD, first)
        with pytest.raises(PlanRefused) as e:
            MS._resumed(first)
        assert e.value is first
    assert log == ["pair", "transit", "transit", "pair"]  # transit reached step 6000, pair step 2000


def test_a_stopped_transit_retry_hands_its_furthest_refusal_to_the_cross_retry():
    first = _first(BOTH, 3)

    def transit():  # its first search refused at step 5 (caught, as the retry catches each), its second
        # stopped by the share
        try:
            _retry("transit", 5)()
        except PlanRefused:
            pass
        _retry("transit", MB.share_for(KEY, "transit", 50) + 1)()

    with MB.budgeted(MB.limit_for(50)):
        with pytest.raises(PlanRefused):
            MS._shared("transit", transit, SMALL, BOTH, TREAD, first)
    assert str(first.furthest_refusal) == "transit: step 5 (refused)"


# -- D135 (smallchain): the stall clock ---------------------------------------------------------------------


def _still(name, reach, steps, plans=False, log=None, walks=()):
    """A stand-in retry that reaches step ``reach`` at once, then draws ``steps`` more simulated steps at
    steps before it (its furthest step still; at each index of ``walks`` a whole plan of the 50 stairs walked
    instead), then plans or is refused. Resumed, the steps it drew before are recalled, not drawn."""
    done = [0]

    def run():
        if log is not None:
            log.append(name)
        MB.begin(name, (name,), [], [None])
        for k in range(reach + 1 + steps):
            at = k if k <= reach else (50 if k - reach in walks else reach - 1)
            if k >= done[0]:
                done[0] = k + 1
                MB.draw(1, step=at)
            else:
                MB.current()._reach(at)  # recalled: its reach moves, nothing is drawn
        if plans:
            return "plan"
        raise MB.noted(PlanRefused(f"{name}: step {reach + 1} (refused)"))

    return run


def test_the_stall_clock_is_per_stair_where_the_shares_are_and_the_same_under_any_budget():
    assert set(MB.RETRY_STALL[KEY]) == {"transit", "signjoint"}  # the retries measured to sit still
    for retry, per_stair in MB.RETRY_STALL[KEY].items():
        assert MB.stall_for(KEY, retry, 50) == per_stair * 50 < MB.share_for(KEY, retry, 50)
        assert MB.stall_for(KEY, retry, 26) is None  # on the floor: no shares, no clock
        assert MB.stall_for(("tzafestas-human", 533), retry, 50) is None
    assert MB.stall_for(KEY, "deep", 50) is None  # no clock
    with MB.budgeted(None) as b:  # no plan's limit is read
        with MB.stalling(MB.stall_for(KEY, "transit", 50), 50):
            assert b.stall == [MB.stall_for(KEY, "transit", 50), -1, 0, 50]
        assert b.stall is None
    with MB.stalling(10, 50) as none:  # no plan under way: a no-op
        assert none is None


def test_a_retry_whose_furthest_step_stalls_is_stopped_and_resumed_after_the_next():
    first = _first(BOTH, 3)
    log = []
    clock = MB.stall_for(KEY, "signjoint", 50)
    with MB.budgeted(MB.limit_for(50)) as b:
        with pytest.raises(PlanRefused) as e:  # stalled at step 5: the plain search's refusal, stopped
            MS._shared("signjoint", _still("signjoint", 5, clock + 300, plans=True, log=log), SMALL, BOTH,
                       TREAD, first)
        assert e.value is first and len(b.stopped) == 1 and b.stopped[0][:3] == (5, 0, "signjoint")
        assert b.spent == 6 + clock < MB.share_for(KEY, "signjoint", 50)  # stopped before its share
        assert b.stall is None  # the clock is the retry's alone
        with pytest.raises(PlanRefused):  # the next retry runs (and is refused within its share)
            MS._shared("deep", _retry("deep", 100, log=log), SMALL, BOTH, TREAD, first)
        assert MS._resumed(first) == "plan"  # resumed with no clock, it goes on where it stopped
        assert log == ["signjoint", "deep", "signjoint"] and b.spent == 6 + clock + 300 + 100


def test_a_retry_that_reaches_further_or_walks_a_whole_plan_within_its_clock_is_not_stopped():
    first = _first(BOTH, 3)
    clock = MB.stall_for(KEY, "transit", 50)
    with MB.budgeted(MB.limit_for(50)) as b:
        # still for clock - 1 steps, a whole plan walked (the clock starts again), still again, walked again
        walked = _still("transit", 5, 2 * clock, plans=True, walks=(clock - 1, 2 * clock - 2))
        assert MS._shared("transit", walked, SMALL, BOTH, TREAD, first) == "plan"
        assert b.stopped == [] and b.spent == 6 + 2 * clock


def test_the_chain_under_a_larger_budget_spends_and_plans_the_same():
    first = _first(BOTH, 3)
    clock = MB.stall_for(KEY, "signjoint", 50)
    got = []
    for limit in (MB.limit_for(50), 30000):
        log = []
        with MB.budgeted(limit) as b:
            with pytest.raises(PlanRefused):
                MS._shared("signjoint", _still("signjoint", 5, clock + 300, plans=True, log=log), SMALL, BOTH,
                           TREAD, first)
            plan = MS._shared("deep", _still("deep", 40, 900, plans=True, log=log), SMALL, BOTH, TREAD, first)
            got.append((plan, log, b.spent, [s[:3] for s in b.stopped]))
    assert got[0] == got[1] == ("plan", ["signjoint", "deep"], 6 + clock + 41 + 900, [(5, 0, "signjoint")])
