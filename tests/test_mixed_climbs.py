"""Random climbs over the whole climb range at tread 0.362 m (docs/decisions.md D82 (mixclimb)): the plan's
retry with the paced climbs (a climb's step time and fall searched at the actual post-impact state).

Every walk is checked on the simulated trajectory (computed torque, lambda = 150, exact model, mu = 0.66)
by test_stair_designs._check_walk: each impact admissible (Chevallereau eq. (20), (23) recomputed from the
recorded impulse), the reaction inside the cone, no contact event, every foot on its own tread, the swing
foot never below the staircase.
"""

import numpy as np
import pytest

from bipedlab.gaits import _mixed_climbs as MC
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.planning.planner import PlanRefused
from test_stair_designs import SMALL, TREAD, _check_walk, _mixed

NAME = "tzafestas-small"
#: A 1 cm random walk of climbs from 0.01 m (seed 2's first ten stairs): refused by the search as it was
#: (step 4, onto 0.032 m from 0.03 m: every candidate lands inadmissibly or trips, the feet drifted 7-11 cm
#: back along the treads), planned by the retry.
LOW_WALK = MS.random_staircase(NAME, TREAD, 10, seed=2, sign=1, step=0.01, lowest=0.01)


def _margins_positive(m):
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


def test_a_random_walk_of_low_climbs_is_refused_as_before_and_walks_by_the_paced_climbs():
    assert min(LOW_WALK) < 0.04 and max(LOW_WALK) < 0.05  # the low family's climbs only
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    with pytest.raises(PlanRefused, match=r"step \d+ \(onto a rise of 0.0\d+ m from one of 0.0\d+ m\)"):
        MS._mixed_plan(SMALL, LOW_WALK, TREAD)  # the search without the paced tier
    plan = MS.mixed_staircase_gait(SMALL, LOW_WALK, TREAD)
    assert plan is MC.climb_plan(SMALL, LOW_WALK, TREAD)  # the retry's plan
    _margins_positive(_check_walk(_mixed(LOW_WALK), LOW_WALK))


def test_a_paced_climb_starts_at_the_state_and_is_the_design_s_step_retimed():
    """Each table of the tier starts at the post-impact state it is given (outputs and rates), and the
    tables of one fall's shift and fade last the design's timing times their pace (every break of the
    step is a fraction of its step time): the grid is what it claims."""
    from bipedlab.control.computed_torque import torso_vertical_outputs

    first = SD._gait(SMALL, 0.03, TREAD, SD.stair_design(NAME, 0.03, TREAD), 1)
    th, dth = first.theta0 + np.array([0.05, 0.05, 0.0, -0.1, 0.2]), first.dtheta0 + 0.3
    design = SD.stair_design(NAME, 0.032, TREAD)
    tables = MC.paced_climbs(SMALL, 0.032, TREAD, design, th, dth)
    grid = [(f, p, s) for f in MC.CLIMB_MATCHES for p in MC.CLIMB_PACES for s in MC.CLIMB_SHIFTS]
    assert len(tables) == len(grid)
    R = torso_vertical_outputs(SMALL)
    for table in tables:
        z, dz, _ = table(0.0)
        assert z == pytest.approx((R @ th)[1:], abs=1e-9) and dz == pytest.approx((R @ dth)[1:], abs=1e-9)
    base = {(f, s): t.duration / p for (f, p, s), t in zip(grid, tables, strict=True) if p == 1.1}
    for (f, p, s), t in zip(grid, tables, strict=True):
        assert t.duration / p == pytest.approx(base[(f, s)], rel=1e-9)
    # the fall's shifts and the fades change the step: no two tables alike
    ts = np.linspace(0.0, 0.6, 61)
    sampled = [np.concatenate([np.ravel(t(x)[0]) for x in ts]) for t in tables]
    assert min(np.abs(a - b).max() for i, a in enumerate(sampled) for b in sampled[i + 1:]) > 1e-4


