"""The crouched family of descent designs over the whole range (docs/decisions.md D170 (crouchwalk)):
``stair_designs.CROUCHED_FAMILY`` / ``crouched_design``, opt-in for the mixed planner
(``mixed_staircase_gait(..., family="crouched")``) and its random descents (``random_staircase(...,
family="crouched")``, :data:`~bipedlab.gaits.mixed_staircase.CROUCHED_DESCENT_DEEPEST`).

Every walk is checked on the simulated trajectory (computed torque, lambda = 150, exact model, mu = 0.66) by
test_stair_designs._check_walk: each impact admissible (Chevallereau eq. (20), (23) recomputed from the
recorded impulse), the reaction inside the cone, no contact event, every foot on its own tread, the swing
foot never below the staircase.
"""

import numpy as np
import pytest

from bipedlab.gaits import _mixed_budget as B
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from stair_checks import walk_plan
from test_stair_designs import SMALL, TREAD, _check_walk

NAME = "tzafestas-small"
KEY = (NAME, 362)


def _planned(rises, family="crouched"):
    MS._mixed_plan.cache_clear()
    return MS.mixed_staircase_gait(SMALL, rises, TREAD, family=family)


def test_the_family_s_rows_are_its_designs_and_it_interpolates_between_them():
    rows = SD.CROUCHED_FAMILY[KEY]
    assert SD.crouched_rises(NAME, TREAD) == sorted(rows)
    assert min(rows) == pytest.approx(-0.08) and max(rows) == pytest.approx(-0.01)
    for h, (row, _) in rows.items():
        assert SD.crouched_design(NAME, h, TREAD) == SD._options(row, h)
    # D92's rows are the family's deepest ones, the -0.06 and -0.065 m rows the -0.07 m one along the band
    for h in (-0.07, -0.075, -0.08):
        assert rows[h] == SD.DEEP_DESCENTS[KEY][h]
    deep = np.asarray(SD.DEEP_DESCENTS[KEY][-0.07][0])
    k = SD.DESCENT_SEARCHED.index("stance_knee")
    for h in (-0.06, -0.065):
        x = np.asarray(rows[h][0])
        assert np.delete(x, k) == pytest.approx(np.delete(deep, k))
        assert x[k] == pytest.approx(deep[k] + 8.0 * (-0.07 - h), abs=1e-4)
    mid = SD.crouched_design(NAME, -0.0225, TREAD)
    lo, hi = SD.crouched_design(NAME, -0.03, TREAD), SD.crouched_design(NAME, -0.02, TREAD)
    for name in mid:
        assert mid[name] == pytest.approx(0.75 * hi[name] + 0.25 * lo[name])


@pytest.mark.parametrize("rise, words", [(-0.005, "outside the crouched family"),
                                         (-0.085, "-0.08 to -0.01 m"), (0.05, "outside")])
def test_a_rise_outside_the_family_is_refused_naming_its_range(rise, words):
    with pytest.raises(ValueError, match=words):
        SD.crouched_design(NAME, rise, TREAD)


@pytest.mark.parametrize("name, tread", [("tzafestas-human", 0.50), (NAME, 0.40), (NAME, 0.3621)])
def test_a_model_or_tread_without_the_family_is_refused_naming_where_it_is(name, tread):
    """The family is keyed at two (model, tread)s: the small biped's 0.362 m (D170), the human's 0.533 m
    (D174)."""
    words = r"no designs for .* \(it has: tzafestas-small at 0.362 m, tzafestas-human at 0.533 m\)"
    with pytest.raises(ValueError, match=words):
        SD.crouched_design(name, -0.03, tread)


@pytest.mark.parametrize("rise", [-0.01, -0.0225, -0.0325, -0.05, -0.0575, -0.08])
def test_the_family_walks_a_uniform_flight_from_its_crouched_start(rise):
    """Each rise a row or between two rows (D170 measured every 1.25 mm): 20 stairs clean on the
    trajectory."""
    o = SD.crouched_design(NAME, rise, TREAD)
    r = SD.simulate_design(SMALL, rise, TREAD, o, steps=20)
    _check_walk(r, (rise,) * 20)


