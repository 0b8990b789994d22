"""Low stairs (docs/decisions.md D69 (lowsmall)): tzafestas-small at tread 0.362 m walks every rise in
(-0.01, +0.05) m: in-motion climbs at 0.01-0.04 m (STAIR_TABLE, a branch row between 0.04 and 0.05 m) and
held touchdowns within 1 cm of level ground (NEAR_LEVEL, either sign)."""

import numpy as np
import pytest

import stair_checks
from bipedlab import models
from bipedlab.cli import main
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE

NAME, TREAD, MU = "tzafestas-small", 0.362, 0.66
SMALL = models.get(NAME)
NEAR = SD.NEAR_LEVEL[(NAME, 362)]
#: The new whole-centimetre climbs (in motion) and the branch row's interval.
LOW_CLIMBS = (0.01, 0.02, 0.03, 0.04)
#: Midpoints between every two neighbouring rows of the new range, and a fine sample near level ground.
MIDPOINTS = (0.0475, 0.045, 0.0425, 0.0401, 0.0399, 0.0375, 0.035, 0.0325, 0.0275, 0.025, 0.0225, 0.0175,
             0.015, 0.0125, 0.0101, 0.0099, 0.00875, 0.00625, 0.00375, 0.00175, -0.00175, -0.00375,
             -0.00625, -0.00875, -0.0099)
FINE = (0.0075, 0.005, 0.0025, 0.0005, 0.0001, 0.00001, -0.00001, -0.0001, -0.0005, -0.0025, -0.005,
        -0.0075)


def check_walk(r, rise, steps):
    """On the simulated trajectory (:func:`stair_checks.assert_clean_flight`): every step one stair of
    ``rise`` 2 cm inside its own tread, every impact admissible (Chevallereau et al. 2004, eq. (20), (23)),
    the reaction inside the cone, no contact event, the swing foot over the staircase and its corners."""
    stair_checks.assert_clean_flight(r, rise, steps, TREAD, SMALL, MU)


def _walk(rise, steps=20):
    return stair_checks.scenario_walk(NAME, rise, steps)


@pytest.mark.parametrize("rise", [0.03, 0.005, -0.005])
def test_a_low_stair_walks_on_the_trajectory(rise):
    """0.03 m: the in-motion climb, torso lean 0.04 rad; +-0.005 m: held touchdowns (quick: 10 stairs)."""
    check_walk(_walk(rise, 10), rise, 10)


@pytest.mark.slow
def test_the_command_line_walks_the_rises_it_refused(tmp_path):
    """Issue 18's report: `--stair-height 0.03` was refused ("climbs 0.05-0.11 m"); it walks."""
    assert main(["walk", "--terrain", "stairs", "--stair-height=0.03", "--steps", "3", "--quiet",
                 "--no-animation", "--out", str(tmp_path / "w")]) == 0  # fmt: skip


def test_within_a_centimetre_of_level_ground_the_lookup_is_the_held_rows_interpolated():
    """Each rise between two NEAR_LEVEL rows (or the -0.01 m table row) is the linear interpolation of the
    two, computed here from the rows; between the innermost row and level ground, the innermost row."""
    names = (*SD.DESCENT_SEARCHED, SD.DESCENT_PUSH)
    pts = {r: np.array(row, float) for r, (row, _) in NEAR.items()}
    pts[-0.01] = np.append(SD.STAIR_TABLE[SD._key(NAME, -0.01, TREAD)][0], 0.0)[:9]  # 8 values + yield 0
    for sign in (1.0, -1.0):
        hs = sorted((r for r in pts if r * sign > 0), key=abs)
        for lo, hi in zip(hs[:-1], hs[1:], strict=True):
            for a in (0.01, 0.5, 0.99):
                h = lo + a * (hi - lo)
                got = SD.stair_design(NAME, h, TREAD)
                want = (1 - a) * pts[lo] + a * pts[hi]
                assert [got[k] for k in names[:len(want)]] == pytest.approx(list(want), abs=1e-12), h
        inner = hs[0]
        for h in (inner / 2, inner / 1000):
            got = SD.stair_design(NAME, h, TREAD)
            assert [got[k] for k in names[:len(pts[inner])]] == pytest.approx(list(pts[inner]), abs=0)
    assert SD.held_climb(SD.stair_design(NAME, 0.0099, TREAD)) and not SD.held_climb(
        SD.stair_design(NAME, 0.01, TREAD))  # at 1 cm the table's in-motion row


def test_from_a_centimetre_on_every_lookup_is_the_table_s_as_before():
    """The near-level rows are never read at |rise| >= 0.01 m: there the design is the table's rows
    (and branch rows) interpolated, computed here from them; the climbs from 0.05 m on: the rows of before."""
    assert SD.near_level_design(NAME, 0.01, TREAD) is None
    assert SD.near_level_design(NAME, -0.01, TREAD) is None
    lo, hi = (SD._row(SD.STAIR_TABLE[SD._key(NAME, h, TREAD)][0]) for h in (0.02, 0.03))
    got = SD.stair_design(NAME, 0.0275, TREAD)
    assert [got[k] for k in SD.SEARCHED] == pytest.approx(list(0.25 * lo[:10] + 0.75 * hi[:10]))
    # 0.04 ... 0.05 m: the 0.04 m end is the branch row (continued down from 0.05 m), not the table's
    branch = SD._climb_row(np.array(SD.CLIMB_BRANCHES[(NAME, 362)][(4, 5)][4][0]), 17)
    five = SD._climb_row(np.array(SD.STAIR_TABLE[SD._key(NAME, 0.05, TREAD)][0]), 17)
    got = SD.stair_design(NAME, 0.045, TREAD)
    assert got["lean"] == pytest.approx(0.5 * branch[0] + 0.5 * five[0])
    assert got["torso_lean"] == pytest.approx(0.5 * branch[1] + 0.5 * five[1])
    assert SD.stair_design(NAME, 0.04, TREAD)["torso_lean"] == pytest.approx(0.048302)  # the table's row
    for h in (0.05, 0.07, 0.11):
        assert SD.stair_design(NAME, h, TREAD) == SD._options(SD.STAIR_TABLE[SD._key(NAME, h, TREAD)][0], h)


