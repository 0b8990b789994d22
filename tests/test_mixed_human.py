"""tzafestas-human in seeded random mixed staircases at its tread 0.533 m (docs/decisions.md D116 (humanmix)).

The regions the human's random staircases are drawn in (``random_staircase``: ``RANDOM_DESCENT_DEEPEST``,
``RANDOM_WALK_DESCENT_DEEPEST``, ``RANDOM_CLIMB_LOWEST``, ``RANDOM_CLIMB_HIGHEST``, ``MIXED_REGION``,
``BOTH_SIGNS_*``, keyed ("tzafestas-human", 533)) are those where all ten 50-step staircases of seeds 0-9
planned (cold, under the planner's own retry budget) and walked clean (``benchmarks/mixed_region.py --model
tzafestas-human --tread 0.533``). Every walk here is checked on the simulated trajectory (computed torque,
lambda = 150, the exact model, mu = 0.66) by test_stair_designs._check_walk: each impact admissible
(Chevallereau et al. 2004, eq. (20), (23) recomputed from the recorded impulse), the reaction inside the
cone, no contact event, every foot on its own tread, the swing foot never below the staircase.
"""

import numpy as np
import pytest

from bipedlab import models
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from stair_checks import KINDS, walk_plan
from test_stair_designs import _check_walk

NAME, TREAD = "tzafestas-human", 0.533
KEY = (NAME, 533)
HUMAN = models.get(NAME)



def _drawn(kind, seed, n=50):
    return MS.random_staircase(NAME, TREAD, n, seed=seed, **KINDS[kind])


def _ranges(kind):
    """The measured ranges (m) of ``kind``'s rises: [(lo, hi)] of each sign it draws."""
    down = (MS.RANDOM_DESCENT_DEEPEST[KEY], -0.01)
    walk_down = (MS.RANDOM_WALK_DESCENT_DEEPEST[KEY], -0.01)
    top = SD.tabulated(NAME, TREAD, 1)[-1]  # where no highest climb is keyed: the table's top
    up = (MS.RANDOM_CLIMB_LOWEST[KEY], MS.RANDOM_CLIMB_HIGHEST.get(KEY, top))
    both = [(MS.BOTH_SIGNS_DESCENT_DEEPEST[KEY], -0.01),
            (MS.BOTH_SIGNS_CLIMB_LOWEST[KEY], MS.BOTH_SIGNS_CLIMB_HIGHEST.get(KEY, top))]
    return {"descents": [down], "descent walks": [walk_down], "climbs": [up], "climb walks": [up],
            "flights": list(MS.MIXED_REGION[KEY]), "walk of both signs": both}[kind]


@pytest.mark.parametrize("kind", KINDS)
def test_the_human_s_draws_stay_inside_its_measured_ranges_and_reach_their_edges(kind):
    """Seeds 0-9, 50 stairs (the staircases the slow test walks): every rise inside one of the kind's
    ranges (the human's own keys, not the small biped's), and together they come within 2 mm of each end
    of each range, so the slow test verifies the whole region, not a part of it."""
    rises = np.concatenate([_drawn(kind, s) for s in range(10)])
    ranges = _ranges(kind)
    inside = np.zeros(rises.shape, bool)
    for lo, hi in ranges:
        inside |= (rises >= lo - 1e-12) & (rises <= hi + 1e-12)
        part = rises[(rises >= lo - 1e-12) & (rises <= hi + 1e-12)]
        assert part.min() <= lo + 0.002 and part.max() >= hi - 0.002, (kind, lo, hi, part.min(), part.max())
    assert inside.all(), rises[~inside]
    if len(ranges) == 2:  # both signs: it changes sign
        assert (np.diff(np.sign(rises)) != 0).sum() > 2


