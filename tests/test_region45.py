"""The 45 % claims looked up for one walk (gaits/region45.py): the tables read back, and the CLI's note."""

import pytest

from bipedlab import Scenario
from bipedlab.cli import main
from bipedlab.gaits import region45 as R
from bipedlab.gaits import stair_envelope as SE
from bipedlab.gaits.landing import REGION_45_LANDING


@pytest.mark.parametrize("design, table", [("timed", SE.REGION_45), ("robust", SE.REGION_45_ROBUST),
                                           ("path", SE.REGION_45_PATH), ("landing", REGION_45_LANDING)])
def test_every_tabulated_claim_reads_back_as_tabulated(design, table):
    for (name, cm, mm), corners in table.items():
        assert R.verified_corners(name, cm / 100, mm / 1000, design) == tuple(corners), (name, cm, mm)


def test_near_level_rows_and_sampled_treads_read_back_and_unmeasured_cases_are_none():
    for (name, mm), rows in SE.REGION_45_NEAR.items():
        for rise, corners in rows.items():
            assert R.verified_corners(name, rise, mm / 1000) == tuple(corners)
    for (rise, tread), corners in SE.REGION_45_TREADS.items():
        assert R.verified_corners("tzafestas-small", rise, tread) == tuple(corners)
        assert R.verified_corners("tzafestas-human", rise, tread) is None  # the sample is the small biped's
    assert R.verified_corners("tzafestas-small", 0.075, 0.362) is None  # between rows: not measured
    assert R.verified_corners("tzafestas-small", 0.07, 0.45) is None  # no design at that tread
    assert R.verified_corners("tzafestas-small", 0.07, 0.362) == ()  # measured: no corner walks
    with pytest.raises(ValueError, match="design must be one of timed, robust, path, landing, got 'fast'"):
        R.verified_corners("tzafestas-small", 0.07, 0.362, "fast")


def test_robust_midpoints_read_back_as_walked_on_every_corner_and_the_rest_of_a_span_as_unmeasured():
    # ROBUST_INTERPOLATED's spans were walked on all five cases at their midpoints (D146); the human's
    # -0.045 m robust walk was said "not measured" before.
    assert R.verified_corners("tzafestas-human", -0.045, 0.533, "robust") == tuple(SE.CORNERS)
    for name, lo, hi, mm in SE.ROBUST_INTERPOLATED:
        mid = 0.5 * (lo + hi) / 100
        assert R.verified_corners(name, mid, mm / 1000, "robust") == tuple(SE.CORNERS)
        assert R.verified_corners(name, mid + 0.002, mm / 1000, "robust") is None  # off the midpoint
        assert R.verified_corners(name, mid, mm / 1000 + 0.0004, "robust") is None  # another tread
        assert R.verified_corners(name, mid, mm / 1000) is None  # the timed design was not walked there
    assert R.verified_corners("tzafestas-small", -0.035, 0.362, "robust") is None  # no span: two families


def _stairs(rise, **kw):
    return Scenario(terrain="stairs", stair_height=rise, **kw)


def test_the_note_places_a_walk_inside_or_outside_the_claims_and_names_what_walks_it():
    assert R.corner_note(_stairs(0.07)) is None  # the exact model: no 45 % question
    assert R.corner_note(Scenario(uncertainty=0.45, controller="smc")) is None  # flat ground
    assert R.corner_note(_stairs((0.07, 0.08), uncertainty=0.45, controller="smc")) is None  # several rises
    outside = R.corner_note(_stairs(0.07, uncertainty=0.45, controller="smc", pattern="heavy"))
    assert outside.startswith("note: outside the verified 45 % region")
    assert "walks no corner, not heavy" in outside
    # the alternatives named are the ones whose tables hold heavy at 0.07 m (and only those)
    assert "heavy" in SE.REGION_45_PATH[("tzafestas-small", 7, 362)] and "path tracking" in outside
    assert "heavy" in REGION_45_LANDING[("tzafestas-small", 7, 362)] and "landing-point feedback" in outside
    assert "robust design" not in outside and ("tzafestas-small", 7, 362) not in SE.REGION_45_ROBUST
    inside = R.corner_note(_stairs(0.08, uncertainty=0.45, controller="smc", pattern="heavy"))
    assert inside.startswith("note: inside the verified 45 % region")
    assert "not for controller 'ct'" in R.corner_note(_stairs(0.07, uncertainty=0.45, pattern="heavy"))
    assert "not a measured case" in R.corner_note(_stairs(0.07, uncertainty=0.3, controller="smc"))
    torso = R.corner_note(_stairs(-0.03, uncertainty=0.45, controller="smc", pattern="torso-light"))
    assert "not torso-light" in torso and "robust design (--controller smc --robust-design)" in torso
    between = R.corner_note(_stairs(0.075, uncertainty=0.45, controller="smc", pattern="heavy"))
    assert "was not measured at 45 %" in between


@pytest.mark.usefixtures("figures_unwritten")
def test_a_walk_outside_the_claims_says_so_before_and_in_its_failure(tmp_path, capsys):
    code = main(["walk", "--terrain", "stairs", "--stair-height", "0.07", "--controller", "smc",
                 "--uncertainty", "0.45", "--pattern", "heavy", "--steps", "4", "--no-animation",
                 "--out", str(tmp_path)])  # fmt: skip
    out, err = capsys.readouterr()
    assert code == 1 and "bipedlab walk: note: outside the verified 45 % region" in out
    assert "ended early (slipped)" in err and "(outside the verified 45 % region" in err


def test_the_ramps_claims_read_back_and_the_slope_note_places_a_walk():
    from bipedlab.planning import ramps

    for (name, pct), (_, cases) in ramps.RAMP_DESIGNS.items():
        assert R.slope_corners(name, pct / 100) == tuple(c for c in cases if c in SE.CORNERS), (name, pct)
    assert R.slope_corners("tzafestas-small", 0.055) is None  # between whole percents: not measured
    assert R.slope_corners("tzafestas-small", 0.5) is None  # beyond the table

    def note(slope, **kw):
        ramp = Scenario(terrain="slope", terrain_options={"slope": slope}, uncertainty=0.45, **kw)
        return R.corner_note(ramp)

    assert "torso-light" not in ramps.walks_on("tzafestas-small", 0.08)
    assert note(0.08, controller="smc", pattern="torso-light").startswith("note: outside the verified 45 %")
    assert "torso-light" in ramps.walks_on("tzafestas-small", 0.05)
    assert note(0.05, controller="smc", pattern="torso-light").startswith("note: inside the verified 45 %")
    assert "was not measured at 45 %" in note(0.055, controller="smc", pattern="heavy")
    assert "made for sliding mode" in note(0.08, pattern="heavy")  # computed torque: no claim
    assert R.corner_note(Scenario(terrain="slope", terrain_options={"slope": 0.05})) is None  # exact model
