"""Descents of tzafestas-human and the small biped's other treads (issue 18): the tabulated held-touchdown
designs walk down, checked on the simulated trajectory; every new row's 60-step verification is
recomputed; rises and treads beyond the table are refused naming what is tabulated."""

import numpy as np
import pytest

import stair_checks
from bipedlab import Scenario, models
from bipedlab.cli import main
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE
from bipedlab.terrain import Staircase

HUMAN, HUMAN_TREAD = "tzafestas-human", 0.533
MU = 0.66
VIOLATIONS = ("SLIP", "LIFTOFF", "SCUFF", "PENETRATION", "TRIP", "INADMISSIBLE_IMPACT")
#: The rows this work added: the human's descents and the small biped's treads other than 0.362 m.
NEW_ROWS = sorted(k for k in SD.STAIR_TABLE
                  if (k[0] == HUMAN and k[1] < 0) or (k[0] == "tzafestas-small" and k[2] in (300, 420)
                                                     and (k[1] < 0 or k[2] == 300)))  # fmt: skip


def _row_id(key):
    return f"{key[0]}:{key[1]}cm:{key[2]}mm"


def _walk(name, rise, tread, steps=20):
    s = Scenario(model=name, terrain="stairs", stair_height=rise, stair_tread=tread, stair_count=steps + 2,
                 steps=steps)  # fmt: skip
    assert s.gait_name() == "tzafestas-stairs"
    return s.run(contact="record")  # every violation logged, none ends the walk


def check_descent(r, name, rise, tread, steps=20):
    """Every step one stair down as designed, on the simulated trajectory (not on the design).

    Impacts: Chevallereau et al. 2004, eq. (20), (23) recomputed from the recorded impulse (upward,
    inside the cone at mu) and the trailing foot's velocity (lifting off); single support: the
    recorded reaction upward and inside the cone; no contact event; each foot on its own tread 2 cm
    clear of the riser and the nose; the swing foot, placed from the recorded angles, never below
    the staircase; the torso vertical at every touchdown (Tzafestas et al. 1996, §4.3 (ii)).
    """
    model = models.get(name)
    assert r.status.name == "COMPLETED_STEPS" and r.n_steps == steps, r.status
    assert [i.step_height for i in r.impacts] == pytest.approx([rise] * steps, abs=1e-9)
    assert [i.foot[1] for i in r.impacts] == pytest.approx(list(rise * np.arange(1, steps + 1)), abs=1e-9)
    assert not any(r.events_of(k) for k in VIOLATIONS)
    imp = np.array([i.impulse for i in r.impacts])
    cone = np.minimum(imp[:, 0] + MU * imp[:, 1], -imp[:, 0] + MU * imp[:, 1])
    lift = np.array([i.trailing_foot_velocity[1] for i in r.impacts])
    assert np.all(imp[:, 1] > 0.0) and np.all(cone > 0.0) and np.all(lift > 0.0)
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    ok = np.isfinite(fn)
    assert np.all(fn[ok] > 0.0) and np.all(np.abs(ft[ok]) < MU * fn[ok])
    edges = 0.2 + tread * np.arange(steps)
    x = np.array([i.foot[0] for i in r.impacts])
    assert np.all(x > edges + 0.02) and np.all(x < edges + tread - 0.02)
    stairs = Staircase(rises=(rise,) * steps, tread=tread, start=0.2)
    gap = [r.foot[k][1] + model.swing_foot(r.theta[k], int(r.stance[k]))[1]
           - stairs.height(r.foot[k][0] + model.swing_foot(r.theta[k], int(r.stance[k]))[0])
           for k in range(0, len(r.t), 5) if r.step[k] < steps]  # fmt: skip
    assert min(gap) > -1e-6, min(gap)
    assert max(abs(i.theta[2]) for i in r.impacts) < 0.01  # torso vertical at touchdown
    # a held touchdown lands where designed: the stride is the tread
    assert [i.step_length for i in r.impacts[1:]] == pytest.approx([tread] * (steps - 1), abs=1e-4)


def _human_down():
    return SD.tabulated(HUMAN, HUMAN_TREAD, -1)


def test_the_human_descends_twenty_stairs_cleanly_on_the_simulated_trajectory():
    """The shallowest tabulated human descent and -0.02 m (the README's), CT lambda = 150, exact model."""
    for rise in sorted({-0.02, _human_down()[-1]}):
        check_descent(_walk(HUMAN, rise, HUMAN_TREAD), HUMAN, rise, HUMAN_TREAD)


def test_the_human_s_deepest_descent_walks_twenty_stairs_cleanly():
    rise = _human_down()[0]
    check_descent(_walk(HUMAN, rise, HUMAN_TREAD), HUMAN, rise, HUMAN_TREAD)


@pytest.mark.slow
def test_the_human_s_descent_grid_walks_every_tabulated_rise_and_midpoint():
    down = _human_down()
    assert np.allclose(np.diff(down), 0.01)  # whole centimetres, no gap
    grid = sorted(down + [round(0.5 * (a + b), 4) for a, b in zip(down[:-1], down[1:], strict=True)])
    assert len(grid) >= 8
    for rise in grid:
        check_descent(_walk(HUMAN, rise, HUMAN_TREAD), HUMAN, rise, HUMAN_TREAD)


