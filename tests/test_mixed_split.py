"""The retries' shares of the budget in a staircase of both signs (docs/decisions.md D120 (budgetsplit),
bipedlab.gaits._mixed_budget.shared, mixed_staircase._shared / _resumed / _cross_first): a retry that has
drawn its share is stopped, the next one runs, the stopped ones are resumed with the rest; a staircase of
one sign, or of up to 26 stairs, is planned as before. No simulation here: the retries are stand-ins that
draw from the plan's budget as a search does."""

import pytest

from bipedlab.gaits import _mixed_budget as MB
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.planning import PlanRefused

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


def test_the_shares_are_per_stair_and_a_staircase_on_the_budget_s_floor_is_not_split():
    for retry in MB.RETRY_SHARES:
        assert MB.share_for(retry, 26) == MB.RETRY_LEAST == MB.limit_for(26)  # the floor: the whole budget
        assert MB.share_for(retry, 50) == MB.RETRY_SHARES[retry] * 50 < MB.limit_for(50)
    assert MB.share_for("cross", 50) == 2500 and MB.share_for("transit", 100) == 12000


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
        assert MS._shared("deep", _retry("deep", 7000, plans=True), DOWN, first) == "plan"
        assert b.stopped == [] and b.spent == 7000


def test_a_retry_past_its_share_is_stopped_the_next_plans_and_the_stopped_one_is_resumed_last():
    first = _first(BOTH, 3)
    log = []
    with MB.budgeted(MB.limit_for(50)) as b:
        share = MB.share_for("deep", 50)
        with pytest.raises(PlanRefused) as e:  # stopped: the plain search's refusal, the next retry runs
            MS._shared("deep", _retry("deep", share + 500, plans=True, log=log), BOTH, first)
        assert e.value is first and b.spent == share + 1 and len(b.stopped) == 1
        assert b.stopped[0][0] == share  # its reach, where it stopped
        with pytest.raises(PlanRefused):  # the next one is refused within its own share
            MS._shared("cross", _retry("cross", 100, log=log), BOTH, first)
        assert MS._resumed(first) == "plan"  # resumed with the rest (no share), it plans
        assert log == ["deep", "cross", "deep"] and b.stopped == []


def test_the_furthest_reaching_stopped_retry_is_resumed_first_and_all_refused_raise_the_first():
    first = _first(BOTH, 3)
    log = []
    with MB.budgeted(10**6):
        for name in ("pair", "transit"):
            with pytest.raises(PlanRefused):
                MS._shared(name, _retry(name, MB.share_for(name, 50) + 1, log=log), BOTH, first)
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
        _retry("transit", MB.share_for("transit", 50) + 1)()

    with MB.budgeted(MB.limit_for(50)):
        with pytest.raises(PlanRefused):
            MS._shared("transit", transit, BOTH, first)
    assert str(first.furthest_refusal) == "transit: step 5 (refused)"


def test_the_cross_retry_goes_before_the_deep_one_only_where_it_would_aim_at_the_plain_refusal():
    rises = (0.05, 0.05, 0.05, -0.02, -0.02, -0.02, -0.02, -0.02, -0.02, 0.05, 0.05, 0.05)
    first = _first(rises, 4)  # the change at step 3, one before: the cross tier's aim
    assert not MS._cross_first(rises, first)  # no transit retry's refusal handed on: as before
    first.furthest_refusal = _first(rises, 8)  # the transit retry's furthest: no change within two before
    assert MS._cross_first(rises, first)
    first.furthest_refusal = _first(rises, 9)  # at a change of sign (9): the cross retry aims there
    assert not MS._cross_first(rises, first)
    late = _first(rises, 7)  # the plain refusal four steps after the change: no aim, the deep retry first
    late.furthest_refusal = _first(rises, 8)
    assert not MS._cross_first(rises, late)
    down = _first(DOWN, 4)
    down.furthest_refusal = _first(DOWN, 8)
    assert not MS._cross_first(DOWN, down)  # one sign: never