def test_a_refusal_names_the_human_s_region_of_both_signs():
    (dlo, dhi), (ulo, uhi) = MS.MIXED_REGION[KEY]
    words = MS._region_words(NAME, TREAD)
    assert f"over {dhi:g} to {dlo:g} m down and {ulo:g}-{uhi:g} m up" in words


def _walks_clean(rises):
    plan = MS.mixed_staircase_gait(HUMAN, rises, TREAD)
    m = _check_walk(walk_plan(HUMAN, plan, rises, TREAD), rises, tread=TREAD, model=HUMAN)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
@pytest.mark.parametrize("kind", KINDS)
def test_the_human_s_random_staircases_of_50_steps_plan_and_walk(kind, seed):
    """Each kind's ten 50-step staircases of seeds 0-9 (D116's measurement): planned under the planner's
    own retry budget, walked, and checked on the trajectory."""
    _walks_clean(_drawn(kind, seed))


#: D156 (lowflights): ``MIXED_REGION`` before D166 (humanflighthigh), which widened its climbs to 0.125 m.
D156_REGION = ((-0.05, -0.01), (0.01, 0.11))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("kind", KINDS)
def test_the_human_s_random_staircases_of_100_steps_plan_and_walk(kind, seed):
    """The issue's 100-step staircases, seeds 0-3 of each kind (D116: each within its retries' budget of 15000
    new simulated steps, the most 10173 then: seed 2's climbs; since D152 and D156 10682 and 10433; since
    D166 the flights to 0.125 m, seed 2 at 14082: the transit retry refused, the unplaced search stopped at
    its share, then the deep retry)."""
    _walks_clean(_drawn(kind, seed, 100))


#: D166 (humanflighthigh): 50-stair flights of ``MIXED_REGION`` (climbs to 0.125 m) with climbs above D156's
#: top (0.11 m) and above 0.12 m, each with the searches its plan runs. Seed 0 (eight above 0.11 m, four above
#: 0.12 m: 0.123 m at steps 15-17, 0.124 m at 47) and seed 7 (four; 0.124, 0.123, 0.124 m at steps 10, 37, 38)
#: by the plain search; seed 9 (four; 0.123, 0.121 m at steps 8-9, 0.123 m at 14), refused by the plain search
#: at step 32, by the transit retry (1174 new steps of the 7500); ~1-4 s of CPU each.
HIGH_TOP = {0: ["plain"], 7: ["plain"], 9: ["plain", "transit"]}


@pytest.mark.slow
@pytest.mark.parametrize("seed", HIGH_TOP)
def test_the_human_s_flights_with_climbs_above_0_12_m_plan_and_walk(seed):
    """D166: each draws four climbs or more above 0.11 m and three above 0.12 m, plans by the searches named
    under the default budget and walks clean, checked on the trajectory."""
    from bipedlab.gaits import _mixed_budget as MB

    rises = _drawn("flights", seed)
    high = np.array(rises)
    assert (high > D156_REGION[1][1]).sum() >= 4 and (high > 0.12).sum() >= 3
    assert high.max() <= MS.MIXED_REGION[KEY][1][1]
    MS._mixed_plan.cache_clear()
    _walks_clean(rises)
    b = MB.LAST[0]
    assert [s["search"] for s in b.searches] == HIGH_TOP[seed] and b.searches[-1]["refusal"] is None
    assert b.spent <= b.limit and not b.stopped


#: Eight stairs of the human's region of both signs (seed 1: -0.012, 0.046, -0.017, -0.016, 0.097, 0.097,
#: -0.018, 0.025 m since D166 (climbs to 0.125 m; D156's, to 0.11 m: 0.041, 0.085, 0.086 and 0.023 m in their
#: places; D151's draw, from 0.05 m: 0.069, 0.095, 0.096 and 0.058 m), five changes of sign,
#: climb -> descent and descent -> climb),
#: planned by the plain search (~1.7 s of CPU cold, its designs' cycles included, D116): the default run's
#: walk of the region; the slow test above walks the ten 50-step ones.
SHORT_FLIGHTS = MS.random_staircase(NAME, TREAD, 8, seed=1, sign=0)