def test_a_plan_the_search_finds_is_unchanged_and_no_other_sign_is_retried():
    rises = (0.05, 0.06, 0.07, 0.06)
    MS._mixed_plan.cache_clear()
    assert MS.mixed_staircase_gait(SMALL, rises, TREAD) is MS._mixed_plan(SMALL, rises, TREAD)
    # a staircase of both signs refused is refused as before, with the search's own reason ((-0.01, -0.01,
    # 0.11) walks since D83 (mixtransit), (0.07, 0.07, -0.07, -0.07) since D115 (deepmix); a jump up by 10 cm
    # from a 1 cm climb trips, D99, at ~0.1 s of CPU)
    with pytest.raises(PlanRefused, match=r"step 1 .onto a rise of 0.11 m from one of 0.01 m."):
        MS.mixed_staircase_gait(SMALL, (0.01, 0.11, -0.02, -0.02), TREAD)


def test_random_climbs_draw_from_lowest_and_the_walks_of_both_signs_keep_theirs():
    lo = MS.random_staircase(NAME, TREAD, 400, seed=4, sign=1, lowest=0.01)
    assert min(lo) == pytest.approx(0.01, abs=0.001) and max(lo) <= 0.11
    # the same draws as before D82 where lowest is the value RANDOM_CLIMB_LOWEST had (0.05 m)
    rng = np.random.default_rng(4)
    before = tuple(float(np.clip(round(float(r), 3), 0.05, 0.11)) for r in rng.uniform(0.05, 0.11, 50))
    assert MS.random_staircase(NAME, TREAD, 50, seed=4, sign=1, lowest=0.05) == before
    # the random walks of both signs draw their climbs from BOTH_SIGNS_CLIMB_LOWEST (0.05 m until D114, 0.02 m
    # since: lowmix2), not from RANDOM_CLIMB_LOWEST, nor from lowest where it is not given
    both = np.array(MS.random_staircase(NAME, TREAD, 400, seed=2, sign=0, flight=None))
    assert both[both > 0].min() == pytest.approx(MS.BOTH_SIGNS_CLIMB_LOWEST[(NAME, 362)]) and both.min() < 0.0
    old = np.array(MS.random_staircase(NAME, TREAD, 400, seed=2, sign=0, flight=None, lowest=0.05))
    assert old[old > 0].min() >= 0.05 and old.max() > 0.1


#: Seeds of 0-9 whose 50 uniform climbs (to the mm) from 0.05 m plan and walk (all ten; the search as before).
UNIFORM_FROM_5CM = tuple(range(10))
#: And from 0.02 m (RANDOM_CLIMB_LOWEST from D82 to D142): all ten (1 and 3 by the retry).
UNIFORM_FROM_2CM = tuple(range(10))
#: And from RANDOM_CLIMB_LOWEST (0.01 m since D142 (highriser)): all ten. D82: 3 by the retry; 7 refused at
#: step 39, 0.093 -> 0.025 m (from the fast arrival of a 9.3 cm climb nearly every candidate lands 9.5-34 cm
#: past its foothold and slips or lifts off); 8 refused, the retry at step 17, 0.036 -> 0.069 m; D99
#: (jumpclimb): 8 plans by the jump retry given a larger retry budget, tests/test_mixed_jump.py; D122
#: (uniformedge): 8 plans under the default budget, the jump retry run before the stopped one, 4684 new steps
#: of the 7500; D142: 7 plans by the jump retry with the high riser's climbs (its step 41, 0.037 -> 0.098 m,
#: tripped from every state before), 7004 new steps of the 7500.
UNIFORM_DRAWN = tuple(range(10))
#: And 1 cm random walks from 0.01 m (D82: all ten; 2, 3, 8 by the retry).
WALK_FROM_1CM = tuple(range(10))


@pytest.mark.slow
@pytest.mark.parametrize("seed", UNIFORM_FROM_5CM)
def test_uniform_random_climbs_from_5cm_of_50_steps_walk(seed):
    rises = MS.random_staircase(NAME, TREAD, 50, seed=seed, sign=1, lowest=0.05)
    assert max(abs(np.diff(rises))) > 0.04  # jumps of several centimetres
    _margins_positive(_check_walk(_mixed(rises), rises))


@pytest.mark.slow
@pytest.mark.parametrize("seed", UNIFORM_DRAWN)
def test_random_climbs_as_drawn_of_50_steps_walk(seed):
    rises = MS.random_staircase(NAME, TREAD, 50, seed=seed, sign=1)
    assert rises == MS.random_staircase(NAME, TREAD, 50, seed=seed, sign=1, lowest=0.01)  # from 1 cm (D142)
    assert min(rises) < 0.03  # low climbs drawn (RANDOM_CLIMB_LOWEST)
    _margins_positive(_check_walk(_mixed(rises), rises))


