"""Seeded random staircases at treads between the tabulated ones (docs/decisions.md D154 (treadspan)).

A tread strictly between two tabulated treads is designed by blending the two treads' rows (D72
(treadgrid), ``stair_designs.tread_range``). ``random_staircase`` draws a kind of staircase there from its
defaults only where ``VERIFIED_SPANS`` keys that kind for the pair of treads around it: at every sampled
tread of the span (``SPAN_TREADS``, at least two strictly inside it) all ten 50-stair draws of seeds 0-9
planned (cold, under the planner's own retry budget) and walked clean (``benchmarks/mixed_region.py --tread
T --sign=... [--span lo,hi]``). Elsewhere between two rows it raises, naming the tread, the field to give and
the spans where the kind is verified; a caller's own range draws (the caller's claim). Since D157
(spantiers) the wide tier, the deep retry and its splice are keyed over some spans too (``tier_keyed``: a
(model, lower, upper tread mm) entry of ``WIDE_TIER``, ``_mixed_deep.DEEP_TIER``, ``_mixed_pair.JOIN_TIER``
keys every tread strictly inside), measured at the span's sampled treads. The slow tests walk
a sample of the verified draws, each checked on the simulated trajectory (computed torque, lambda = 150, the
exact model, mu = 0.66) by test_stair_designs._check_walk: every impact admissible (Chevallereau et al.
2004, eq. (20), (23) recomputed from the recorded impulse), the reaction inside the cone, no contact event,
every foot on its own tread, the swing foot never below the staircase.
"""

import pytest

from bipedlab import models
from bipedlab.gaits import _mixed_budget as MB
from bipedlab.gaits import _mixed_deep, _mixed_pair
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.planning import PlanRefused
from stair_checks import KINDS, walk_plan
from test_stair_designs import _check_walk

#: Each verified (model, lower tread mm, upper tread mm, kind, sampled tread in m).
SAMPLED = sorted((m, lo, hi, kind, t) for (m, lo, hi), kinds in MS.VERIFIED_SPANS.items() for kind in kinds
                 for t in MS.SPAN_TREADS[(m, lo, hi)])  # fmt: skip


def _parts(kind, drawn):
    """The (lo, hi) ranges (m) of a span's entry, one a sign the kind draws."""
    return [drawn] if KINDS[kind]["sign"] else list(drawn)


def test_every_span_is_sampled_strictly_inside_and_draws_inside_the_blend_s_range():
    """Each span is between two tabulated treads of its biped, sampled at two treads or more strictly inside
    it, and each kind's range lies inside the blend's range there (``tread_range``), each sign's."""
    assert SAMPLED, "D154 verified no span"
    for (m, lo, hi), kinds in MS.VERIFIED_SPANS.items():
        treads = MS.SPAN_TREADS[(m, lo, hi)]
        assert len(treads) >= 2 and all(lo / 1000 < t < hi / 1000 for t in treads), (m, lo, hi, treads)
        for kind, drawn in kinds.items():
            signs = (KINDS[kind]["sign"],) if KINDS[kind]["sign"] else (-1, 1)
            for t in treads:
                for s, (a, b) in zip(signs, _parts(kind, drawn), strict=True):
                    assert SD.tread_neighbours(m, t, s) == (lo / 1000, hi / 1000), (m, t, s)
                    low, high = SD.tread_range(m, t, s)[:2]
                    assert low - 1e-9 <= a <= b <= high + 1e-9, (m, t, kind, (a, b), (low, high))


@pytest.mark.parametrize("model, lo, hi, kind, tread", SAMPLED)
def test_a_default_draw_at_a_sampled_tread_lies_in_the_span_s_range(model, lo, hi, kind, tread):
    """The default 50-stair draw (seed 4) at a sampled tread is inside the keyed range, and a uniform draw's
    (of one sign, or each flight's first stair) reaches within 6 mm of each end: the range measured."""
    drawn = MS.VERIFIED_SPANS[(model, lo, hi)][kind]
    rises = MS.random_staircase(model, tread, 50, seed=4, **KINDS[kind])
    assert len(rises) == 50
    parts = _parts(kind, drawn)
    assert all(any(a - 1e-9 <= r <= b + 1e-9 for a, b in parts) for r in rises), (rises, parts)
    if "step" not in KINDS[kind] and KINDS[kind].get("flight", 4) is not None:  # a 1 cm walk wanders
        for a, b in parts:
            mine = [r for r in rises if a - 1e-9 <= r <= b + 1e-9]
            assert mine and min(mine) <= a + 0.006 and max(mine) >= b - 0.006, (a, b, mine)