def test_a_short_human_staircase_of_both_signs_from_its_region_plans_and_walks():
    rises = np.array(SHORT_FLIGHTS)
    (dlo, dhi), (ulo, uhi) = MS.MIXED_REGION[KEY]
    assert np.all(((rises >= dlo) & (rises <= dhi)) | ((rises >= ulo) & (rises <= uhi)))
    signs = np.sign(rises)
    assert ((signs[:-1] > 0) & (signs[1:] < 0)).any() and ((signs[:-1] < 0) & (signs[1:] > 0)).any()
    _walks_clean(SHORT_FLIGHTS)


def test_the_human_s_own_transitions_are_keyed_by_its_model_and_tread_and_built_at_a_climb_onto_a_descent():
    """D130 (humantransit): ``OWN_TRANSITS`` has rows for ("tzafestas-human", 533) only (the small biped,
    and the human at another tread, get none, so their retries never run the own search), each built by
    ``own_steps`` at a climb -> descent and nowhere else."""
    from bipedlab.gaits import _mixed_transit as MT

    rows = MT.own_rows(NAME, TREAD)
    assert rows and all(len(x) == len(MS._TRANSIT_NAMES) + 2 for x in rows)
    assert MT.own_rows("tzafestas-small", 0.362) == () and MT.own_rows(NAME, 0.50) == ()
    design = SD.stair_design(NAME, 0.07, TREAD, bands=False)
    start = MS._gait(HUMAN, 0.07, TREAD, design, 1)
    th, dth = start.theta0, start.dtheta0
    assert len(MT.own_steps(HUMAN, (0.07, -0.03, -0.03), TREAD, 1, th, dth)) == len(rows)
    assert MT.own_steps(HUMAN, (0.07, -0.03, -0.03), TREAD, 2, th, dth) == []  # a descent after a descent
    assert MT.own_steps(HUMAN, (-0.03, 0.07), TREAD, 1, th, dth) == []  # a descent -> climb
    assert MT.own_steps(HUMAN, (0.07, 0.07), TREAD, 1, th, dth) == []  # a climb after a climb
    assert MT.own_steps(HUMAN, (0.07, -0.03), 0.50, 1, th, dth) == []  # another tread: none


#: D130: stairs 4-17 of the 50-step flight over -0.045 ... -0.01 / 0.05 ... 0.09 m at seed 8, refused before
#: D130 at step 10 (onto -0.044 m from -0.04 m): the climb -> descent transition onto -0.04 m lands clean,
#: the descent after it only slowed (the posed tier's paces), and from there every descent -> climb falls
#: back; the transit and deep retries refused at step 11, 3202 new steps (D134: the own search now runs
#: before them).
OWN_CASE = (0.074, 0.082, -0.032, -0.036, -0.044, 0.066, 0.068, 0.067, 0.069, -0.04, -0.044, 0.065, 0.069,
            0.076)


@pytest.mark.slow
def test_a_flight_refused_at_a_slowed_descent_plans_by_the_human_s_own_transitions_and_walks():
    """D130: ``OWN_CASE`` plans in the own search and walks clean (after the transit and deep retries
    refused it in D130; since D134 the own search runs first, the plain search refused at the slowed
    descent); without the rows it is refused (~9 s for both with the walk, D134)."""
    from bipedlab.gaits import _mixed_budget as MB
    from bipedlab.gaits import _mixed_transit as MT
    from bipedlab.planning import PlanRefused

    MS._mixed_plan.cache_clear()
    _walks_clean(OWN_CASE)
    b = MB.LAST[0]
    assert [s["search"] for s in b.searches] == ["plain", "own"] and b.searches[-1]["refusal"] is None
    saved = dict(MT.OWN_TRANSITS)
    try:
        MT.OWN_TRANSITS.clear()
        MS._mixed_plan.cache_clear()
        with pytest.raises(PlanRefused, match="step 10"):
            MS.mixed_staircase_gait(HUMAN, OWN_CASE, TREAD)
        assert "own" not in MB.LAST[0].by
    finally:
        MT.OWN_TRANSITS.update(saved)
        MS._mixed_plan.cache_clear()