def test_random_staircases_still_draw_their_climbs_where_they_were_verified():
    lowest = MS.RANDOM_CLIMB_LOWEST[(NAME, 362)]  # 0.05 m until D82 (mixclimb), 0.02 m until D142, 0.01 since
    assert MS._drawn_range(NAME, TREAD, 1) == (lowest, 0.11) and lowest == 0.01
    assert min(MS.random_staircase(NAME, TREAD, 200, seed=3, sign=1)) >= lowest
    assert min(MS.random_staircase(NAME, TREAD, 200, seed=3, sign=1, lowest=0.05)) >= 0.05


def test_what_stays_refused_names_the_range_and_the_reason():
    with pytest.raises(ValueError, match=r"rise 0.12 m is beyond tzafestas-small at mu = 0.66 "
                                         r"\(climbs 0-0.11 m, descends 0 to -0.08 m at tread 0.362 m\)"):
        SD.stair_design(NAME, 0.12, TREAD)  # a uniform flight: its range, crouched descents included (D92)
    # a mixed staircase plans in-motion climbs and held descents: a held climb is refused, with the reason
    with pytest.raises(ValueError, match=r"stair_height\[1\] = 0.005: a climb below 0.01 m is a held "):
        MS.mixed_staircase_gait(SMALL, (0.05, 0.005, -0.01), TREAD)
    # a tread without near-level rows refuses the rises next to level ground as before
    with pytest.raises(ValueError, match=r"climbs 0.06-0.08 m"):
        SD.stair_design(NAME, 0.005, 0.42)
    with pytest.raises(ValueError, match="no design between level ground and the shallowest descent"):
        SD.stair_design(NAME, -0.005, 0.42)


def test_landing_feedback_refuses_a_held_climb():
    from bipedlab.gaits.landing import landing_gait

    with pytest.raises(ValueError, match="rise 0.005 m is a held touchdown"):
        landing_gait(SMALL, 0.005, TREAD)


def test_the_held_climb_gait_refuses_a_descent():
    from bipedlab.gaits.held_climb import held_climb_gait

    with pytest.raises(ValueError, match="rise must be positive, got -0.01"):
        held_climb_gait(SMALL, -0.01)


# -- the rows' verifications (slow) -----------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("rise", LOW_CLIMBS)
def test_every_new_climb_row_walks_sixty_stairs_at_its_stored_margin(rise):
    x, margin = SD.STAIR_TABLE[SD._key(NAME, rise, TREAD)]
    r = SD.simulate_design(SMALL, rise, TREAD, SD._options(x, rise), steps=SD.VERIFY_STEPS)
    m = SD.walk_margin(r, rise, TREAD, SD.VERIFY_STEPS)
    assert m == pytest.approx(margin, abs=1e-4) and m >= SD.MIN_MARGIN
    check_walk(r, rise, SD.VERIFY_STEPS)


@pytest.mark.slow
def test_the_climb_branch_row_walks_sixty_stairs_at_its_stored_margin():
    x, margin = SD.CLIMB_BRANCHES[(NAME, 362)][(4, 5)][4]
    r = SD.simulate_design(SMALL, 0.04, TREAD, SD._options(x, 0.04), steps=SD.VERIFY_STEPS)
    m = SD.walk_margin(r, 0.04, TREAD, SD.VERIFY_STEPS)
    assert m == pytest.approx(margin, abs=1e-4) and m >= SD.MIN_MARGIN
    check_walk(r, 0.04, SD.VERIFY_STEPS)


@pytest.mark.slow
@pytest.mark.parametrize("rise", sorted(r for r in NEAR))
def test_every_near_level_row_walks_sixty_stairs_at_its_stored_margin(rise):
    stair_checks.assert_row_at_its_margin(SMALL, rise, TREAD, NEAR[rise], check_walk)


@pytest.mark.slow
@pytest.mark.parametrize("rise", MIDPOINTS + FINE)
def test_every_midpoint_and_the_fine_sample_walk_twenty_stairs_cleanly(rise):
    check_walk(_walk(rise, 20), rise, 20)


@pytest.mark.slow
@pytest.mark.parametrize("rise", LOW_CLIMBS + tuple(sorted(SE.REGION_45_NEAR[(NAME, 362)])))
def test_the_45_percent_corners_are_exactly_what_walks(rise):
    """REGION_45 (the new climbs) and REGION_45_NEAR both ways: a listed corner walks 20 stairs cleanly under
    the sliding mode of Table III's bounds, an unlisted one does not."""
    claimed = (SE.REGION_45_NEAR[(NAME, 362)][rise] if abs(rise) < 0.01
               else SE.REGION_45[SD._key(NAME, rise, TREAD)])  # fmt: skip
    stair_checks.assert_corners_as_claimed(NAME, rise, TREAD, SD.stair_design(NAME, rise, TREAD), claimed)