def _unverified_between():
    """Every (model, tread, kind) at the midpoint of two neighbouring tabulated treads where the kind is
    designed (both signs' for a kind of both) and no span keys it."""
    out = []
    for model in ("tzafestas-small", "tzafestas-human"):
        treads = sorted({k[2] for k in SD.STAIR_TABLE if k[0] == model})
        for a, b in zip(treads, treads[1:], strict=False):
            t = round((a + b) / 2000, 4)
            for kind, kw in KINDS.items():
                signs = (kw["sign"],) if kw["sign"] else (-1, 1)
                if any(SD.tread_range(model, t, s) is None for s in signs) or MS._span(model, t, kind):
                    continue
                out.append((model, t, kind))
    return out


UNVERIFIED = _unverified_between()


def test_an_unverified_draw_between_two_rows_is_refused_naming_the_field_and_the_spans():
    """A default draw between two rows where no span verifies the kind raises, naming the tread, the field
    to give and the spans where the kind is verified (the words list them; "none" where there is none)."""
    assert UNVERIFIED
    for model, tread, kind in UNVERIFIED:
        spans = [f"{lo / 1000:g}-{hi / 1000:g} m" for (m, lo, hi), kinds in MS.VERIFIED_SPANS.items()
                 if m == model and kind in kinds] or ["none"]  # fmt: skip
        field = MS._RANGE_ARGUMENTS[kind][0]
        with pytest.raises(ValueError, match=f"for {model} at tread {tread:g} m") as e:
            MS.random_staircase(model, tread, 5, seed=0, **KINDS[kind])
        words = str(e.value)
        if kind == "flights":
            assert "no region of both signs is measured" in words and "give region" in words, words
        else:
            assert f"give {field}" in words and all(s in words for s in spans), words


def test_between_two_rows_a_caller_s_range_draws_and_no_design_is_refused_as_before():
    """Given its range, a draw between two rows is the caller's (inside the blend's range too, going down
    above both neighbours' ``DESCENT_GAPS`` and below a ``TREAD_HOLES`` band at its top); a tread with no
    design of the sign (no row, no blend) is refused with the table's words."""
    rises = MS.random_staircase("tzafestas-small", 0.41, 30, seed=2, sign=-1, deepest=-0.03)
    assert all(-0.03 <= r <= -0.02 for r in rises) and min(rises) <= -0.025  # below the hole (review12)
    climbs = MS.random_staircase("tzafestas-human", 0.54, 30, seed=2, sign=1, lowest=0.06, highest=0.07)
    assert all(0.06 <= r <= 0.07 for r in climbs)
    gapped = MS.random_staircase("tzafestas-human", 0.48, 10, seed=2, sign=-1, deepest=-0.04)
    assert set(gapped) == {-0.01}  # above 0.47 m's gap (-0.02 ... -0.01 m): its rises are refused
    with pytest.raises(ValueError, match="no stair design is tabulated for tzafestas-small at tread 0.25 m"):
        MS.random_staircase("tzafestas-small", 0.25, 5, seed=0, sign=-1, deepest=-0.03)
    with pytest.raises(ValueError, match="no stair design is tabulated for tzafestas-human at tread 0.58 m "
                                         "going up"):  # fmt: skip
        MS.random_staircase("tzafestas-human", 0.58, 5, seed=0, sign=1, lowest=0.05, highest=0.06)


def test_a_span_s_tread_where_a_hole_meets_its_range_draws_no_default():
    """tzafestas-small's descents between 0.362 and 0.40 m are verified at 0.375 and 0.387 m over -0.03 ...
    -0.01 m; at 0.395-0.40 m the rises strictly between -0.02 and -0.01 m are refused (``TREAD_HOLES``, the
    nose passed under 5 mm clear), so there the default would draw rises the planner refuses: it raises,
    naming the field; the caller's own range still draws, below the band."""
    assert MS._span("tzafestas-small", 0.387, "descents") is not None
    assert MS._span("tzafestas-small", 0.397, "descents") is None
    words = (r"random descents are not verified for tzafestas-small at tread 0\.397 m.*; at tread 0\.397 m a "
             r"TREAD_HOLES band meets the 0\.362-0\.4 m span's range \(-0\.03, -0\.01\).*give deepest")
    with pytest.raises(ValueError, match=words):
        MS.random_staircase("tzafestas-small", 0.397, 5, seed=0, sign=-1)
    rises = MS.random_staircase("tzafestas-small", 0.397, 20, seed=0, sign=-1, deepest=-0.03)
    assert all(-0.03 <= r <= -0.02 for r in rises)  # drawn below the band (review12)