@pytest.mark.slow
@pytest.mark.parametrize("seed", UNIFORM_FROM_2CM)
def test_uniform_random_climbs_from_2cm_of_50_steps_walk(seed):
    rises = MS.random_staircase(NAME, TREAD, 50, seed=seed, sign=1, lowest=0.02)
    assert min(rises) >= 0.02
    _margins_positive(_check_walk(_mixed(rises), rises))


def test_a_random_walk_of_climbs_draws_from_its_own_lowest_climb_by_default():
    """D139: the small biped's 1 cm walks of climbs default to RANDOM_WALK_CLIMB_LOWEST (0.01 m, where all ten
    were verified), not the uniform draws' 0.02 m (0.01 m too since D142 (highriser)); a given ``lowest`` and
    the uniform draws are as before."""
    assert MS.RANDOM_WALK_CLIMB_LOWEST[(NAME, 362)] == 0.01 == MS.RANDOM_CLIMB_LOWEST[(NAME, 362)]
    for seed in range(10):
        walk = MS.random_staircase(NAME, TREAD, 50, seed=seed, sign=1, step=0.01)
        assert walk == MS.random_staircase(NAME, TREAD, 50, seed=seed, sign=1, step=0.01, lowest=0.01)
        assert min(walk) >= 0.01
    below = [min(MS.random_staircase(NAME, TREAD, 50, seed=s, sign=1, step=0.01)) for s in range(10)]
    assert min(below) < 0.02  # the default reaches below the uniform draws' former edge in some seed
    uniform = MS.random_staircase(NAME, TREAD, 50, seed=3, sign=1)
    assert uniform == MS.random_staircase(NAME, TREAD, 50, seed=3, sign=1, lowest=0.01)
    assert min(MS.random_staircase(NAME, TREAD, 50, seed=3, sign=1, step=0.01, lowest=0.03)) >= 0.03


@pytest.mark.slow
@pytest.mark.parametrize("seed", WALK_FROM_1CM)
def test_random_walks_of_climbs_from_1cm_of_50_steps_walk(seed):
    rises = MS.random_staircase(NAME, TREAD, 50, seed=seed, sign=1, step=0.01)  # from 0.01 m (D139)
    _margins_positive(_check_walk(_mixed(rises), rises))


# -- D82's addendum (lowjunction): the climbs' last retry, the design rise stopped on the 0.04 m junction --


def test_the_climb_junction_is_the_branch_row_s_end_and_a_design_rise_stops_on_it():
    assert MS._climb_junctions(NAME, TREAD) == (0.04,)  # (6, 7) is one family (BAND_BRANCHES): no junction
    stops = MS._junctions(NAME, TREAD) + MS._climb_junctions(NAME, TREAD)
    # 0.037 -> 0.049 slews to 0.047, across 0.04: stopped there for a step, then on (within SLEW of 0.04)
    assert MS._design_rises((0.037, 0.049, 0.06), stops) == pytest.approx([0.037, 0.04, 0.05])
    assert MS._design_rises((0.037, 0.049, 0.06), MS._junctions(NAME, TREAD)) == pytest.approx([0.037, 0.047,
                                                                                                 0.057])
    # the branch row (the 0.04 m end continued from the 0.05 m family) where a climb arrives on 0.04 m from
    # inside the interval and while it stays there; not where it arrives from below
    rises = [0.044, 0.04, 0.04, 0.038, 0.04]
    plain = [SD.stair_design(NAME, r, TREAD, bands=False) for r in rises]
    row = SD._options(SD.CLIMB_BRANCHES[(NAME, 362)][(4, 5)][4][0], 0.04)
    inside = MS._junction_designs(NAME, TREAD, rises, plain, inside=True)
    assert [d == row for d in inside] == [False, True, True, False, False]
    assert MS._junction_designs(NAME, TREAD, rises, plain) == plain  # D78's retry: no crossing, no change


#: A 1 cm random walk of climbs from 0.02 m refused by every search before the junction stop (D82: seed 8,
#: the retry refused; plans with the design rises stopped on 0.04 m at steps 12, 20, 42 and 46).
STOPPED_WALK = MS.random_staircase(NAME, TREAD, 50, seed=8, sign=1, step=0.01, lowest=0.02)


