"""tzafestas-human's uniformly random climbs at tread 0.533 m: 0.01 ... 0.14 m since D152 (humanclimbs), the
climbs' paced search under a stall clock; 0.02 ... 0.14 m since D136 (climbs), 0.04 ... 0.13 m since D116.

``RANDOM_CLIMB_LOWEST`` and ``RANDOM_CLIMB_HIGHEST`` ("tzafestas-human", 533) are where all ten 50-step
staircases of seeds 0-9 (and the 100-step ones of seeds 0-3) planned cold under the planner's own retry
budget and walked clean (``benchmarks/mixed_region.py --model tzafestas-human --tread 0.533 --sign=1``). The
1 cm random walks of climbs share the constants; tests/test_mixed_human.py walks both kinds as drawn by the
constants. Here the measured edges are pinned (drawn with ``lowest=`` / ``highest=``, not the constants),
and the uniform draws, which need the climbs' retries, are checked to plan without the last of them (the
stopped design rises, D82's addendum; D136's measurement: the paced retry, at one seed the jump retry)
before their walk. Every walk is checked on the simulated
trajectory (computed torque, lambda = 150, the exact model, mu = 0.66) by test_stair_designs._check_walk:
each impact admissible (Chevallereau et al. 2004, eq. (20), (23) recomputed from the recorded impulse), the
reaction inside the cone, no contact event, every foot on its own tread, the swing foot never below the
staircase.
"""

import numpy as np
import pytest

from bipedlab import models
from bipedlab.gaits import _mixed_budget as MB
from bipedlab.gaits import _mixed_climbs as MC
from bipedlab.gaits import _mixed_transit as MT
from bipedlab.gaits import mixed_staircase as MS
from stair_checks import walk_plan
from test_stair_designs import _check_walk

NAME, TREAD = "tzafestas-human", 0.533
KEY = (NAME, 533)
HUMAN = models.get(NAME)
#: The uniform climbs' range measured in D152 (50 steps seeds 0-9, 100 steps seeds 0-3; D136's 0.02 m before).
LOWEST, HIGHEST = 0.01, 0.14
#: D136's lowest climb (50 steps seeds 0-9, 100 steps seeds 0-3), whose plans D152's stall clock moved at
#: seeds 1, 4, 7, 9 of 50 steps (each then by the jump retry).
D136_LOWEST = 0.02


def _uniform(seed, n=50, lowest=LOWEST):
    return MS.random_staircase(NAME, TREAD, n, seed=seed, sign=1, lowest=lowest, highest=HIGHEST)


def test_the_human_s_random_climbs_are_drawn_in_the_measured_range_past_d116_s_edges():
    """The constants are the measured range, and the ten 50-step uniform draws go past both of D116's edges
    (0.04, 0.13 m) to within 2 mm of the new ones, so the slow walks verify the widened part."""
    assert (MS.RANDOM_CLIMB_LOWEST[KEY], MS.RANDOM_CLIMB_HIGHEST[KEY]) == (LOWEST, HIGHEST)
    assert MS._drawn_range(NAME, TREAD, 1) == (LOWEST, HIGHEST)
    rises = np.concatenate([_uniform(seed) for seed in range(10)])
    assert rises.min() >= LOWEST and rises.max() <= HIGHEST
    assert rises.min() <= LOWEST + 0.002 and rises.max() >= HIGHEST - 0.002
    assert (rises < 0.04).sum() > 10 and (rises > 0.13).sum() > 10
    assert np.array_equal(rises[:50], MS.random_staircase(NAME, TREAD, 50, seed=0, sign=1))  # as drawn


def _plans_before_the_stopped_retry_and_walks_clean(rises):
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    plan = MS.mixed_staircase_gait(HUMAN, rises, TREAD)
    assert MB.LAST[0].searches[-1]["search"] in ("plain", "paced", "jump")  # no stopped retry needed
    m = _check_walk(walk_plan(HUMAN, plan, rises, TREAD), rises, tread=TREAD, model=HUMAN)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_the_human_s_uniform_climbs_from_1cm_of_50_steps_plan_and_walk(seed):
    """D152: 0, 2, 3, 7, 8, 9 by the paced retry; 1, 4, 5, 6 by the jump retry after the paced search's
    stall clock (1 and 5, refused by the budget before, at 7030 and 7443 new steps of the 7500)."""
    _plans_before_the_stopped_retry_and_walks_clean(_uniform(seed))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_the_human_s_uniform_climbs_from_d136_s_2cm_of_50_steps_still_plan_and_walk(seed):
    """D136: nine by the paced retry, seed 5 by the jump retry (the plain search refused at steps 2-48),
    2881-6010 new simulated steps of the 7500, 7-17 s of CPU each. Since D152 seeds 1, 4, 7, 9 by the jump
    retry after the paced search's stall clock (4756, 5301, 4050, 3761 new steps)."""
    _plans_before_the_stopped_retry_and_walks_clean(_uniform(seed, lowest=D136_LOWEST))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