#: D134 (humanshare): a climb -> descent -> descent -> climb, repeated: step 2 (0-based) is the descent just
#: after a climb -> descent (``_mixed_transit.slowed_descent``), step 1 the transition itself, step 3 the
#: descent -> climb after it.
FOUR = (0.07, -0.03, -0.03, 0.07) * 13


def _chain(monkeypatch, own_plans=False):
    """The transit retry's entry (``_transit_retry``) with the own search and the transit retry stood in
    for (no simulation): each logs its name; the own search plans where ``own_plans``, else is refused."""
    from bipedlab.gaits import _mixed_transit as MT
    from bipedlab.planning import PlanRefused

    log = []

    def own_retry(model, rises, tread):
        log.append("own")
        if own_plans:
            return "own plan"
        raise PlanRefused("own: step 5")

    def retry(model, rises, tread, first):
        log.append("transit")
        return "transit plan"

    monkeypatch.setattr(MT, "own_retry", own_retry)
    monkeypatch.setattr(MT, "retry", retry)

    def run(model, tread, k):
        from bipedlab.planning import PlanRefused

        log.clear()
        first = PlanRefused(f"mixed staircase 0.07, ...: step {k} (onto a rise of {FOUR[k]:g} m)")
        return MS._transit_retry(model, FOUR, tread, first), list(log)

    return run


def test_the_human_s_own_search_runs_before_the_transit_retry_only_where_refused_at_the_slowed_descent(
        monkeypatch):
    """D134: refused at the descent just after a climb -> descent (step 2), the human's own search runs
    first (refused, the transit retry after it; planning, the transit retry not at all); refused at the
    transition itself or at the climb after the descents, the transit retry alone; the small biped, and
    the human at a tread without rows, never run it there."""
    run = _chain(monkeypatch)
    assert run(HUMAN, TREAD, 2) == ("transit plan", ["own", "transit"])
    assert run(HUMAN, TREAD, 6) == ("transit plan", ["own", "transit"])
    assert run(HUMAN, TREAD, 1) == ("transit plan", ["transit"])
    assert run(HUMAN, TREAD, 3) == ("transit plan", ["transit"])
    assert run(models.get("tzafestas-small"), 0.362, 2) == ("transit plan", ["transit"])
    assert run(HUMAN, 0.50, 2) == ("transit plan", ["transit"])
    run = _chain(monkeypatch, own_plans=True)
    assert run(HUMAN, TREAD, 2) == ("own plan", ["own"])


def test_the_human_s_own_search_runs_after_the_deep_retry_only_where_it_did_not_run_first(
        monkeypatch):
    """D134: the retries after the transit one (``_mixed_retried``, stood in for: no simulation) run the own
    search after the deep retry where the plain search was refused elsewhere than at a slowed descent, and
    not again where it was (it ran before the transit retry there, ``_transit_retry``)."""
    from bipedlab.gaits import _mixed_cross as MX
    from bipedlab.gaits import _mixed_transit as MT
    from bipedlab.planning import PlanRefused

    log = []

    def search(model, rises, tread, junction, **flags):
        log.append("deep" if flags.get("deep") else "other")
        raise PlanRefused("deep: step 9")

    def own_retry(model, rises, tread):
        log.append("own")
        raise PlanRefused("own: step 9")

    def cross(model, rises, tread, refused):
        log.append("cross")
        raise refused

    monkeypatch.setattr(MS, "_mixed_search", search)
    monkeypatch.setattr(MT, "own_retry", own_retry)
    monkeypatch.setattr(MX, "retry", cross)
    for k, chain in ((2, ["deep", "cross"]), (3, ["deep", "own", "cross"]), (1, ["deep", "own", "cross"])):
        log.clear()
        first = PlanRefused(f"mixed staircase 0.07, ...: step {k} (onto a rise of {FOUR[k]:g} m)")
        with pytest.raises(PlanRefused) as e:
            MS._mixed_retried(HUMAN, FOUR, TREAD, first)
        assert e.value is first and log == chain, (k, log)


