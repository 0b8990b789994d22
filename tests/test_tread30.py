"""Short treads for the small biped (issue 18, docs/decisions.md D64 (tread30)): the climbs' swing timing
searched too (rows of 13 values), the tread-0.35 m climbs walked and checked on the trajectory, and the
0.30 m tread's refusal backed by its measurements (the held climb's map, the in-motion family's edge)."""

import numpy as np
import pytest

from bipedlab import models
from bipedlab.gaits import held_climb as HC
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE
from bipedlab.gaits.tzafestas import STAIR_DESIGN
from test_stair_envelope import assert_clean_climb

SMALL = "tzafestas-small"
MU = 0.66
#: The rows this work added (climbs of 13 or 17 values at treads other than 0.362 m).
NEW_ROWS = sorted(k for k in SD.STAIR_TABLE if k[0] == SMALL and k[1] > 0 and len(SD.STAIR_TABLE[k][0]) > 10)


def _row_id(key):
    return f"{key[1]}cm:{key[2]}mm"


def test_a_row_of_13_values_sets_the_swing_timing_and_a_row_of_10_keeps_the_10_cm_design_s():
    x10 = SD.STAIR_TABLE[(SMALL, 8, 362)][0]
    o10 = SD._options(x10)
    assert set(o10) == set(SD.SEARCHED)  # the old rows: swing timing left at STAIR_DESIGN's
    x13 = (*x10, 0.61, 0.64, 0.97)
    o13 = SD._options(x13)
    assert {k: o13[k] for k in SD.SEARCHED} == o10
    assert o13["swing_fraction"] == 0.61 and o13["descent"] == (0.64, 0.97)
    o17 = SD._options((*x13, 0.85, 1.3, 0.11, 0.13))  # and the starting step's fall
    assert {k: o17[k] for k in o13} == o13
    assert o17["start_descent"] == (0.85, 1.3)
    assert (o17["start_retract"], o17["start_knee_retract"]) == (0.11, 0.13)
    assert STAIR_DESIGN["swing_fraction"] != 0.61  # so the option is not the default by chance
    # and the 13 values reach the gait: STAIR_DESIGN's own timing walks the 10-value row's walk exactly,
    # a later fall lands later
    m = models.get(SMALL)
    a = SD.simulate_design(m, 0.08, 0.362, o10, steps=3)
    same = (*x10, STAIR_DESIGN["swing_fraction"], *STAIR_DESIGN["descent"])
    b = SD.simulate_design(m, 0.08, 0.362, SD._options(same), steps=3)
    c = SD.simulate_design(m, 0.08, 0.362, SD._options((*x10, STAIR_DESIGN["swing_fraction"], 0.70, 1.017)),
                           steps=3)  # fmt: skip
    assert np.array_equal(a.theta, b.theta)
    assert c.impacts[-1].time - a.impacts[-1].time > 1e-3


def test_the_new_tread_s_climbs_are_tabulated_in_their_own_rows():
    assert NEW_ROWS, "no climb rows of 13 values"
    # the 0.362 m rows are untouched (but the low climbs, D69 (lowsmall): tests/test_low_stairs.py)
    assert all(k[2] != 362 or k[1] < 5 for k in NEW_ROWS)
    assert all(m > 0.0 for k in NEW_ROWS for m in [SD.STAIR_TABLE[k][1]])


def test_a_climb_at_tread_0_35_walks_twenty_stairs_cleanly():
    """One tabulated climb at 0.35 m, CT on the exact model, checked on the trajectory (impacts admissible,
    reaction in the cone, no contact event, each foot 1 cm clear of its riser and nose)."""
    rise = SD.tabulated(SMALL, 0.35)[0]
    r = SE.simulate_case(models.get(SMALL), rise, 0.35, SD.stair_design(SMALL, rise, 0.35), steps=20)
    assert_clean_climb(r, rise, 0.35)
    stairs = SD.corner_clearance(r, (rise,) * 22, 0.35)
    assert stairs > 0.005, stairs  # the swing foot passes every nose 5 mm clear or more


def test_the_climb_at_tread_0_30_walks_twenty_stairs_cleanly():
    """The tabulated 0.12 m climb at 0.30 m (the issue's short tread), CT on the exact model, checked on the
    trajectory (impacts admissible, reaction in the cone, no contact event, each foot 1 cm clear of its riser
    and nose)."""
    r = SE.simulate_case(models.get(SMALL), 0.12, 0.30, SD.stair_design(SMALL, 0.12, 0.30), steps=20)
    assert_clean_climb(r, 0.12, 0.30)
    assert SD.corner_clearance(r, (0.12,) * 22, 0.30) > 0.005


def test_a_climb_at_tread_0_30_is_refused_with_the_measured_limit():
    with pytest.raises(ValueError) as e:
        SD.stair_design(SMALL, 0.08, 0.30)
    words = str(e.value)
    assert "rise 0.08 m is beyond tzafestas-small" in words and "(climbs 0.11-0.12 m, descends" in words
    assert SD.CLIMB_LIMIT[(SMALL, 300)] in words
    assert "tread 0.35 m: climbs" in words  # the nearest tread that climbs is named


def test_the_held_climb_s_impact_is_linear_in_the_stance_rate():
    """Chevallereau eq. (20)'s margins of a held touchdown scale with the rate: the impact map is linear."""
    m = models.get(SMALL)
    theta, _, _ = HC.held_posture(m, 0.05, 0.30, 0.3, 0.1)
    from bipedlab.control.computed_torque import torso_vertical_outputs

    u = np.linalg.inv(torso_vertical_outputs(m))[:, 0]
    one = np.asarray(m.impact(theta, u).margins(MU))
    assert np.asarray(m.impact(theta, 2.5 * u).margins(MU)) == pytest.approx(2.5 * one, rel=1e-9)
    assert HC.held_impact_margins(m, 0.05, 0.30, 0.3, 0.1) == pytest.approx(one, rel=1e-12)