@pytest.mark.slow
@pytest.mark.parametrize("key", NEW_ROWS, ids=_row_id)
def test_every_new_row_still_scores_its_stored_60_step_margin(key):
    """The generator's verification walk recomputed (CT, exact model, 60 steps, clean)."""
    name, cm, mm = key
    x, margin = SD.STAIR_TABLE[key]
    rise, tread = cm / 100.0, mm / 1000.0
    r = SD.simulate_design(models.get(name), rise, tread, SD._options(x, rise), steps=SD.VERIFY_STEPS)
    m = SD.walk_margin(r, rise, tread, SD.VERIFY_STEPS)
    assert m == pytest.approx(margin, abs=1e-4) and m > 0.0 and SD.clean(r, rise), key


def test_new_rows_are_in_the_table_and_have_their_45_percent_corners_measured():
    assert any(k[0] == HUMAN and k[1] < 0 for k in NEW_ROWS)
    for key in NEW_ROWS:
        assert key in SE.REGION_45, key
        assert set(SE.REGION_45[key]) <= set(SE.CORNERS)


@pytest.mark.slow
@pytest.mark.parametrize("key", NEW_ROWS, ids=_row_id)
def test_the_new_rows_45_percent_corners_are_exactly_what_walks(key):
    """REGION_45 is measured, both ways: a corner it names walks 20 steps clean (SMC, Table III's
    bounds), one it leaves out does not."""
    name, cm, mm = key
    rise, tread = cm / 100.0, mm / 1000.0
    opts = SD.stair_design(name, rise, tread)
    stair_checks.assert_corners_as_claimed(name, rise, tread, opts, SE.REGION_45[key])


def test_a_human_descent_beyond_the_table_is_refused_with_the_measured_reason():
    deepest = _human_down()[0]
    with pytest.raises(ValueError) as e:
        SD.stair_design(HUMAN, deepest - 0.01, HUMAN_TREAD)
    words = str(e.value)
    # from level ground (the held rows within 1 cm, D77 (humannear))
    assert f"descends 0 to {deepest:.2f} m at tread {HUMAN_TREAD} m" in words
    assert SD.DESCENT_LIMIT[(HUMAN, 533)] in words


@pytest.mark.parametrize("tread, mm", [(0.42, 420), (0.30, 300)])
def test_a_descent_beyond_another_tread_s_table_is_refused_with_the_measured_reason(tread, mm):
    down = SD.tabulated("tzafestas-small", tread, -1)
    with pytest.raises(ValueError) as e:
        SD.stair_design("tzafestas-small", down[0] - 0.01, tread)
    span = f"{down[0]:.2f} m" if len(down) == 1 else f"{down[-1]:.2f} to {down[0]:.2f} m"  # one row: no range
    assert f"descends {span} at tread {tread:g} m" in str(e.value)
    assert SD.DESCENT_LIMIT[("tzafestas-small", mm)] in str(e.value)


def test_the_small_biped_descends_another_tread_cleanly():
    """Tread 0.42 m, its deepest descent, and 0.30 m, its only one: 20 steps checked on the trajectory."""
    for tread in (0.42, 0.30):
        rise = SD.tabulated("tzafestas-small", tread, -1)[0]
        check_descent(_walk("tzafestas-small", rise, tread), "tzafestas-small", rise, tread)


def test_a_tread_without_designs_is_refused_naming_the_tabulated_treads():
    with pytest.raises(ValueError) as e:
        SD.stair_design("tzafestas-small", -0.02, 0.25)
    words = str(e.value)
    assert "no stair design is tabulated at tread 0.25 m" in words
    for mm in sorted({k[2] for k in SD.STAIR_TABLE if k[0] == "tzafestas-small" and k[2] != 250}):
        assert f"tread {mm / 1000.0:g} m" in words, mm


def test_a_scenario_takes_the_model_s_own_tread_unless_given():
    assert Scenario(model=HUMAN, terrain="stairs").stair_tread == HUMAN_TREAD
    assert Scenario(terrain="stairs").stair_tread == 0.362  # Tzafestas §4.3's
    assert Scenario(model=HUMAN, terrain="stairs", stair_tread=0.5).stair_tread == 0.5
    # replace keeps the resolved tread, as it keeps the resolved controller; "auto" resolves again
    small = Scenario(terrain="stairs")
    assert small.replace(model=HUMAN).stair_tread == 0.362
    assert small.replace(model=HUMAN, stair_tread="auto").stair_tread == HUMAN_TREAD


@pytest.mark.usefixtures("figures_unwritten")
def test_the_command_line_walks_the_human_down_exit_0(tmp_path, capsys):
    # No --stair-tread: the human's own tread (0.533 m), not the small biped's 0.362 m.
    code = main(["walk", "--model", HUMAN, "--terrain", "stairs", "--stair-height", "-0.02",
                 "--steps", "20", "--out", str(tmp_path / "x"), "--quiet", "--no-animation"])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    import json

    summary = json.loads((tmp_path / "x" / "summary.json").read_text())
    assert summary["status"] == "completed_steps" and summary["steps"] == 20
    assert summary["all_impacts_admissible"]
