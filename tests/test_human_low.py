"""tzafestas-human climbs below 0.12 m at its tread 0.533 m (issue 18, docs/decisions.md D70 (lowhuman)).

The in-motion climb family continued down from the 0.12 m row to 0.01 m: every row and the rises between
them walk on the exact model under computed torque, checked here on the simulated trajectory (contact
monitors, the impacts' Chevallereau et al. 2004 eq. (20) conditions recomputed from the impulses, the swing
foot's distance to every stair edge, each foothold on its own tread), and the command line walks them.
"""

import json

import pytest

import stair_checks
from bipedlab import models
from bipedlab.cli import main
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE

NAME, TREAD, MU = "tzafestas-human", 0.533, 0.66
#: The rises the issue names (0.08, 0.10; 0.12 m was tabulated before) and the new range's ends.
LOW = tuple(cm / 100.0 for cm in range(1, 12))


def _walk(rise, steps=20):
    return SD.simulate_design(models.get(NAME), rise, TREAD, SD.stair_design(NAME, rise, TREAD), steps=steps)


def assert_clean_climb(r, rise, steps):
    """Every touchdown one stair up, on its own tread 1 cm clear of riser and nose; every impact admissible
    (recomputed, and the run's flag too); the reaction inside the cone; no contact event
    (:func:`stair_checks.assert_contacts_clean`); the swing foot never within CORNER_CLEARANCE of a
    stair's edge."""
    stair_checks.assert_contacts_clean(r, rise, steps, MU)
    assert all(i.admissible for i in r.impacts)
    stair_checks.assert_on_treads(r, steps, TREAD, 0.01)
    assert SD.corner_clearance(r, (rise,) * (steps + 2), TREAD) > MS.CORNER_CLEARANCE


def test_the_human_climbs_every_centimetre_from_0_01_to_0_16_m_at_its_tread():
    """The table's range (the refusal's words name it): 0.01-0.16 m, 1 cm apart, no gap (from level ground
    to 0.01 m the held rows, D77 (humannear): the words' range starts at 0)."""
    up = SD.tabulated(NAME, TREAD)
    assert up == pytest.approx([cm / 100.0 for cm in range(1, 17)])
    for h in (0.0105, 0.055, 0.0999, 0.115):  # between rows: interpolated, not refused
        assert set(SD.stair_design(NAME, h, TREAD)) >= set(SD.SEARCHED)
    words = r"climbs 0-0\.16 m, descends 0 to -0\.11 m at tread 0\.533"
    with pytest.raises(ValueError, match=words):
        SD.stair_design(NAME, 0.17, TREAD)


@pytest.mark.parametrize("rise", [0.01, 0.025, 0.08, 0.115])
def test_a_low_rise_climbs_twenty_stairs_cleanly_on_the_trajectory(rise):
    """A row (0.01, 0.08 m) and two interpolated rises (0.025; 0.115 m, next to the old 0.12 m row, where
    the first continuation's rows slipped): 20 stairs, ~0.05 s each on the C core."""
    assert_clean_climb(_walk(rise), rise, 20)
    assert SD.walk_margin(_walk(rise), rise, TREAD, 20) > 0.0  # and the limit cycle's stride is the tread's


def test_the_walk_fails_where_the_design_does_not_fit_the_rise():
    """The checks can fail: the 0.12 m row walked at 0.08 m (its shape, not the rise's) does not climb."""
    x = SD.STAIR_TABLE[SD._key(NAME, 0.12, TREAD)][0]
    r = SD.simulate_design(models.get(NAME), 0.08, TREAD, SD._options(x, 0.08), steps=12)
    assert not SD.clean(r, 0.08) or SD.walk_margin(r, 0.08, TREAD, 12) < 0.0


@pytest.mark.usefixtures("figures_unwritten")
def test_the_command_line_climbs_the_issue_s_rise(tmp_path, capsys):
    """Issue 18's example: ``bipedlab walk --model tzafestas-human --terrain stairs --stair-height 0.10``
    (refused before D70) walks, every impact admissible, each touchdown one stair up."""
    out = tmp_path / "w"
    code = main(["walk", "--model", NAME, "--terrain", "stairs", "--stair-height", "0.10", "--steps", "10",
                 "--out", str(out), "--quiet", "--no-animation"])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "completed_steps" and summary["steps"] == 10
    assert summary["all_impacts_admissible"]
    events = (out / "events.csv").read_text().lower()
    for kind in ("slip", "liftoff", "scuff", "trip", "inadmissible"):
        assert kind not in events, kind


@pytest.mark.slow
@pytest.mark.parametrize("rise", LOW)
def test_every_low_row_walks_sixty_stairs_with_the_table_s_margin(rise):
    """The verification standard of the rows: 60 stairs clean, margin >= MIN_MARGIN, edges cleared."""
    r = _walk(rise, SD.VERIFY_STEPS)
    assert_clean_climb(r, rise, SD.VERIFY_STEPS)
    m = SD.walk_margin(r, rise, TREAD, SD.VERIFY_STEPS)
    assert m >= SD.MIN_MARGIN and m == pytest.approx(SD.STAIR_TABLE[SD._key(NAME, rise, TREAD)][1], abs=1e-4)


@pytest.mark.slow
@pytest.mark.parametrize("rise", [round(cm / 100.0 + q, 4) for cm in range(1, 12)
                                  for q in (0.0025, 0.005, 0.0075)])  # fmt: skip
def test_every_quarter_point_between_low_rows_walks_twenty_stairs(rise):
    """Interpolated designs (the rows were searched so that the midpoint towards the row above walks): 20
    stairs clean, and a positive margin (the limit cycle's stride within 2 mm of the tread)."""
    r = _walk(rise)
    assert_clean_climb(r, rise, 20)
    assert SD.walk_margin(r, rise, TREAD, 20) > 0.0


@pytest.mark.slow
def test_the_low_rows_45_percent_corners_are_what_walks():
    """REGION_45 for the new rows, both ways (SMC with Table III's bounds, 20 stairs); the one torso corner
    claimed (torso-heavy at 0.05 m) walks to the trajectory checks above."""
    M = models.get(NAME)
    for rise in LOW:
        key = SD._key(NAME, rise, TREAD)
        for c in SE.CORNERS:
            opts = SD.stair_design(NAME, rise, TREAD)
            r = SE.simulate_case(M, rise, TREAD, opts, plant=SE.corner_plant(M, c), smc=True, steps=20)
            assert SD.clean(r, rise) == (c in SE.REGION_45[key]), (rise, c)
            if c == "torso-heavy" and c in SE.REGION_45[key]:
                assert_clean_climb(r, rise, 20)