def test_the_family_s_cycles_are_slower_than_the_table_s_deep_rows():
    """D170's reason to walk the whole staircase in it: from -0.045 m down its periodic steps' new stance legs
    turn slower than the table's rows' at each of the table's rises (D168: 6.89-7.07 rad/s at -0.055 ...
    -0.07 m)."""
    for h in (-0.05, -0.06, -0.07):
        own = MS._design_cycle(SMALL, h, TREAD, SD.crouched_design(NAME, h, TREAD))
        table = MS._design_cycle(SMALL, h, TREAD, SD.stair_design(NAME, h, TREAD, bands=False))
        assert float(own.dtheta_plus[0]) < float(table.dtheta_plus[0]) - 0.3


@pytest.mark.parametrize("family, words", [("upright", "family must be None"), ("crouched ", "family must")])
def test_an_unknown_family_is_refused_naming_it(family, words):
    with pytest.raises(ValueError, match=words):
        MS.mixed_staircase_gait(SMALL, (-0.03, -0.04), TREAD, family=family)


def test_the_family_refuses_a_shallow_descent_another_tread_and_a_climb_the_table_lacks_naming_each():
    with pytest.raises(ValueError, match=r"stair_height\[1\] = -0.005: rise -0.005 m is outside the "
                                         r"crouched"):
        MS.mixed_staircase_gait(SMALL, (-0.03, -0.005), TREAD, family="crouched")
    with pytest.raises(ValueError, match="no designs for tzafestas-small at tread 0.4 m"):
        MS.mixed_staircase_gait(SMALL, (-0.03, -0.04), 0.40, family="crouched")
    with pytest.raises(ValueError, match=r"stair_height\[1\] = 0.3: "):  # the table's climbs end below it
        MS.mixed_staircase_gait(SMALL, (-0.03, 0.3), TREAD, family="crouched")


def test_a_staircase_of_both_signs_plans_in_the_family_its_climbs_the_table_s_and_walks():
    """D175 (smallmixcrouch): a plan of the family takes its descents from the family and its climbs from the
    table (D170 refused climbs); the planner's design lookup gives each, and the plan walks clean."""
    rises = (-0.02, -0.03, 0.06, 0.06, -0.03)
    token = MS._FAMILY.set("crouched")
    try:
        assert MS._design(NAME, 0.06, TREAD, bands=False) == MS.stair_design(NAME, 0.06, TREAD, bands=False)
        assert MS._design(NAME, -0.045, TREAD) == SD.crouched_design(NAME, -0.045, TREAD)
    finally:
        MS._FAMILY.reset(token)
    _check_walk(walk_plan(SMALL, _planned(rises), rises, TREAD), rises)


def test_a_crouched_plan_is_its_own_and_the_table_s_plan_is_unchanged():
    """The plan cache and the budget's record are keyed by the family: the table's plan of the same rises is
    the one planned without the argument (bit for bit), and the crouched plan differs from it."""
    rises = (-0.03, -0.04, -0.035, -0.05, -0.045)
    table = _planned(rises, None)
    MS._mixed_plan.cache_clear()
    plain = MS.mixed_staircase_gait(SMALL, rises, TREAD)
    crouched = MS.mixed_staircase_gait(SMALL, rises, TREAD, family="crouched")
    again = MS.mixed_staircase_gait(SMALL, rises, TREAD)  # from the cache: the table's, not the crouched one
    for a, b in ((table, plain), (table, again)):
        assert np.array_equal(a.theta0, b.theta0)
        for ta, tb in zip(a.reference.tables, b.reference.tables, strict=True):
            assert np.array_equal(ta.coefficients, tb.coefficients)
    assert not np.array_equal(table.theta0, crouched.theta0)  # the crouched start
    _check_walk(walk_plan(SMALL, crouched, rises, TREAD), rises)


def test_the_plan_cache_s_crouched_entry_is_the_family_s_search_whoever_fills_it():
    """review18: ``_mixed_plan``'s family was its cache key only (the search read the context variable that
    ``mixed_staircase_gait`` set), so a direct call with ``"crouched"`` searched the table's plan, kept it
    under the crouched key, and ``mixed_staircase_gait(..., family="crouched")`` then served it."""
    rises = (-0.03, -0.04, -0.035, -0.05, -0.045)
    MS._mixed_plan.cache_clear()
    direct = MS._mixed_plan(SMALL, rises, TREAD, "crouched")
    table = MS._mixed_plan(SMALL, rises, TREAD)
    assert not np.array_equal(direct.theta0, table.theta0)  # the crouched start, not the table's
    assert MS.mixed_staircase_gait(SMALL, rises, TREAD, family="crouched") is direct
    assert MS.mixed_staircase_gait(SMALL, rises, TREAD) is table
    assert MS._FAMILY.get() is None  # set for the search only