#: The tier sets :func:`~bipedlab.gaits.mixed_staircase.tier_keyed` reads (D157), and whether the small
#: biped's alone hold the span (the deep retry's splice, JOIN_TIER, is the small biped's only).
TIER_SETS = {"wide": (MS.WIDE_TIER, False), "deep": (_mixed_deep.DEEP_TIER, False),
             "join": (_mixed_pair.JOIN_TIER, True)}
#: Each span the tiers are keyed over (D157), from WIDE_TIER's entries of three.
TIER_SPANS = sorted(k for k in MS.WIDE_TIER if len(k) == 3)


def test_the_tier_lookup_keys_a_tabulated_tread_and_the_treads_strictly_inside_a_span_alone():
    """``tier_keyed``: a (model, tread mm) entry keys that tread (a millimetre's rounding), a (model, lower,
    upper mm) entry every tread strictly inside, neither its ends (keyed only by their own entries) nor
    another biped; a variant of the model (``~``) is its base model's."""
    keys = {("tzafestas-human", 100, 200), ("tzafestas-human", 300)}
    inside = (0.1006, 0.15, 0.199, 0.1994)
    outside = (0.1004, 0.1, 0.2, 0.1996, 0.2004, 0.25, 0.299, 0.301, 0.05)
    assert all(MS.tier_keyed(keys, "tzafestas-human", t) for t in (*inside, 0.3, 0.3004))
    assert not any(MS.tier_keyed(keys, "tzafestas-human", t) for t in outside)
    assert MS.tier_keyed(keys, "tzafestas-human~heavy", 0.15)
    assert not MS.tier_keyed(keys, "tzafestas-small", 0.15)
    assert not MS.tier_keyed(set(), "tzafestas-human", 0.3)


@pytest.mark.parametrize("tread", [0.0, -0.4, float("nan"), float("inf"), "wide", None])
def test_the_tier_lookup_refuses_a_bad_tread_naming_it(tread):
    """A tread that is not a positive finite number is refused at the lookup, the field and value named."""
    with pytest.raises(ValueError, match=r"tread must be a positive (finite )?number, got"):
        MS.tier_keyed(MS.WIDE_TIER, "tzafestas-human", tread)


def test_the_tiers_keyed_over_a_span_key_its_sampled_treads_and_not_its_ends_nor_unkeyed_spans():
    """Each span keyed (D157) is between two neighbouring tabulated treads with descents, keyed in the wide
    tier and the deep retry alike (the splice for the small biped), and keys its sampled treads, the treads
    its descents were measured at; its ends are keyed only where they have their own entries (tzafestas-human
    0.56 m has none unless another measurement keys it), and a span between two keyed ends that no entry
    names (tzafestas-small 0.362-0.40 m) is not keyed, nor the human's 0.50-0.533 m."""
    assert TIER_SPANS, "D157 keyed no span"
    for name, (keys, small_only) in TIER_SETS.items():
        spans = sorted(k for k in keys if len(k) == 3)
        want = [k for k in TIER_SPANS if not small_only or k[0] == "tzafestas-small"]
        assert spans == want, (name, spans, want)
        for m, lo, hi in spans:
            treads = MS.SPAN_TREADS[(m, lo, hi)]
            for t in treads:
                assert SD.tread_neighbours(m, t, -1) == (lo / 1000, hi / 1000), (m, t)
                assert not SD.tabulated(m, t, -1) and MS.tier_keyed(keys, m, t), (name, m, t)
            for end in (lo, hi):
                assert MS.tier_keyed(keys, m, end / 1000) == ((m, end) in keys), (name, m, end)
        assert MS.tier_keyed(keys, "tzafestas-small", 0.362) and MS.tier_keyed(keys, "tzafestas-small", 0.40)
        for m, t in (("tzafestas-small", 0.375), ("tzafestas-small", 0.387), ("tzafestas-human", 0.511)):
            assert not MS.tier_keyed(keys, m, t), (name, m, t)


