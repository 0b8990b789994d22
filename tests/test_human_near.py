"""tzafestas-human within 1 cm of level ground (docs/decisions.md D77 (humannear)): at tread 0.533 m every
rise in (-0.01, +0.01) m walks by held touchdowns of either sign (NEAR_LEVEL's human rows, D69's
mechanism), so the human walks every rise from -0.11 to +0.16 m."""

import numpy as np
import pytest

import stair_checks
from bipedlab import models
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE

NAME, TREAD, MU = "tzafestas-human", 0.533, 0.66
HUMAN = models.get(NAME)
NEAR = SD.NEAR_LEVEL[(NAME, 533)]
#: Midpoints between neighbouring rows (and towards the 1 cm ends), and a fine sample near level ground.
MIDPOINTS = (0.0099, 0.00875, 0.00625, 0.00375, 0.00175, -0.00175, -0.00375, -0.00625, -0.008125, -0.00875,
             -0.009375, -0.0099, -0.00999)
FINE = (0.0005, 0.0001, 0.00001, -0.00001, -0.0001, -0.0005)


def check_walk(r, rise, steps):
    """On the simulated trajectory (:func:`stair_checks.assert_clean_flight`): every step one stair of
    ``rise`` 2 cm inside its own tread, every impact admissible (Chevallereau et al. 2004, eq. (20), (23)),
    the reaction inside the cone, no contact event, the swing foot over the staircase and its corners."""
    stair_checks.assert_clean_flight(r, rise, steps, TREAD, HUMAN, MU)


def _walk(rise, steps=20):
    return stair_checks.scenario_walk(NAME, rise, steps)


@pytest.mark.parametrize("rise", [0.005, -0.005])
def test_a_near_level_stair_walks_on_the_trajectory(rise):
    """+-0.005 m, refused before D77: held touchdowns, 10 stairs (quick), on the Scenario path."""
    check_walk(_walk(rise, 10), rise, 10)


def test_within_a_centimetre_the_lookup_is_the_human_s_held_rows_interpolated():
    """The lookup computed from the rows: linear between the rows of the rise's sign (the held -0.01 m end
    going down, not the table's in-motion-family row), the innermost row from it to level ground; from 1 cm
    on the table's rows, as before."""
    for h in (0.00175, 0.00625, -0.00375, -0.00875):
        hs = sorted((r for r in NEAR if r * h > 0.0), key=abs)
        k = next(i for i in range(1, len(hs)) if abs(h) <= abs(hs[i]))
        lo, hi = hs[k - 1], hs[k]
        a = (h - lo) / (hi - lo)
        want = SD._options((1 - a) * np.array(NEAR[lo][0]) + a * np.array(NEAR[hi][0]), -1.0)
        got = SD.stair_design(NAME, h, TREAD)
        assert got.keys() == want.keys() and all(got[n] == pytest.approx(want[n]) for n in want), h
    assert SD.stair_design(NAME, 0.0004, TREAD) == SD._options(NEAR[0.001][0], -1.0)
    assert SD.stair_design(NAME, -0.0004, TREAD) == SD._options(NEAR[-0.001][0], -1.0)
    for h in (0.01, -0.01, 0.015, -0.015):
        assert SD.near_level_design(NAME, h, TREAD) is None
    for h in (0.01, -0.01):  # the 1 cm rows are the table's (in motion going up), not the held ends
        assert SD.stair_design(NAME, h, TREAD) == SD._options(SD.STAIR_TABLE[SD._key(NAME, h, TREAD)][0], h)
    assert not SD.held_climb(SD.stair_design(NAME, 0.01, TREAD))
    assert SD.held_climb(SD.stair_design(NAME, 0.0099, TREAD))


def test_the_table_s_descent_row_is_no_end_for_the_sliver():
    """Why the held -0.01 m end is not the table's row: the human's -0.01 m row (swing knee 0.058 rad)
    stops before touchdown at -0.009 m (one step, quick)."""
    table = SD.STAIR_TABLE[SD._key(NAME, -0.01, TREAD)][0]
    with pytest.raises(ValueError, match="the stance leg stops"):
        SD.simulate_design(HUMAN, -0.009, TREAD, SD._options(table, -0.01), steps=20)


def test_a_held_climb_is_refused_where_it_is_not_planned():
    """As D69's: a mixed staircase plans no held climb, nor does the landing feedback, each naming why."""
    from bipedlab.gaits.landing import landing_gait

    with pytest.raises(ValueError, match=r"stair_height\[1\] = 0.005: a climb below 0.01 m is a held "):
        MS.mixed_staircase_gait(HUMAN, (0.05, 0.005, -0.01), TREAD)
    with pytest.raises(ValueError, match="rise 0.005 m is a held touchdown"):
        landing_gait(HUMAN, 0.005, TREAD)


@pytest.mark.slow
def test_the_command_line_walks_the_rise_it_refused(tmp_path):
    """The brief's report: `--model tzafestas-human --stair-height 0.005` was refused; it walks."""
    from bipedlab.cli import main

    assert main(["walk", "--model", NAME, "--terrain", "stairs", "--stair-height=0.005", "--steps", "3",
                 "--quiet", "--no-animation", "--out", str(tmp_path / "w")]) == 0  # fmt: skip


# -- the rows' verifications (slow) -----------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("rise", sorted(NEAR))
def test_every_human_near_level_row_walks_sixty_stairs_at_its_stored_margin(rise):
    stair_checks.assert_row_at_its_margin(HUMAN, rise, TREAD, NEAR[rise], check_walk)


@pytest.mark.slow
@pytest.mark.parametrize("rise", MIDPOINTS + FINE)
def test_every_human_midpoint_and_the_fine_sample_walk_twenty_stairs_cleanly(rise):
    r = _walk(rise, 20)
    check_walk(r, rise, 20)
    assert SD.walk_margin(r, rise, TREAD, 20) >= SD.MIN_MARGIN


@pytest.mark.slow
def test_the_climbs_design_slips_at_the_descents_end():
    """Why the descents' -0.01 m end is another row: the held climbs' design, walked at -0.0099 m, is not
    clean within 60 stairs."""
    r = SD.simulate_design(HUMAN, -0.0099, TREAD, SD._options(NEAR[-0.0075][0], -1.0), steps=SD.VERIFY_STEPS)
    assert SD.walk_margin(r, -0.0099, TREAD, SD.VERIFY_STEPS) < 0.0


@pytest.mark.slow
@pytest.mark.parametrize("rise", sorted(SE.REGION_45_NEAR[(NAME, 533)]))
def test_the_human_s_45_percent_corners_are_exactly_what_walks(rise):
    """REGION_45_NEAR both ways: a listed corner walks 20 stairs cleanly under the sliding mode of Table III's
    bounds, an unlisted one does not."""
    claimed = SE.REGION_45_NEAR[(NAME, 533)][rise]
    stair_checks.assert_corners_as_claimed(NAME, rise, TREAD, SD.stair_design(NAME, rise, TREAD), claimed)
