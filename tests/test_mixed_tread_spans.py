"""Seeded random staircases at treads between the tabulated ones (docs/decisions.md D154 (treadspan)).

A tread strictly between two tabulated treads is designed by blending the two treads' rows (D72
(treadgrid), ``stair_designs.tread_range``). ``random_staircase`` draws a kind of staircase there from its
defaults only where ``VERIFIED_SPANS`` keys that kind for the pair of treads around it: at every sampled
tread of the span (``SPAN_TREADS``, at least two strictly inside it) all ten 50-stair draws of seeds 0-9
planned (cold, under the planner's own retry budget) and walked clean (``benchmarks/mixed_region.py --tread
T --sign=... [--span lo,hi]``). Elsewhere between two rows it raises, naming the tread, the field to give and
the spans where the kind is verified; a caller's own range draws (the caller's claim). The slow tests walk
a sample of the verified draws, each checked on the simulated trajectory (computed torque, lambda = 150, the
exact model, mu = 0.66) by test_stair_designs._check_walk: every impact admissible (Chevallereau et al.
2004, eq. (20), (23) recomputed from the recorded impulse), the reaction inside the cone, no contact event,
every foot on its own tread, the swing foot never below the staircase.
"""

import pytest

from bipedlab import models
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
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


#: The slow sample (D154): default draws at sampled treads, each planned by the plain search or by a retry
#: as measured (the comment's counts: benchmarks/mixed_region.py, seeds 0-9, all ten plan and walk).
WALKED = [
    ("tzafestas-small", 0.387, "descents", 0),  # plain, 198 steps
    ("tzafestas-small", 0.413, "descents", 8),  # clear of the hole, -0.05 ... -0.02 m (over -0.06 m: refused)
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