def test_the_tiers_shapes_between_two_rows_are_the_blend_s_rows():
    """``tier_rises``: at a tabulated tread the table's descents (the tiers' shapes as before D157); at a
    keyed span's sampled tread the rises both neighbouring treads tabulate inside the blend's range, each
    designed there (the two rows blended), so the deep tier's local draws have their centres."""
    assert MS.tier_rises("tzafestas-human", 0.533) == SD.tabulated("tzafestas-human", 0.533, -1)
    assert MS.tier_rises("tzafestas-small", 0.40) == SD.tabulated("tzafestas-small", 0.40, -1)
    for m, lo, hi in TIER_SPANS:
        for t in MS.SPAN_TREADS[(m, lo, hi)]:
            rises = MS.tier_rises(m, t)
            low, high = SD.tread_range(m, t, -1)[:2]
            both = set(SD.tabulated(m, lo / 1000, -1)) & set(SD.tabulated(m, hi / 1000, -1))
            assert rises == sorted(r for r in both if low - 1e-9 <= r <= high + 1e-9) and len(rises) >= 5
            for r in rises:
                assert SD.stair_design(m, r, t, branches=False), (m, t, r)
            assert _mixed_deep._rows(m, t).shape == (len(rises), len(_mixed_deep.DEEP_NAMES))


def _neighbour_default(m, mm, kind):
    """The deepest default descent (m) of ``kind`` at the tabulated tread ``mm`` (its verified draws)."""
    walk = MS.RANDOM_WALK_DESCENT_DEEPEST.get((m, mm)) if kind == "descent walks" else None
    return MS._drawn_range(m, mm / 1000, -1, walk)[0]


def test_a_span_s_descents_are_no_deeper_than_either_neighbour_s_verified_default():
    """Every span's default descents (uniform and 1 cm walks) reach no deeper than the shallower of its two
    neighbouring treads' verified defaults (D154's rule; D157 widened three spans to exactly that edge)."""
    for (m, lo, hi), kinds in MS.VERIFIED_SPANS.items():
        for kind in ("descents", "descent walks"):
            if kind in kinds:
                edge = max(_neighbour_default(m, mm, kind) for mm in (lo, hi))
                assert kinds[kind][0] >= edge - 1e-9, (m, lo, hi, kind, kinds[kind], edge)
    assert MS.VERIFIED_SPANS[("tzafestas-human", 533, 560)]["descents"][0] == -0.08 == _neighbour_default(
        "tzafestas-human", 533, "descents")
    assert MS.VERIFIED_SPANS[("tzafestas-human", 560, 600)]["descents"][0] == -0.09 == _neighbour_default(
        "tzafestas-human", 560, "descents")
    assert MS.VERIFIED_SPANS[("tzafestas-small", 400, 420)]["descents"] == (-0.06, -0.02)


#: The slow sample (D154): default draws at sampled treads, each planned by the plain search or by a retry
#: as measured (the comment's counts: benchmarks/mixed_region.py, seeds 0-9, all ten plan and walk).
WALKED = [
    ("tzafestas-small", 0.387, "descents", 0),  # plain, 198 steps
    ("tzafestas-small", 0.413, "descents", 8),  # clear of the hole, -0.06 ... -0.02 m since D157: plain, 219
    ("tzafestas-human", 0.522, "climbs", 1),  # by the paced climbs' retry
]


@pytest.mark.slow
@pytest.mark.parametrize("model, tread, kind, seed", WALKED)
def test_a_verified_draw_between_two_rows_plans_and_walks(model, tread, kind, seed):
    """D154's measurement, sampled: the default 50-stair draw at a tread between two rows planned cold under
    the planner's own retry budget, walked and checked on the trajectory."""
    biped = models.get(model)
    rises = MS.random_staircase(model, tread, 50, seed=seed, **KINDS[kind])
    MS._mixed_plan.cache_clear()  # cold, as measured
    plan = MS.mixed_staircase_gait(biped, rises, tread)
    m = _check_walk(walk_plan(biped, plan, rises, tread), rises, tread=tread, model=biped)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