def test_the_budget_s_record_of_one_family_refuses_no_plan_of_the_other():
    """D97's record of what a plan's retries spent (``_mixed_budget.found`` / ``needed``) is keyed by the
    family (D170): a plan of one family that needed more than a budget refuses that budget for its own family
    only; the other family's plan of the same rises is searched (here by the plain search alone)."""
    rises = (-0.03, -0.04, -0.035, -0.05, -0.045)
    spent = B.Budget(None)
    spent.searches, spent.spent, spent.first = [{"search": "plain"}], 100, "the plain search's refusal"
    try:
        for mine, other in ((None, "crouched"), ("crouched", None)):
            MS._mixed_plan.cache_clear()
            B._NEEDED.clear()
            B.found(SMALL, rises, TREAD, spent, mine)
            with pytest.raises(ValueError, match="budget of 0 simulated steps"):
                MS.mixed_staircase_gait(SMALL, rises, TREAD, retry_budget=0, family=mine)
            MS.mixed_staircase_gait(SMALL, rises, TREAD, retry_budget=0, family=other)  # no retry needed
    finally:
        B._NEEDED.clear()


def test_a_crouched_plan_s_refusal_names_the_family_and_a_table_plan_s_does_not():
    """Seed 0 to -0.08 m: its plain search is refused (at step 2, D170); with no retry budget the refusal is
    the plain search's, naming the family's range beside the table's."""
    rises = MS.random_staircase(NAME, TREAD, 50, seed=0, family="crouched")
    MS._mixed_plan.cache_clear()
    with pytest.raises(ValueError, match=r"planned in the crouched family \(family='crouched': descents "
                                         r"-0.01 to -0.08 m, random descents verified to -0.08 m, D170\)"):
        MS.mixed_staircase_gait(SMALL, rises, TREAD, retry_budget=0, family="crouched")
    assert MS._FAMILY.get() is None  # the refused search's family reset (review18)
    with pytest.raises(ValueError) as table:
        MS.mixed_staircase_gait(SMALL, rises, TREAD, retry_budget=0)  # below the table: refused unplanned
    assert "crouched family" not in str(table.value)


def test_random_descents_of_the_family_are_the_table_s_rises_and_its_arguments_are_checked():
    for seed in (0, 7):
        assert MS.random_staircase(NAME, TREAD, 50, seed=seed, deepest=-0.06) == MS.random_staircase(
            NAME, TREAD, 50, seed=seed, deepest=-0.06, family="crouched")
    rises = MS.random_staircase(NAME, TREAD, 200, seed=3, family="crouched")
    assert min(rises) >= MS.CROUCHED_DESCENT_DEEPEST[KEY] and max(rises) <= -0.01
    assert min(rises) < MS.CROUCHED_DESCENT_DEEPEST[KEY] + 0.002  # drawn down to it
    for kw, words in (({"sign": 1}, r"draws descents \(sign=-1\) or flights of both signs"),
                      ({"sign": 0, "flight": None}, r"got sign=0, flight=None"),
                      ({"sign": 0}, "flights of both signs are not verified in the crouched family"),
                      ({"region": ((-0.05, -0.01), (0.05, 0.1))}, "region does not apply to descents"),
                      ({"lowest": 0.02}, "lowest does not apply to descents"),
                      ({"sign": 0, "highest": 0.1}, "highest does not apply to flights"),
                      ({"sign": 0, "deepest": -0.06, "region": ((-0.06, -0.01), (0.04, 0.11))},
                       "flights take region, not deepest"),
                      ({"sign": 0, "region": ((-0.085, -0.01), (0.04, 0.11))},
                       r"region's descents -0.085 ... -0.01 m reach past the crouched family"),
                      ({"sign": 0, "region": ((-0.06, -0.005), (0.04, 0.11))}, "reach past the crouched"),
                      ({"sign": 0, "region": ((-0.06, -0.01), (0.04, 0.30))},
                       r"region.s climbs 0.04 ... 0.3 m reach past"),
                      ({"deepest": -0.09}, r"deepest=-0.09 is outside the crouched family"),
                      ({"family": "table"}, "family must be None")):
        with pytest.raises(ValueError, match=words):
            MS.random_staircase(NAME, TREAD, 10, **{"family": "crouched", **kw})
    with pytest.raises(ValueError, match="no designs for tzafestas-human at tread 0.5 m"):
        MS.random_staircase("tzafestas-human", 0.5, 10, family="crouched")


