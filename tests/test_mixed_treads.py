"""Seeded random staircases at the other tabulated treads (docs/decisions.md D143 (treadmix)).

``random_staircase`` draws a kind of staircase (descents, climbs, each uniform or a random walk; flights of
both signs; one walk of both signs) from its defaults only at a (model, tread) where that kind was measured
(``VERIFIED_DRAWS``): all ten 50-stair draws of seeds 0-9 planned (cold, under the planner's own retry
budget) and walked clean (``benchmarks/mixed_region.py --model M --tread T --sign=...``). Elsewhere it
raises, naming the tread and the treads where the kind is verified, unless the call gives the range. The
slow tests walk a sample of the verified draws at the new treads, each checked on the simulated trajectory
(computed torque, lambda = 150, the exact model, mu = 0.66) by test_stair_designs._check_walk: every impact
admissible (Chevallereau et al. 2004, eq. (20), (23) recomputed from the recorded impulse), the reaction
inside the cone, no contact event, every foot on its own tread, the swing foot never below the staircase.
"""

import numpy as np
import pytest

from bipedlab import models
from bipedlab.gaits import _mixed_budget as MB
from bipedlab.gaits import _mixed_deep, _mixed_pair
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from stair_checks import KINDS, walk_plan
from test_stair_designs import _check_walk

#: The (model, tread in mm) whose draws were verified before D143: every kind, by D73-D139 and D116.
OLD = {("tzafestas-small", 362), ("tzafestas-human", 533)}


#: Each kind D143 verified at a new tread: (model, tread in m, kind).
NEW = sorted((m, mm / 1000, k) for (m, mm), kinds in MS.VERIFIED_DRAWS.items() if (m, mm) not in OLD
             for k in kinds)  # fmt: skip


def _ranges(model, tread, kind):
    """The measured ranges [(lo, hi)] (m) of ``kind`` at (model, tread), one a sign it draws: its own keys,
    never the table's ends read as a default (a verified kind has its edges keyed)."""
    key = (model, int(round(tread * 1000)))
    if kind == "flights":
        return list(MS.MIXED_REGION[key])
    if kind == "walk of both signs":
        return [(MS.BOTH_SIGNS_DESCENT_DEEPEST[key], SD.tabulated(model, tread, -1)[-1]),
                (MS.BOTH_SIGNS_CLIMB_LOWEST[key], MS.BOTH_SIGNS_CLIMB_HIGHEST[key])]
    if kind == "descents":
        return [(MS.RANDOM_DESCENT_DEEPEST[key], SD.tabulated(model, tread, -1)[-1])]
    if kind == "descent walks":  # their own depth where keyed, else the uniform draws' (random_staircase)
        deepest = MS.RANDOM_WALK_DESCENT_DEEPEST.get(key, MS.RANDOM_DESCENT_DEEPEST[key])
        return [(deepest, SD.tabulated(model, tread, -1)[-1])]
    lowest = MS.RANDOM_CLIMB_LOWEST[key]
    if kind == "climb walks":
        lowest = MS.RANDOM_WALK_CLIMB_LOWEST.get(key, lowest)
    return [(lowest, MS.RANDOM_CLIMB_HIGHEST[key])]


def test_the_new_treads_verify_draws_each_with_its_edges_keyed_inside_the_table():
    """Each kind D143 verified at a new tread has its edges keyed (so a default is never the table's end
    read as verified by accident), inside the table; the flights are verified exactly where a region is
    keyed."""
    assert NEW, "D143 verified no kind at a new tread"
    for model, tread, kind in NEW:
        ranges = _ranges(model, tread, kind)
        signs = (-1, 1) if kind in ("flights", "walk of both signs") else (-1 if "descent" in kind else 1,)
        for (lo, hi), sign in zip(ranges, signs, strict=True):
            table = SD.tabulated(model, tread, sign)
            # lo == hi where the drawn part is one row (tzafestas-small's 0.30 m descents, -0.01 m)
            assert table[0] - 1e-12 <= lo <= hi <= table[-1] + 1e-12, (model, tread, kind, lo, hi, table)
    for key, kinds in MS.VERIFIED_DRAWS.items():
        assert ("flights" in kinds) == (key in MS.MIXED_REGION), key


@pytest.mark.parametrize("model, tread, kind", NEW)
def test_the_verified_draws_stay_inside_their_range_and_reach_its_ends(model, tread, kind):
    """Seeds 0-9, 50 stairs (the staircases measured): every rise inside the keyed ranges, and together they
    come within 2 mm of each end of each, so the measurement covered the whole range, not a part of it."""
    rises = np.concatenate([MS.random_staircase(model, tread, 50, seed=s, **KINDS[kind]) for s in range(10)])
    inside = np.zeros(rises.shape, bool)
    for lo, hi in _ranges(model, tread, kind):
        part = rises[(rises >= lo - 1e-12) & (rises <= hi + 1e-12)]
        inside |= (rises >= lo - 1e-12) & (rises <= hi + 1e-12)
        assert part.min() <= lo + 0.002 and part.max() >= hi - 0.002, (kind, lo, hi, part.min(), part.max())
    assert inside.all(), rises[~inside]