def test_a_caller_s_range_between_rows_is_checked_at_the_boundary():
    """review12: a walk of both signs given one end of its range takes the span's other ends (not the
    blend's deeper ones); a caller's range left empty by the designed one, or with a ``TREAD_HOLES`` band
    inside it, is refused naming the arguments and values, not deep inside numpy."""
    walk = MS.random_staircase("tzafestas-human", 0.54, 2000, sign=0, flight=None, step=0.02, lowest=0.06,
                               seed=3)
    assert min(walk) >= -0.06 and max(walk) <= 0.12 and min(r for r in walk if r > 0) >= 0.06
    with pytest.raises(ValueError, match=r"lowest=0\.01, highest=0\.03: no climbs are left to draw for "
                                         r"tzafestas-human at tread 0\.54 m \(the designed climbs there span "
                                         r"0\.05 \.\.\. 0\.12 m"):  # fmt: skip
        MS.random_staircase("tzafestas-human", 0.54, 5, sign=1, lowest=0.01, highest=0.03)
    with pytest.raises(ValueError, match=r"deepest=-0\.005: no descents are left to draw"):
        MS.random_staircase("tzafestas-human", 0.533, 5, sign=-1, deepest=-0.005)
    with pytest.raises(ValueError, match=r"lowest=0\.11, highest=0\.12: the climbs drawn over 0\.11 \.\.\. "
                                         r"0\.12 m at tread 0\.32 m meet the rises strictly between "
                                         r"0\.117 and 0\.125 m"):  # fmt: skip
        MS.random_staircase("tzafestas-small", 0.32, 20, seed=0, sign=1, lowest=0.11, highest=0.12)
    with pytest.raises(ValueError, match=r"tread 0\.305 m going up; no climb is designed at tread 0\.305 m: "
                                         r"between treads 0\.3 and 0\.35 m the blend walks from 0\.308 m"):
        MS.random_staircase("tzafestas-small", 0.305, 5, seed=0, sign=1, lowest=0.11, highest=0.12)


#: D157 (spantiers): default draws newly verified over a span with the tiers keyed there, each refused by the
#: plain search without the span's keys (D154: the jump up out of a deep stair, no retry) and planned with
#: them by the plain search (the wide tier's candidates): tzafestas-human 0.542 m to -0.08 m seed 5 (refused
#: at step 9, -0.077 -> -0.01 m; with them 211 steps), tzafestas-small 0.407 m over -0.06 ... -0.02 m seed 3
#: (refused at step 1, a scuff out of -0.057 m; with them 784 steps).
NEWLY_TIERED = [("tzafestas-human", 0.542, 5, 9), ("tzafestas-small", 0.407, 3, 1)]


@pytest.mark.slow
@pytest.mark.parametrize("model, tread, seed, step", NEWLY_TIERED)
def test_a_draw_past_the_untiered_edge_plans_with_the_span_s_tiers_and_walks(model, tread, seed, step,
                                                                             monkeypatch):
    """D157: the default 50-stair descents at a span's sampled tread, past D154's edge without the tiers,
    refused by the plain search (naming the step, no retry run) with the span's entries taken out of the
    tier sets, planned cold with them and walked clean, checked on the trajectory."""
    biped = models.get(model)
    rises = MS.random_staircase(model, tread, 50, seed=seed, sign=-1)
    key = MS._span(model, tread, "descents")[0]
    assert key in MS.WIDE_TIER and key in _mixed_deep.DEEP_TIER
    with monkeypatch.context() as mp:
        for owner, name in ((MS, "WIDE_TIER"), (_mixed_deep, "DEEP_TIER"), (_mixed_pair, "JOIN_TIER")):
            mp.setattr(owner, name, getattr(owner, name) - {key})
        assert not MS.tier_keyed(MS.WIDE_TIER, model, tread)
        MS._mixed_plan.cache_clear()
        with pytest.raises(PlanRefused, match=f"step {step} "):
            MS.mixed_staircase_gait(biped, rises, tread)
        assert MB.LAST[0].spent == 0, dict(MB.LAST[0].by)  # no retry ran
    MS._mixed_plan.cache_clear()  # cold, as measured
    plan = MS.mixed_staircase_gait(biped, rises, tread)
    m = _check_walk(walk_plan(biped, plan, rises, tread), rises, tread=tread, model=biped)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0