def test_a_random_descent_the_table_refuses_at_6_cm_plans_in_the_family_and_walks():
    """Seed 7 to -0.06 m: the table's designs refuse it (D137: step 25 after two deep stairs, from 7-8 rad/s,
    30 000 new steps too); the crouched family plans it with the plain search alone (D170)."""
    rises = MS.random_staircase(NAME, TREAD, 50, seed=7, deepest=-0.06, family="crouched")
    _check_walk(walk_plan(SMALL, _planned(rises), rises, TREAD), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [5, 2, 0])
def test_random_descents_the_table_refuses_at_6_cm_plan_in_the_family_and_walk(seed):
    """D170: three more of the four seeds the table's designs refuse at -0.06 m (D137, D168), 50 stairs."""
    rises = MS.random_staircase(NAME, TREAD, 50, seed=seed, deepest=-0.06, family="crouched")
    _check_walk(walk_plan(SMALL, _planned(rises), rises, TREAD), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [4, 8, 9])
def test_random_descents_of_the_family_to_its_verified_depth_walk(seed):
    """Drawn to :data:`CROUCHED_DESCENT_DEEPEST` (its default): three of the ten seeds D170 verified there,
    each a plan of the deep retry."""
    rises = MS.random_staircase(NAME, TREAD, 50, seed=seed, family="crouched")
    _check_walk(walk_plan(SMALL, _planned(rises), rises, TREAD), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [4, 9])