#: D147 (tiers): the (model, tread in mm) where the wide tier and the deep retry were keyed after D143, and
#: the deepest uniform descent that held at all ten there without them (D143: small 0.40 m -0.05 m, 9 of 10
#: at -0.055 m; human 0.60 m -0.09 m, 9 of 10 at -0.095 m), and with them (D147: each table's end).
TIERED = {("tzafestas-small", 400): (-0.05, -0.06), ("tzafestas-human", 600): (-0.09, -0.11)}


def test_the_descents_verified_past_the_plain_search_s_edge_have_their_tiers_keyed():
    """A tread whose default descents reach past what D143 verified with no retry (a refusal there then got
    none) keys the wide tier and the deep retry (and, for the small biped, the deep retry's splice), which
    D147's measurement ran under: the default is D147's edge, the uniform draws' and the small biped's walks'
    (the human's walks keep D143's -0.085 m, RANDOM_WALK_DESCENT_DEEPEST)."""
    for key, (plain, tiered) in TIERED.items():
        assert MS.RANDOM_DESCENT_DEEPEST[key] == tiered < plain, key
        assert key in MS.WIDE_TIER and key in _mixed_deep.DEEP_TIER, key
        assert (key in _mixed_pair.JOIN_TIER) == (key[0] == "tzafestas-small"), key
    assert MS.RANDOM_WALK_DESCENT_DEEPEST.get(("tzafestas-small", 400)) is None  # the walks follow, -0.06 m
    assert MS.RANDOM_WALK_DESCENT_DEEPEST[("tzafestas-human", 600)] == -0.085


def _unverified():
    """Every (model, tabulated tread, kind) with no verified default: the kinds D143 did not measure, and
    the kinds measured and not verified (tzafestas-small's 0.42 m flights of both signs)."""
    out = []
    for model in ("tzafestas-small", "tzafestas-human"):
        treads = sorted({k[2] for k in SD.STAIR_TABLE if k[0] == model})
        for mm in treads:
            for kind, kw in KINDS.items():
                signs = (kw["sign"],) if kw["sign"] else (-1, 1)
                if kind in MS.VERIFIED_DRAWS.get((model, mm), ()) or not all(
                        SD.tabulated(model, mm / 1000, s) for s in signs):
                    continue
                out.append((model, mm / 1000, kind))
    return out


UNVERIFIED = _unverified()


def test_every_tabulated_tread_s_unverified_draw_is_refused_naming_the_tread_and_the_verified_ones():
    """A default draw where the kind is not verified raises, naming the field (the tread), its value and the
    treads where that kind is verified; the old treads keep every kind."""
    assert ("tzafestas-small", 0.42, "flights") in UNVERIFIED
    assert ("tzafestas-human", 0.56, "flights") in UNVERIFIED
    assert not any((m, int(round(t * 1000))) in OLD for m, t, _ in UNVERIFIED)
    for model, tread, kind in UNVERIFIED:
        where = [f"{mm / 1000:g} m" for (m, mm), kinds in MS.VERIFIED_DRAWS.items()
                 if m == model and kind in kinds]  # fmt: skip
        with pytest.raises(ValueError, match=f"for {model} at tread {tread:g} m") as e:
            MS.random_staircase(model, tread, 5, seed=0, **KINDS[kind])
        assert all(w in str(e.value) for w in where) and "give " in str(e.value), str(e.value)