@pytest.mark.slow
def test_a_walk_refused_before_the_junction_stop_walks_with_it():
    stops = MS._junctions(NAME, TREAD) + MS._climb_junctions(NAME, TREAD)
    assert MS._design_rises(STOPPED_WALK, stops) != MS._design_rises(STOPPED_WALK, MS._junctions(NAME, TREAD))
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    with pytest.raises(PlanRefused):
        MS._mixed_search(SMALL, STOPPED_WALK, TREAD, False, paced=True)  # D82's retry without the stop
    plan = MS.mixed_staircase_gait(SMALL, STOPPED_WALK, TREAD)
    assert plan is MC.climb_plan(SMALL, STOPPED_WALK, TREAD)
    _margins_positive(_check_walk(_mixed(STOPPED_WALK), STOPPED_WALK))


# -- D114 (lowmix2): the climbs' retry inside a staircase of both signs ---------------------------------
def test_the_climbs_retry_of_both_signs_runs_only_at_a_climb_after_a_climb(monkeypatch):
    """mixed_retry's gate alone (no simulation: each search refused at once). A staircase of one sign, or one
    whose refusals (the plain search's, the transit retry's furthest) both name a change of sign or a
    descent, is refused with the plain search's refusal and nothing searched; one refused at a climb after a
    climb is searched with the paced tier and the posed steps from step 1, its refusal still the first's."""
    searched = []

    def search(model, rises, tread, junction, **kw):
        searched.append((junction, kw))
        raise PlanRefused("mixed staircase: step 9 (onto a rise of 0.03 m from one of 0.03 m) would slip")

    monkeypatch.setattr(MS, "_mixed_search", search)
    both = (0.045, 0.036, 0.03, -0.02, -0.02, 0.05)
    for rises, words in [((0.045, 0.036, 0.03), "step 1"), (both, "step 3"), (both, "step 4")]:
        first = PlanRefused(f"mixed staircase: {words} (onto a rise) would slip")
        with pytest.raises(PlanRefused) as e:
            MC.mixed_retry(SMALL, rises, TREAD, first)
        assert e.value is first and not searched
    first = PlanRefused("mixed staircase: step 3 (onto a rise of -0.02 m from one of 0.03 m) would slip")
    first.furthest_refusal = PlanRefused("mixed staircase: step 2 (onto a rise of 0.03 m) would slip")
    with pytest.raises(PlanRefused) as e:
        MC.mixed_retry(SMALL, both, TREAD, first)
    assert e.value is first and searched
    assert all(kw["paced"] and kw["posed"] == 1 and not kw.get("deep") for _, kw in searched)


#: A 50-step random walk of both signs from 0.02 m (BOTH_SIGNS_CLIMB_LOWEST since D114), seed 8: 0.023 ...
#: 0.042 m climbs across the 0.04 m junction, then descents to -0.05 m; refused by the plain search at step 4
#: (0.034 -> 0.042 m, across the junction; D109: "no retry spends a step"), planned by the climbs' retry, run
#: before the transit retry there (the paced tier with the posed steps reaches step 34, -0.05 -> -0.042 m,
#: and with the deep tier too plans).
BOTH_SIGNS_LOW_WALK = MS.random_staircase(NAME, TREAD, 50, seed=8, sign=0, flight=None, lowest=0.02)


@pytest.mark.slow
def test_a_walk_of_both_signs_refused_at_a_low_climbing_run_walks_by_the_climbs_retry():
    from bipedlab.gaits import _mixed_budget as MB

    assert min(BOTH_SIGNS_LOW_WALK) < -0.045 and 0.0 < min(r for r in BOTH_SIGNS_LOW_WALK if r > 0) < 0.025
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    MS.mixed_staircase_gait(SMALL, BOTH_SIGNS_LOW_WALK, TREAD)
    searches = [(s["search"], s["flags"], s["reach"], s["refusal"] is None) for s in MB.LAST[0].searches]
    assert searches == [("plain", (False, False, False), 4, False), ("paced", (True, 1, False), 34, False),
                        ("paced", (True, 1, True), 50, True)]  # fmt: skip
    _margins_positive(_check_walk(_mixed(BOTH_SIGNS_LOW_WALK), BOTH_SIGNS_LOW_WALK))