def test_the_human_s_uniform_climbs_from_1cm_of_100_steps_plan_and_walk(seed):
    """D152: 0 by the paced retry, 1-3 by the jump retry after the paced search's stall clock, 8127-10 682
    new simulated steps of the 15 000. (D136's 0.02 m draws of 100 steps, 5913-9724 by the paced retry,
    sat still at most 1839 steps: under the clock's 2000 there, the same searches; measured in D152.)"""
    _plans_before_the_stopped_retry_and_walks_clean(_uniform(seed, 100))

def test_the_paced_stall_clock_is_the_human_s_only():
    """D152: keyed at tzafestas-human's 0.533 m alone (20 new simulated steps a stair); the small biped's
    paced search runs as it was, with no clock (its plans unchanged)."""
    assert MC.PACED_STALL == {KEY: 20}


def _stalling_search(calls):
    """A stand-in for the plan's search: it reaches step 4, then sits still drawing steps (a paced search
    backtracking where no step after it lands), as many as the clock lets it."""

    def search(model, rises, tread, junction, paced=False, **kw):
        calls.append(("search", paced, kw))
        MB.begin("paced", ("stand-in",), list(rises), [None] * len(rises))
        for k in range(5):
            MB.draw(1, k)
        for _ in range(100_000):
            MB.draw(1, 4)
        raise AssertionError("not stopped")

    return search


def test_the_paced_search_stalled_for_its_clock_is_stopped_naming_its_furthest_step(monkeypatch):
    """The clock stops the paced search 20 a stair (1000 for 50 stairs) after its furthest step last grew,
    and hands back a refusal naming that step (where the jump retry aims); with no plan under way (no
    budget) or another biped, the search runs unclocked."""
    calls = []
    monkeypatch.setattr(MS, "_mixed_search", _stalling_search(calls))
    rises = (0.05,) * 50
    with MB.budgeted(10**7) as b:
        plan, stalled = MC._paced_clocked(HUMAN, rises, TREAD)
    assert plan is None and MT._furthest(stalled) == 4
    assert b.spent == 5 + 1000  # stopped at its 1000th new step after the one that reached step 4
    monkeypatch.setattr(MS, "_mixed_search", lambda *a, **k: "searched")
    with MB.budgeted(10**7):
        assert MC._paced_clocked(models.get("tzafestas-small"), rises, 0.362) == ("searched", None)
    assert MC._paced_clocked(HUMAN, rises, TREAD) == ("searched", None)  # no plan under way


def test_a_stalled_paced_search_goes_on_after_the_jump_retry_then_the_retries_as_before(monkeypatch):
    """climb_plan's order where the clock stopped the paced search: the jump retry aimed at its furthest
    step, then (refused) the paced search again, unclocked (the memo hands it its steps so far), then the
    jump retry from its refusal and the stopped design rises, as where it was refused before D152."""
    from bipedlab.gaits import _mixed_jump as MJ
    from bipedlab.planning import PlanRefused

    log = []
    stall = PlanRefused("the paced search stalled at step 37")
    later = PlanRefused("step 38 (onto a rise of 0.101 m from one of 0.029 m) trips")

    def search(model, rises, tread, junction, paced=False, **kw):
        log.append(("paced", junction, paced, kw))
        raise later

    def retry(model, rises, tread, refused):
        log.append(("jump", refused))
        raise refused

    def stopped(model, rises, tread, refusal):
        log.append(("stopped", refusal))
        raise refusal

    monkeypatch.setattr(MC, "_paced_clocked", lambda *a: (None, stall))
    monkeypatch.setattr(MS, "_mixed_search", search)
    monkeypatch.setattr(MJ, "retry", retry)
    monkeypatch.setattr(MC, "_stopped_plan", stopped)
    rises = _uniform(5)
    with pytest.raises(PlanRefused) as e:
        MC.climb_plan.__wrapped__(HUMAN, rises, TREAD)
    assert e.value is later
    assert log == [("jump", stall), ("paced", False, True, {}), ("jump", later), ("stopped", later)]