def test_an_unverified_tread_draws_from_a_range_its_caller_gives_as_it_drew_before():
    """Given its range, an unverified kind draws (the caller's claim): the same rises as the table's range
    gave by default before D143, e.g. tzafestas-small's 0.42 m climbs over 0.06 ... 0.08 m, the example of
    docs/planner.md, and a tread with no design (no row, no blend: 0.25 m) is refused as before; between two
    rows the caller's range draws since D154 (tests/test_mixed_tread_spans.py)."""
    up = MS.random_staircase("tzafestas-small", 0.42, 50, seed=0, sign=1, lowest=0.06, highest=0.08)
    assert up[:4] == (0.073, 0.065, 0.061, 0.06)  # seed 0's first stairs, refused at step 1 (D143)
    assert min(up) >= 0.06 and max(up) <= 0.08
    with pytest.raises(ValueError, match="give deepest, lowest and highest"):  # a part of the range: refused
        MS.random_staircase("tzafestas-small", 0.42, 50, seed=0, sign=0, flight=None, deepest=-0.03,
                            lowest=0.06)
    region = ((-0.03, -0.01), (0.06, 0.07))
    both = MS.random_staircase("tzafestas-small", 0.42, 20, seed=1, sign=0, region=region)
    assert all(-0.03 <= r <= -0.01 or 0.06 <= r <= 0.07 for r in both)
    with pytest.raises(ValueError, match="no stair design is tabulated"):  # no row, no blend (D154)
        MS.random_staircase("tzafestas-small", 0.25, 5, seed=0, sign=-1, deepest=-0.03)
    with pytest.raises(ValueError, match="random climbs are not verified for tzafestas-small at tread 0.4 m"):
        MS.random_staircase("tzafestas-small", 0.40, 5, seed=0, sign=1)  # D154: the 0.362-0.42 m blend
    with pytest.raises(ValueError, match="no region of both signs is measured for tzafestas-small at tread"):
        MS.random_staircase("tzafestas-small", 0.40, 5, seed=0, sign=0)  # flights: no climbs, no region


#: The slow sample: seeds walked of each kind D143 verified at a new tread (all ten were measured).
SAMPLE_SEEDS = (0, 5, 9)


@pytest.mark.slow
@pytest.mark.parametrize("seed", SAMPLE_SEEDS)
@pytest.mark.parametrize("model, tread, kind", NEW)
def test_the_verified_draws_at_the_other_treads_plan_and_walk(model, tread, kind, seed):
    """D143's measurement, sampled: the 50-stair draw planned under the planner's own retry budget, walked
    and checked on the trajectory."""
    biped = models.get(model)
    rises = MS.random_staircase(model, tread, 50, seed=seed, **KINDS[kind])
    plan = MS.mixed_staircase_gait(biped, rises, tread)
    m = _check_walk(walk_plan(biped, plan, rises, tread), rises, tread=tread, model=biped)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


#: D147: the seeds of each tiered tread's default descents that the plain search refuses and the deep retry
#: plans (new steps of the 7500): small 0.40 m to -0.06 m seeds 3, 6 (1832, 1440); human 0.60 m to -0.11 m
#: seeds 5, 9 (3627, 1751).
BY_THE_DEEP_RETRY = [("tzafestas-small", 0.40, 3), ("tzafestas-small", 0.40, 6), ("tzafestas-human", 0.60, 5),
                     ("tzafestas-human", 0.60, 9)]


@pytest.mark.slow
@pytest.mark.parametrize("model, tread, seed", BY_THE_DEEP_RETRY)
def test_the_tiered_treads_descents_to_the_table_s_end_plan_by_the_deep_retry_and_walk(model, tread, seed):
    """D147: a default draw (each table's end since D147) that the plain search refuses is planned by the
    deep retry keyed there and walks clean; without DEEP_TIER's key no retry ran (D143: small 0.40 m to
    -0.06 m 3 of 10, human 0.60 m to -0.11 m 2 of 10)."""
    biped = models.get(model)
    rises = MS.random_staircase(model, tread, 50, seed=seed, sign=-1)
    assert min(rises) < TIERED[(model, int(round(tread * 1000)))][0]  # past D143's edge without the tiers
    MS._mixed_plan.cache_clear()  # cold, as measured
    plan = MS.mixed_staircase_gait(biped, rises, tread)
    used = dict(MB.LAST[0].by)
    assert used.get("deep", 0) > 0 and MB.LAST[0].spent <= MB.LAST[0].limit, used
    m = _check_walk(walk_plan(biped, plan, rises, tread), rises, tread=tread, model=biped)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


#: D148's lists at tread 0.42 m: D143's refused repeated rises, and a change of 1 cm each way.
LISTS_042 = [(0.06,) * 4, (0.065,) * 4, (0.06, 0.07, 0.07, 0.07), (0.07, 0.06, 0.06, 0.06)]


@pytest.mark.parametrize("rises", LISTS_042)
def test_the_small_biped_s_climbs_at_0_42_m_plan_as_a_list_and_walk(rises):
    """D148 (tread42): at tread 0.42 m a repeated climb below 0.07 m and a change of 1 cm, passed as a list,
    plan (refused at step 1 before: the own periodic step's scuff at lift-off in the per-step check, every
    re-anchored climb slipping 58-64 ms in) and walk, checked on the trajectory."""
    biped = models.get("tzafestas-small")
    plan = MS.mixed_staircase_gait(biped, rises, 0.42)
    m = _check_walk(walk_plan(biped, plan, rises, 0.42), rises, tread=0.42, model=biped)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0