def test_the_human_s_transit_share_stops_its_retry_in_a_staircase_of_both_signs_and_not_of_one_sign():
    """D134: ``RETRY_SHARES``' human entry (its transit retry, 75 a stair): a stand-in transit retry that
    would plan after 5000 new simulated steps of a 50-stair staircase of both signs is stopped at 3750 (the
    plain search's refusal raised, the retry kept to resume) and, resumed with the rest of the budget,
    plans; in 50 descents it runs to its plan unstopped; its deep retry draws no share."""
    from bipedlab.gaits import _mixed_budget as MB
    from bipedlab.planning import PlanRefused

    def retry(name, steps):
        done = [0]

        def run():  # draws ``steps`` (the ones drawn before recalled, as the memo hands a resumed search)
            MB.begin(name, (name,), [], [None])
            for k in range(done[0], steps):
                done[0] = k + 1
                MB.draw(1, step=k)
            return "plan"

        return run

    both, down = (0.07, -0.03) * 25, (-0.03,) * 50
    first = PlanRefused("mixed staircase 0.07, ...: step 3 (onto a rise of -0.03 m)")
    assert MB.share_for(KEY, "transit", 50) == 3750 and MB.share_for(KEY, "deep", 50) is None
    with MB.budgeted(MB.limit_for(50)) as b:
        with pytest.raises(PlanRefused) as e:
            MS._shared("transit", retry("transit", 5000), HUMAN, both, TREAD, first)
        assert e.value is first and b.spent == 3751 and len(b.stopped) == 1
        assert MS._resumed(first) == "plan" and b.spent == 5000
    with MB.budgeted(MB.limit_for(50)) as b:
        assert MS._shared("transit", retry("transit", 5000), HUMAN, down, TREAD, first) == "plan"
        assert b.stopped == [] and b.spent == 5000
    with MB.budgeted(MB.limit_for(50)) as b:
        assert MS._shared("deep", retry("deep", 7000), HUMAN, both, TREAD, first) == "plan"
        assert b.stopped == [] and b.spent == 7000


#: D134: flights of the widened region (to 0.11 m) whose plan the new order decides: (stairs, seed, the
#: searches the plan runs, the retries left stopped at their share). Seed 8 (50 stairs) is refused by the
#: plain search at the descent just after a climb -> descent (step 18, -0.04 -> -0.044 m) and planned by the
#: own search before the transit retry (refused on main: the transit retry spent 6763 new steps and the own
#: search after it reached step 32 when the budget ended); 100 stairs at seed 0, refused at step 85 (a
#: climb), by the deep retry after the transit retry is stopped at its share (14705 of 15000 new steps
#: without the share).
#: (D151 widened the region to -0.05 m: these are D134's region's draws, drawn in it.)
WIDENED = {"50 stairs, seed 8": (50, 8, ["plain", "own"], []),
           "100 stairs, seed 0": (100, 0, ["plain", "transit", "transit", "transit", "deep"], ["transit"])}
D134_REGION = ((-0.045, -0.01), (0.05, 0.11))