def test_random_descents_of_the_family_to_7_cm_walk(seed):
    """D170's -0.07 m row (10 of 10; 6 plain, seeds 0, 4, 8, 9 the deep retry) had no test (review18): two of
    its deep-retry plans (seed 4 its most, 2598 new steps), 50 stairs, walked clean on the trajectory."""
    rises = MS.random_staircase(NAME, TREAD, 50, seed=seed, deepest=-0.07, family="crouched")
    assert min(rises) < -0.064  # drawn past the table's verified -0.055 m
    _check_walk(walk_plan(SMALL, _planned(rises), rises, TREAD), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed, deepest", [(1, -0.06), (0, -0.07), (1, -0.07)])
def test_hundred_stair_random_descents_of_the_family_walk(seed, deepest):
    """D170's 100-stair rows (-0.06 and -0.07 m 4 of 4) had no test (review18): the deep retry's plans among
    them (-0.07 m seed 1 its most, 9479 new steps of the 15 000), planned under the default budget and
    walked clean on the trajectory."""
    rises = MS.random_staircase(NAME, TREAD, 100, seed=seed, deepest=deepest, family="crouched")
    assert min(rises) < deepest + 0.005  # the draw reaches its depth
    _check_walk(walk_plan(SMALL, _planned(rises), rises, TREAD), rises)


def test_the_family_s_flights_and_walks_are_the_table_s_rises_for_one_range():
    """D175 (smallmixcrouch): ``random_staircase(..., family="crouched")`` draws flights of both signs
    (``sign=0``) and random walks of descents (``step``) with the generator calls of the table's draws, so one
    range gives the same rises with either family; past the table's verified range, inside the family's."""
    region = ((-0.05, -0.01), (0.04, 0.11))
    for seed in (0, 7):
        assert MS.random_staircase(NAME, TREAD, 50, seed=seed, sign=0, region=region) == MS.random_staircase(
            NAME, TREAD, 50, seed=seed, sign=0, region=region, family="crouched")
        assert MS.random_staircase(NAME, TREAD, 50, seed=seed, step=0.01, deepest=-0.045) == (
            MS.random_staircase(NAME, TREAD, 50, seed=seed, step=0.01, deepest=-0.045, family="crouched"))
    deep = ((-0.08, -0.01), (0.04, 0.11))
    rises = MS.random_staircase(NAME, TREAD, 200, seed=3, sign=0, region=deep, family="crouched")
    down, up = [r for r in rises if r < 0], [r for r in rises if r > 0]
    assert -0.08 <= min(down) < -0.075 and max(down) <= -0.01
    assert 0.04 <= min(up) and max(up) <= 0.11
    assert max(len(list(g)) for _, g in __import__("itertools").groupby(rises, key=lambda r: r > 0)) <= 4
    walk = MS.random_staircase(NAME, TREAD, 200, seed=3, step=0.01, family="crouched")  # its verified depth
    assert MS.CROUCHED_WALK_DESCENT_DEEPEST[KEY] == -0.08
    assert -0.08 <= min(walk) < -0.075 and max(walk) <= -0.01
    assert max(abs(a - b) for a, b in zip(walk, walk[1:], strict=False)) <= 0.01 + 1e-9


def test_a_random_walk_of_descents_of_the_family_to_its_verified_depth_plans_and_walks():
    """D175: seed 3's 1 cm walk of descents drawn to :data:`CROUCHED_WALK_DESCENT_DEEPEST` (-0.08 m; the
    table's walks to -0.07 m since D177, -0.045 m before) reaches -0.08 m; planned by the plain search alone,
    50 stairs, walked clean on the trajectory."""
    rises = MS.random_staircase(NAME, TREAD, 50, seed=3, step=0.01, family="crouched")
    assert min(rises) == -0.08
    _check_walk(walk_plan(SMALL, _planned(rises), rises, TREAD), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed, n", [(2, 50), (8, 50), (2, 100), (3, 100)])
def test_random_walks_of_descents_of_the_family_to_8_cm_walk(seed, n):
    """D175: 1 cm walks of descents to :data:`CROUCHED_WALK_DESCENT_DEEPEST` (-0.08 m) held 10 of 10 at 50
    stairs and 4 of 4 at 100 (seeds 0-3), each by the plain search: four that reach -0.079 / -0.08 m,
    planned cold and walked clean on the trajectory."""
    rises = MS.random_staircase(NAME, TREAD, n, seed=seed, step=0.01, family="crouched")
    assert min(rises) <= -0.079
    _check_walk(walk_plan(SMALL, _planned(rises), rises, TREAD), rises)


def test_the_planner_s_docstring_and_the_guide_name_every_family_its_range_and_its_climbs():
    """review20: ``mixed_staircase_gait``'s docstring said "one crouched family over -0.01 ... -0.08 m ... a
    staircase of descents inside its range only" and docs/guide/command-line.md "the family is refused ...
    for climbs, for the human (no crouched rows)" after D174 keyed the human's family and D175 took a family
    plan's climbs from the table. Each (model, tread) of ``CROUCHED_FAMILY`` is named with its rows' range."""
    from pathlib import Path

    doc = " ".join(MS.mixed_staircase_gait.__doc__.split())
    guide = (Path(__file__).resolve().parents[1] / "docs" / "guide" / "command-line.md").read_text()
    row = next(line for line in guide.splitlines() if line.startswith("| `--descent-family"))
    for (name, mm), rows in SD.CROUCHED_FAMILY.items():
        lo, hi = min(rows), max(rows)
        assert f"{name} at {mm / 1000:g} m over {lo:g} ... {hi:g} m" in doc, (name, mm)
        assert f"`{name}` at {mm / 1000:g} m over {lo:g} … {hi:g} m".replace("-0", "−0") in row, (name, mm)
    assert "a climb takes the table's design" in doc and "its climbs in the stair table's designs" in row
    assert "no crouched rows" not in guide


def test_a_descent_shallower_than_the_family_s_rows_is_refused_saying_the_table_has_it():
    """review20: the human's family starts at -0.015 m (D174: none found above), the table's draws and rows at
    -0.01 m; a rise between was refused naming the family's range only. The table's designs have it (the
    mixed planner plans (-0.03, -0.012, -0.05) for the human and (-0.03, -0.005, -0.04) for the small biped
    without the family), so the refusal says so; a rise past the family's deep end does not."""
    for name, tread, rise, rows in (("tzafestas-human", 0.533, -0.012, "-0.11 to -0.015 m"),
                                    (NAME, TREAD, -0.005, "-0.08 to -0.01 m")):  # fmt: skip
        words = (rf"rise {rise:g} m is outside the crouched family of {name} at tread {tread:g} m "
                 rf"\({rows}\); the stair table's designs have {rise:g} m: plan it without the "
                 r"family")  # fmt: skip
        with pytest.raises(ValueError, match=words):
            SD.crouched_design(name, rise, tread)
    with pytest.raises(ValueError, match=r"stair_height\[1\] = -0.005: .*plan it without the family"):
        MS.mixed_staircase_gait(SMALL, (-0.03, -0.005), TREAD, family="crouched")
    with pytest.raises(ValueError, match=r"\(-0.08 to -0.01 m\)$"):  # deeper: the table has no mixed design
        SD.crouched_design(NAME, -0.09, TREAD)
