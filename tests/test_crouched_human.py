"""tzafestas-human's crouched family at tread 0.533 m (docs/decisions.md D174 (humancrouch)):
``stair_designs.CROUCHED_FAMILY[("tzafestas-human", 533)]``, one crouched branch over -0.015 ... -0.11 m, and
its random descents (``random_staircase(..., family="crouched")``) to
:data:`~bipedlab.gaits.mixed_staircase.CROUCHED_DESCENT_DEEPEST`'s -0.10 m (10 of 10 at 50 stairs, D174), and
its 1 cm walks of descents (``step=0.01``) to
:data:`~bipedlab.gaits.mixed_staircase.CROUCHED_WALK_DESCENT_DEEPEST`'s -0.11 m (D178 (humanfamwalk): 10 of 10
at 50 stairs, 4 of 4 at 100, all by the plain search).

Every walk is checked on the simulated trajectory (computed torque, lambda = 150, exact model, mu = 0.66) by
test_stair_designs._check_walk, as tests/test_crouched_family.py checks the small biped's family.
"""

import pytest

from bipedlab import models
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from stair_checks import walk_plan
from test_stair_designs import _check_walk

NAME = "tzafestas-human"
HUMAN = models.get(NAME)
TREAD = 0.533
KEY = (NAME, 533)


def _planned(rises):
    MS._mixed_plan.cache_clear()
    return MS.mixed_staircase_gait(HUMAN, rises, TREAD, family="crouched")


def _walks(rises):
    _check_walk(walk_plan(HUMAN, _planned(rises), rises, TREAD), rises, tread=TREAD, model=HUMAN)


def test_the_human_s_rows_span_the_crouched_branch_and_are_its_designs():
    rows = SD.CROUCHED_FAMILY[KEY]
    assert SD.crouched_rises(NAME, TREAD) == sorted(rows)
    assert min(rows) == pytest.approx(-0.11) and max(rows) == pytest.approx(-0.015)
    for h, (row, margin) in rows.items():
        assert SD.crouched_design(NAME, h, TREAD) == SD._options(row, h)
        assert margin > 0.05  # each row's own 60-stair walk (D92's search) clean with room


@pytest.mark.parametrize("rise", [-0.015, -0.03375, -0.0625, -0.09, -0.11])
def test_a_row_or_a_rise_between_rows_has_a_cycle_and_walks_a_uniform_flight(rise):
    """D174 measured every 1.25 mm of -0.015 ... -0.11 m: a periodic step and 20 stairs clean."""
    o = SD.crouched_design(NAME, rise, TREAD)
    MS._design_cycle(HUMAN, rise, TREAD, o)  # raises ValueError without a periodic step
    r = SD.simulate_design(HUMAN, rise, TREAD, o, steps=20)
    _check_walk(r, (rise,) * 20, tread=TREAD, model=HUMAN)


def test_the_family_s_cycles_are_slower_than_the_table_s():
    """D174: at -0.04, -0.06, -0.08 m the new stance leg turns at 3.93, 4.80, 5.27 rad/s after the family's
    periodic impact, 6.28, 7.07, 6.66 after the table's rows'."""
    for h in (-0.04, -0.06, -0.08):
        own = MS._design_cycle(HUMAN, h, TREAD, SD.crouched_design(NAME, h, TREAD))
        table = MS._design_cycle(HUMAN, h, TREAD, SD.stair_design(NAME, h, TREAD, bands=False))
        assert float(own.dtheta_plus[0]) < float(table.dtheta_plus[0]) - 1.0


@pytest.mark.parametrize("rise", [-0.012, -0.115])
def test_a_short_plan_past_the_family_s_ends_is_refused_naming_its_range(rise):
    with pytest.raises(
        ValueError,
        match=rf"stair_height\[1\] = {rise:g}: rise {rise:g} m is outside the "
        r"crouched family of tzafestas-human at tread 0.533 m \(-0.11 to "
        r"-0.015 m\)",
    ):
        MS.mixed_staircase_gait(HUMAN, (-0.03, rise), TREAD, family="crouched")


def test_a_short_plan_to_the_family_s_ends_plans_and_walks():
    """Its shallowest and deepest rows in one plan (D174; a jump straight from -0.015 to -0.11 m is refused,
    a scuff, under the default budget)."""
    _walks((-0.015, -0.05, -0.10, -0.11, -0.06, -0.015))


def test_a_plan_through_the_thin_margin_rows_plans_and_walks():
    """The branch's rows above -0.02 m walk their uniform flights with the thinnest margins (0.053-0.06,
    D174): ten stairs in a row among them (review20 walked such a list from the command), checked on the
    trajectory."""
    _walks((-0.015, -0.017, -0.02, -0.016, -0.019, -0.015, -0.018, -0.02, -0.017, -0.015))