def test_at_tread_0_30_the_held_climb_loses_speed_every_step_where_its_impact_is_admissible():
    """The refusal's first measurement: with the swing knee at 0.3-0.5 rad the held impact is admissible
    (every margin positive) and every step arrives slower than it started (g(omega) < omega at every rate
    that lands after the hold); bent to 1.2 rad a step gains speed (a periodic step exists) but the
    trailing foot is pushed down (eq. (20) violated). So no held climb is both periodic and admissible."""
    m = models.get(SMALL)
    for qs in (0.3, 0.5):
        assert min(HC.held_impact_margins(m, 0.05, 0.30, qs, 0.1)) > 0.0, qs
        mp = HC.held_step_map(m, 0.05, 0.30, qs, 0.1, step_time=0.45, swing_fraction=0.6, knee_fraction=0.6)
        gains = [g - w for w, g, _ in mp if g is not None]
        assert gains and max(gains) < -0.2, (qs, mp)
    assert min(HC.held_impact_margins(m, 0.05, 0.30, 1.2, 0.2)) < 0.0
    mp = HC.held_step_map(m, 0.05, 0.30, 1.2, 0.2, step_time=0.3, swing_fraction=0.6, knee_fraction=0.3,
                          rates=(1.2, 1.6))  # fmt: skip
    assert any(g is not None and g > w for w, g, _ in mp), mp


def test_the_in_motion_family_s_edge_in_tread_is_where_the_stance_foot_slips():
    """The refusal's second measurement (rise 0.08 m): the tread continuation's design at 0.347 m climbs 20
    stairs cleanly; the one at 0.3445 m, its last, slips just after its second impact."""
    m = models.get(SMALL)
    ok = SD.simulate_design(m, 0.08, 0.347, SD._options(SE.SHORT_TREAD_EDGE[(0.08, 0.347)]), steps=20)
    assert_clean_climb(ok, 0.08, 0.347)
    edge = SD.simulate_design(m, 0.08, 0.3445, SD._options(SE.SHORT_TREAD_EDGE[(0.08, 0.3445)]), steps=20)
    first = SE.first_violation(edge)
    assert first is not None and first[:2] == ("SLIP", 2), first


def test_at_tread_0_30_a_0_12_m_climb_walks_twenty_stairs_but_its_stride_does_not_settle():
    """The refusal's third measurement: at 0.30 m the 0.12 m design of the tread continuation (17 values)
    climbs 20 stairs cleanly on the trajectory, but its stride keeps shortening (not a periodic walk), so
    the feet drift off their treads and it fails before the table's 60 stairs."""
    m = models.get(SMALL)
    x = SD._options(SE.SHORT_TREAD_EDGE[(0.12, 0.30)])
    r = SD.simulate_design(m, 0.12, 0.30, x, steps=20)
    assert_clean_climb(r, 0.12, 0.30)
    long = SD.simulate_design(m, 0.12, 0.30, x, steps=SD.VERIFY_STEPS)
    strides = [i.step_length for i in long.impacts]
    assert SE.first_violation(long) is not None or len(strides) < SD.VERIFY_STEPS
    assert strides[5] - strides[40] > 0.01  # shortening by more than a centimetre: no limit cycle


@pytest.mark.slow
@pytest.mark.parametrize("key", NEW_ROWS, ids=_row_id)
def test_each_new_row_walks_sixty_stairs_with_its_stored_margin(key):
    rise, tread = key[1] / 100.0, key[2] / 1000.0
    x, stored = SD.STAIR_TABLE[key]
    r = SD.simulate_design(models.get(SMALL), rise, tread, SD._options(x), steps=SD.VERIFY_STEPS)
    assert SD.walk_margin(r, rise, tread, SD.VERIFY_STEPS) == pytest.approx(stored, abs=1e-3)
    assert_clean_climb(r, rise, tread, steps=SD.VERIFY_STEPS)


def test_the_command_line_refuses_a_climb_at_tread_0_30_with_exit_2_and_the_reason(tmp_path, capsys):
    from bipedlab.cli import main

    code = main(["walk", "--terrain", "stairs", "--stair-tread", "0.30", "--stair-height", "0.08",
                 "--steps", "4", "--out", str(tmp_path / "x"), "--quiet", "--no-animation"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2, err
    assert "climbs 0.11-0.12 m" in err and "no periodic held climb" in err
    assert not (tmp_path / "x").exists()  # refused before the walk



def test_a_short_climb_row_interpolates_with_a_longer_one_as_it_walks():
    """Rows of 10 and 13 values interpolate: the shorter row padded with STAIR_DESIGN's swing timing and
    starting fall (what it walks with), so the padded row's options are that row's own walk."""
    x10 = np.array(SD.STAIR_TABLE[(SMALL, 8, 362)][0])
    padded = SD._climb_row(x10, 17)
    want = {**SD._options(x10), "swing_fraction": STAIR_DESIGN["swing_fraction"],
            "descent": STAIR_DESIGN["descent"], "start_descent": STAIR_DESIGN["start_descent"],
            "start_retract": STAIR_DESIGN["start_retract"],
            "start_knee_retract": STAIR_DESIGN["start_knee_retract"]}
    assert SD._options(padded) == want
    assert len(SD._climb_row(x10, 13)) == 13 and len(SD._climb_row(padded, 17)) == 17