@pytest.mark.slow
@pytest.mark.parametrize("case", WIDENED)
def test_the_widened_flights_are_planned_by_the_own_search_first_or_past_the_transit_retry_s_share(case):
    """D134: each plan runs the searches named (the last one planning), its stopped retries as named, and
    walks clean (~7 s and ~30 s of CPU)."""
    from bipedlab.gaits import _mixed_budget as MB

    n, seed, searches, stopped = WIDENED[case]
    MS._mixed_plan.cache_clear()
    _walks_clean(MS.random_staircase(NAME, TREAD, n, seed=seed, sign=0, region=D134_REGION))
    b = MB.LAST[0]
    assert [s["search"] for s in b.searches] == searches and b.searches[-1]["refusal"] is None
    assert [s[2] for s in b.stopped] == stopped and b.spent <= b.limit


def _sign_refusals(monkeypatch):
    """benchmarks/sign_refusals.py as a module (its own imports need benchmarks/ on the path)."""
    import importlib.util
    import pathlib

    bench = pathlib.Path(__file__).parents[1] / "benchmarks"
    monkeypatch.syspath_prepend(str(bench))
    spec = importlib.util.spec_from_file_location("sign_refusals", bench / "sign_refusals.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


class _Path:
    """A stand-in for a recorded one-step run of the human (what ``nose_path`` reads): the stance foot
    held at ``foot``, the swing foot at ``foot + offsets``, the stance leg at ``theta`` (rows of five
    absolute angles), one impact at ``land`` (s) or none, and ``events`` ((kind, time) pairs)."""

    def __init__(self, t, foot, offsets, theta, land=None, events=()):
        from types import SimpleNamespace

        self.t, self.model = np.asarray(t), HUMAN
        self.foot = np.tile(np.asarray(foot, float), (len(t), 1))
        self._offsets, self.theta = np.asarray(offsets, float), np.asarray(theta, float)
        self.impacts = [] if land is None else [SimpleNamespace(time=land)]
        self.events = [SimpleNamespace(kind=SimpleNamespace(name=k), time=s) for k, s in events]

    def swing_foot_offsets(self):
        return self._offsets


def test_the_nose_path_probe_measures_the_swing_foot_over_the_stance_tread_s_nose(monkeypatch):
    """D151: ``sign_refusals.nose_path`` on a swing foot carried 40 mm over a climb -> descent's stance tread
    (rises 0.06, 0.06, -0.03; the stance tread at step 2, 0.12 m up, its nose at 0.2 + 2 x 0.533 m) reads
    40 mm over the tread, 40 mm from the nose corner and 40 mm as it crosses it, at the phase it crosses, the
    hip over the stance foot, no violation; the same path with a slip at 30 % (the swing foot still behind the
    riser) reads the slip there, and its dive into the stair after the slip is not counted."""
    sr = _sign_refusals(monkeypatch)
    rises, j = (0.06, 0.06, -0.03), 2
    H, nose = 0.12, 0.2 + 2 * TREAD
    stance = (nose - 0.3, H)
    t = np.linspace(0.0, 1.0, 201)
    x = (nose - 0.9) + 1.2 * t  # from behind the riser (nose - 0.533) to 0.3 m past the nose
    y = np.where(t < 0.2, H - 0.06 + (0.1 / 0.2) * t, H + 0.04)  # up over the riser, then 40 mm over
    lean = np.column_stack([np.linspace(-0.3, 0.3, t.size)] * 2 + [np.zeros((t.size, 3))])
    offsets = np.column_stack([x - stance[0], y - stance[1]])
    got = sr.nose_path(_Path(t, stance, offsets, lean, land=1.0), rises, TREAD, j)
    assert got["first"] is None and got["over"]
    assert got["gap"] == pytest.approx(0.04) and got["corner"] == pytest.approx(0.04, abs=1e-9)
    assert got["at_nose"][0] == pytest.approx(0.04) and got["at_nose"][1] == pytest.approx(0.75, abs=0.006)
    dive = np.where(t > 0.3, H - 0.2, y)  # after the slip: into the stair (a recorded run goes on)
    back = np.column_stack([np.linspace(-0.3, -0.1, t.size)] * 2 + [np.zeros((t.size, 3))])
    got = sr.nose_path(_Path(t, stance, np.column_stack([x - stance[0], dive - stance[1]]), back,
                             events=[("SLIP", 0.3), ("PENETRATION", 0.5)]), rises, TREAD, j)
    kind, phase, place, dx, dy = got["first"]
    assert (kind, place) == ("slip", "behind") and phase == pytest.approx(0.3)
    assert dx == pytest.approx(-0.9 + 1.2 * 0.3, abs=0.007) and dy == pytest.approx(0.04)
    assert not got["over"] and np.isnan(got["gap"]) and np.isnan(got["at_nose"][0])


#: D151 (humanflight): a climb -> descent after two climbs at step 3 (0-based), and one after a descent ->
#: climb at step 6 (rises[4] a descent).
TWO_UP = (0.07, 0.07, 0.066, -0.03, -0.03, 0.07, -0.03, -0.03) * 6


def _transit_refused(k):
    """The plain search's refusal as the transit retry hands it on: its furthest refusal at step ``k``."""
    from bipedlab.planning import PlanRefused

    first = PlanRefused("mixed staircase 0.07, ...: step 2 (onto a rise of 0.066 m)")
    first.furthest_refusal = PlanRefused(f"mixed staircase 0.07, ...: step {k} (onto a rise of -0.03 m)")
    return first


def test_the_unplaced_search_is_wanted_for_the_human_where_the_transit_retry_is_refused_after_two_climbs():
    """D151: the unplaced search runs (``_mixed_plan``, its own gate; the paced transit search's stays shut
    for the human, which has no share for it) where the transit retry's furthest refusal is a climb ->
    descent after two climbs, for the human at 0.533 m only: not after a descent -> climb, not at a descent
    or a climb, not without a transit refusal, not for the small biped or the human at another tread, not
    in a staircase of one sign."""
    from bipedlab.gaits import _mixed_transit as MT

    assert MT.unplaced_wanted(HUMAN, TWO_UP, TREAD, _transit_refused(3))
    assert not MT.paced_wanted(HUMAN, TWO_UP, TREAD, _transit_refused(3))
    assert MT.unplaced_wanted(HUMAN, TWO_UP, TREAD, _transit_refused(11))  # the next flight's
    for k in (6, 4, 2, 5):  # after a descent -> climb; a descent after a descent; climbs
        assert not MT.unplaced_wanted(HUMAN, TWO_UP, TREAD, _transit_refused(k)), k
    no_transit = _transit_refused(3)
    del no_transit.furthest_refusal
    assert not MT.unplaced_wanted(HUMAN, TWO_UP, TREAD, no_transit)
    assert not MT.unplaced_wanted(models.get("tzafestas-small"), TWO_UP, 0.362, _transit_refused(3))
    assert not MT.unplaced_wanted(HUMAN, TWO_UP, 0.50, _transit_refused(3))
    assert not MT.unplaced_wanted(HUMAN, (0.07,) * 48, TREAD, _transit_refused(3))


def test_the_unplaced_search_is_the_deep_search_unranked_by_the_foothold_and_its_own_search(monkeypatch):
    """D151: ``unplaced_retry`` runs the unplaced search (stood in for: no simulation): the deep retry's
    search (deep=True) under its own name with ``unplaced=True``, the module's ``PLACE_WEIGHT`` never
    changed (a plan in another thread ranks as ever); refused, it raises the plain search's refusal and
    puts the searched tier's counts back."""
    from bipedlab.gaits import _mixed_budget as MB
    from bipedlab.gaits import _mixed_transit as MT
    from bipedlab.planning import PlanRefused

    seen = []

    def search(model, rises, tread, junction, plans=True, **flags):
        seen.append((flags, MS.PLACE_WEIGHT))
        if not plans:
            MT.put_search_counts((9, {3: 2}))  # what a refused search leaves
            raise PlanRefused("unplaced: step 9")
        return "unplaced plan"

    weight, first = MS.PLACE_WEIGHT, _transit_refused(3)
    assert weight > 0.0
    monkeypatch.setattr(MS, "_mixed_search", search)
    with MB.budgeted(MB.limit_for(len(TWO_UP))):
        assert MT.unplaced_retry(HUMAN, TWO_UP, TREAD, first) == "unplaced plan"
    assert seen == [(dict(deep=True, name="unplaced", unplaced=True), weight)] and MS.PLACE_WEIGHT == weight
    monkeypatch.setattr(MS, "_mixed_search", lambda *a, **k: search(*a, plans=False, **k))
    MT.put_search_counts((1, {}))
    with MB.budgeted(MB.limit_for(len(TWO_UP))):
        with pytest.raises(PlanRefused) as e:
            MT.unplaced_retry(HUMAN, TWO_UP, TREAD, first)
    assert e.value is first and MS.PLACE_WEIGHT == weight and MT.search_counts() == (1, {})


def test_the_unplaced_search_runs_under_its_own_share_of_the_budget():
    """review11 on D151: refused, the unplaced search must not spend the budget of the retries after it (the
    deep, own and cross ones), so in a staircase of both signs it has a share (stopped there, it is resumed
    with the others, D120): the human's entry names it under the search's own name."""
    from bipedlab.gaits import _mixed_budget as MB
    from bipedlab.gaits import _mixed_transit as MT

    share = MB.share_for(("tzafestas-human", 533), MT.UNPLACED_TIER, 50)
    assert share is not None and 1651 < share < MB.limit_for(50)  # above seed 8's 1651, below the budget
    assert MB.share_for(("tzafestas-human", 533), MT.PACED_TIER, 50) is None  # D144's gate stays shut


def test_the_unplaced_search_counts_as_its_own_search_in_the_budget(monkeypatch):
    """D151: ``_mixed_search(..., unplaced=True)``'s budget entry carries "unplaced" in its flags, so the deep
    retry after it (the same tiers, ranked by the foothold) is not skipped as its repeat (D89); read where
    the search begins, before any step is simulated."""
    from bipedlab.gaits import _mixed_budget as MB

    begun = []

    class Begun(Exception):
        pass

    def begin(search, flags, design_rises, designs):
        begun.append((search, flags))
        raise Begun

    monkeypatch.setattr(MB, "begin", begin)
    for unplaced in (True, False):
        with pytest.raises(Begun):
            MS._mixed_search(HUMAN, TWO_UP, TREAD, False, deep=True, name="unplaced" if unplaced else None,
                             unplaced=unplaced)  # fmt: skip
    (s1, f1), (s2, f2) = begun
    assert s1 == "unplaced" and f1[-1] == "unplaced" and s2 == "deep" and "unplaced" not in f2
    assert f1[:-1] == f2  # otherwise the deep retry's own flags


@pytest.mark.slow
def test_the_flight_refused_after_two_climbs_plans_by_the_unplaced_search_and_walks():
    """D151: the flight of both signs to -0.05 m with climbs to 0.10 m, seed 8 (50 stairs), refused on main at
    step 41 (0.064 -> 0.066 m, the climb -> descent after it without a clean transition from the states the
    transit retry reaches it from; the budget spent), plans by the searches plain, transit (two), unplaced
    under the default budget and walks clean (~17 s of CPU)."""
    from bipedlab.gaits import _mixed_budget as MB

    MS._mixed_plan.cache_clear()
    rises = MS.random_staircase(NAME, TREAD, 50, seed=8, sign=0, region=((-0.05, -0.01), (0.05, 0.10)))
    _walks_clean(rises)
    b = MB.LAST[0]
    assert [s["search"] for s in b.searches] == ["plain", "transit", "transit", "unplaced"]
    assert b.searches[-1]["refusal"] is None and b.spent <= b.limit