def test_the_human_s_random_descents_are_drawn_to_the_verified_depth():
    assert MS.CROUCHED_DESCENT_DEEPEST[KEY] == pytest.approx(-0.10)
    rises = MS.random_staircase(NAME, TREAD, 200, seed=3, family="crouched")
    assert min(rises) >= -0.10 and max(rises) <= -0.015
    assert min(rises) < -0.098 and max(rises) > -0.017  # drawn over the whole range
    assert min(MS.random_staircase(NAME, TREAD, 200, seed=3, deepest=-0.11, family="crouched")) < -0.105
    with pytest.raises(
        ValueError,
        match=r"deepest=-0.115 is outside the crouched family of tzafestas-human "
        r"at tread 0.533 m \(-0.11 to -0.015 m\)",
    ):
        MS.random_staircase(NAME, TREAD, 10, deepest=-0.115, family="crouched")


def test_a_random_descent_past_the_table_s_verified_depth_plans_in_the_family_and_walks():
    """Seed 5 to -0.10 m (D174: the plain search alone, 0 new steps, about 2 s); the table's designs are
    verified to -0.08 m (RANDOM_DESCENT_DEEPEST) and plan 2 of 10 of its own draws to -0.10 m."""
    rises = MS.random_staircase(NAME, TREAD, 50, seed=5, family="crouched")
    assert min(rises) < -0.095
    _walks(rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 8])
def test_random_descents_of_the_human_s_family_to_its_verified_depth_walk(seed):
    """D174: 50 stairs to -0.10 m, two of the deep retry's plans (seed 8 the most new steps, 3167)."""
    rises = MS.random_staircase(NAME, TREAD, 50, seed=seed, family="crouched")
    _walks(rises)


def test_the_human_s_walks_of_descents_are_drawn_to_the_keyed_depth():
    """D178: the family's 1 cm walks of descents default to -0.11 m, its deepest row (the table's walks,
    drawn without a family, to RANDOM_WALK_DESCENT_DEEPEST's -0.06 m)."""
    assert MS.CROUCHED_WALK_DESCENT_DEEPEST[KEY] == pytest.approx(-0.11)
    assert MS.RANDOM_WALK_DESCENT_DEEPEST[KEY] == pytest.approx(-0.06)  # the table's own walks unchanged
    rises = MS.random_staircase(NAME, TREAD, 200, seed=3, step=0.01, family="crouched")
    assert rises == MS.random_staircase(NAME, TREAD, 200, seed=3, step=0.01, deepest=-0.11, family="crouched")
    assert min(rises) >= -0.11 and max(rises) <= -0.015 and min(rises) < -0.108
    assert max(abs(a - b) for a, b in zip(rises[:-1], rises[1:], strict=True)) <= 0.01 + 1e-9  # 1 cm steps
    table = MS.random_staircase(NAME, TREAD, 200, seed=3, step=0.01)
    assert min(table) >= -0.06 - 1e-9


def test_a_short_walk_of_descents_at_the_family_s_deep_end_plans_and_walks():
    """Seed 3's first 12 stairs of the default walk, -0.099 ... -0.109 m from the crouched start: the plain
    search alone (D178: the 50-stair walk too, 0 new steps)."""
    rises = MS.random_staircase(NAME, TREAD, 12, seed=3, step=0.01, family="crouched")
    assert min(rises) < -0.105 and max(rises) < -0.095
    _walks(rises)


@pytest.mark.slow
def test_a_50_stair_walk_of_descents_of_the_human_s_family_to_its_keyed_depth_walks():
    """D178: seed 3 over 50 stairs, the default walk, -0.11 ... -0.066 m (10 of 10 at seeds 0-9, plain)."""
    rises = MS.random_staircase(NAME, TREAD, 50, seed=3, step=0.01, family="crouched")
    assert min(rises) == pytest.approx(-0.11)
    _walks(rises)


def test_the_command_draws_the_human_s_walks_of_descents_in_the_family():
    """``bipedlab walk --model tzafestas-human --random-stairs descent-walk --descent-family crouched`` draws
    the family's walk to its keyed -0.11 m (D178) and plans it in the family."""
    from bipedlab.cli import _walk_settings, build_parser

    argv = ["walk", "--quiet", "--model", NAME, "--random-stairs", "descent-walk",
            "--descent-family", "crouched", "--steps", "50", "--seed", "3"]  # fmt: skip
    drawn = _walk_settings(build_parser().parse_args(argv)).scenario
    assert drawn.stair_height == MS.random_staircase(NAME, TREAD, 50, seed=3, step=0.01, family="crouched")
    assert min(drawn.stair_height) < -0.105 and drawn.gait_options == {"family": "crouched"}


@pytest.mark.parametrize("name, tread, words", [("tzafestas-human", 0.533, "D178: 5, 8 and 8 of 10"),
                                                ("tzafestas-small", 0.362, "D175: 8 of 10")])
def test_the_family_s_flights_without_a_region_are_refused_with_the_biped_s_own_counts(name, tread, words):
    """Neither biped's family flights hold 10 of 10 (D175, D178): no default region; the refusal names the
    biped, its tread and what was measured for it, not the other biped's counts."""
    with pytest.raises(ValueError, match=rf"not verified in the crouched family of {name} at tread "
                                         rf"{tread:g} m \({words}"):
        MS.random_staircase(name, tread, 10, sign=0, family="crouched")
