"""Ramps of +-5 % for both 5-link bipeds (issue 18): 20-step walks of the planner's ramp gait checked
on the simulated trajectory (impacts in the ramp's frame, Chevallereau et al. 2004 eq. (20), (23);
no slip, lift-off or scuff; the swing foot above the ramp), under computed torque on the exact
model and the sliding mode on Table III's 45 % corners; refusals beyond the walk-verified range
naming the limit; the CLI's exit codes."""

from __future__ import annotations

import re

import numpy as np
import pytest

from bipedlab import models
from bipedlab.planning import PlanRefused
from bipedlab.planning import ramps as RP
from bipedlab.planning.walk import plan_slope_walk

BIPEDS = ("tzafestas-small", "tzafestas-human")
CORNERS = ("heavy", "light", "torso-heavy", "torso-light")
_PLANS: dict = {}


def planned(name, slope, steps=20):
    key = (name, slope, steps)
    if key not in _PLANS:
        _PLANS[key] = plan_slope_walk(models.get(name), slope, steps=steps + 2)
    return _PLANS[key]


def walk(name, slope, corner=None, steps=20):
    from bipedlab.gaits.stair_envelope import corner_plant

    M = models.get(name)
    plant = M if corner is None else corner_plant(M, corner)
    return RP.simulate_plan(M, planned(name, slope, steps), plant=plant, smc=corner is not None, steps=steps)


def _clearance_sample_by_sample(r, model, terrain):
    """Swing-foot height above the ramp through each step's middle 70 %, one sample at a time by
    the engine's forward kinematics (independent of ramps.swing_clearance's vectorised rows)."""
    out = []
    for k in range(r.n_steps):
        rows = np.flatnonzero(r.step == k)
        if rows.size < 10:
            continue
        for i in range(rows[0] + int(0.15 * rows.size), rows[-1] - int(0.15 * rows.size), 3):
            foot = r.foot[i] + model.engine.swing_foot(r.theta[i], int(r.stance[i]))
            out.append(foot[1] - terrain.height(foot[0]))
    return np.array(out)


def assert_clean_ramp_walk(r, name, slope, steps=20):
    from bipedlab.terrain import Slope

    M = models.get(name)
    assert r.status.success and r.n_steps == steps and len(r.impacts) >= steps, r.status
    # Every impact admissible in the ramp's frame, with every margin of eq. (20), (23) positive.
    assert r.all_impacts_admissible()
    assert all(min(i.margins) > 0.0 for i in r.impacts), [min(i.margins) for i in r.impacts]
    for kind in ("slip", "liftoff", "scuff", "penetration", "trip"):
        assert not r.events_of(kind), kind
    # Independently of the monitors: the reaction in the ramp's frame inside the cone at mu and
    # pushing (the monitors' own frame is D29's; here the rotation is done by hand).
    n = np.array([-slope, 1.0]) / np.hypot(slope, 1.0)
    t = np.array([1.0, slope]) / np.hypot(slope, 1.0)
    ok = np.isfinite(r.reaction[:, 1])
    fn, ft = r.reaction[ok] @ n, r.reaction[ok] @ t
    assert fn.min() > 0.0 and np.all(np.abs(ft) <= 0.66 * fn)
    gap = _clearance_sample_by_sample(r, M, Slope(slope))
    assert gap.size and gap.min() > 0.0
    # Each touchdown on the ramp, ahead of the last, one stride further up or down it.
    feet = np.array([i.foot for i in r.impacts])
    assert np.allclose(feet[:, 1], slope * feet[:, 0], atol=1e-6)
    assert np.all(np.diff(feet[:, 0]) > 0.0)
    assert np.all(np.sign(np.diff(feet[:, 1])) == np.sign(slope))
    # And the margin the designs were searched on agrees that the walk is clean.
    assert RP.ramp_margin(r, slope, steps) > 0.0 and RP.clean(r, steps)


@pytest.mark.parametrize("name", BIPEDS)
@pytest.mark.parametrize("slope", (-0.05, 0.05))
def test_plus_minus_five_percent_under_computed_torque(name, slope):
    assert_clean_ramp_walk(walk(name, slope), name, slope)


@pytest.mark.parametrize("name, slope, corner", [("tzafestas-small", 0.05, "torso-heavy"),
                                                  ("tzafestas-human", -0.05, "heavy")])  # fmt: skip
def test_five_percent_under_sliding_mode_on_a_corner(name, slope, corner):
    assert_clean_ramp_walk(walk(name, slope, corner), name, slope)


@pytest.mark.slow
@pytest.mark.parametrize("name", BIPEDS)
@pytest.mark.parametrize("slope", (-0.05, 0.05))
@pytest.mark.parametrize("corner", CORNERS)
def test_plus_minus_five_percent_corner_grid(name, slope, corner):
    """Every corner where the table says it walks; where it says not, that it does not."""
    r = walk(name, slope, corner)
    if corner in RP.walks_on(name, slope):
        assert_clean_ramp_walk(r, name, slope)
    else:
        assert not RP.clean(r, 20) and RP.ramp_margin(r, slope, 20) <= 0.0


def test_the_margin_goes_negative_with_the_walk():
    """ramp_margin is positive on a clean walk and not on the same plan walked at a friction the
    reaction leaves (mu = 0.1 < the ~0.2 a ramp walk uses): the slip recorded, the margin < 0."""
    wp = planned("tzafestas-small", -0.05)
    M = models.get("tzafestas-small")
    slick = RP.simulate_plan(M, wp, steps=20, mu=0.1)
    assert slick.events_of("slip") and not RP.clean(slick, 20)
    assert RP.ramp_margin(slick, -0.05, 20, mu=0.1) < 0.0


def test_settings_interpolate_between_whole_percents():
    name = "tzafestas-small"
    a, b = RP.vector_of(RP.ramp_settings(name, 0.04)), RP.vector_of(RP.ramp_settings(name, 0.05))
    mid = RP.vector_of(RP.ramp_settings(name, 0.045))
    assert np.allclose(mid, 0.5 * (a + b))
    assert RP.ramp_settings(name, 1.0) is None


@pytest.mark.parametrize("name", BIPEDS)
def test_a_ramp_beyond_the_range_is_refused_naming_the_limit(name):
    (lo, _), (hi, why) = RP.RAMP_LIMITS[name]
    assert lo < -0.05 and hi > 0.05  # the +-5 % of issue 18 inside
    M = models.get(name)
    words = re.escape(f"slope {hi + 0.01:+.3f} is beyond {name}'s ramps at mu = 0.66 (walk-verified "
                      f"{lo:+.2f} to {hi:+.2f}: 20 steps under CT on the exact model; beyond: ")
    with pytest.raises(PlanRefused, match=words):
        plan_slope_walk(M, round(hi + 0.01, 3), steps=5)
    with pytest.raises(PlanRefused, match=re.escape(f"slope {lo - 0.01:+.3f} is beyond")):
        plan_slope_walk(M, round(lo - 0.01, 3), steps=5)


@pytest.mark.parametrize("name", BIPEDS)
def test_cli_walks_inside_and_refuses_outside(name, tmp_path, capsys):
    from bipedlab.cli import main

    (lo, _), (hi, _) = RP.RAMP_LIMITS[name]
    base = ["walk", "--model", name, "--terrain", "slope", "--steps", "6", "--no-animation", "--quiet"]
    assert main(base + ["--slope", "0.05", "--out", str(tmp_path / "in")]) == 0
    try:
        code = main(base + ["--slope", f"{hi + 0.01:.2f}", "--out", str(tmp_path / "out")])
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert "is beyond" in err and "walk-verified" in err and "Traceback" not in err


@pytest.mark.slow
@pytest.mark.parametrize("name", BIPEDS)
def test_the_slope_envelope_is_walk_verified_both_ways(name):
    """Every tabulated grade (the envelope's full form): CT exact walks 20 clean steps, and each
    45 % corner walks exactly where RAMP_DESIGNS says it does (and fails where it says not)."""
    from bipedlab.studies.terrain_envelope import slope_verified, verified_slopes

    grades = verified_slopes(name, quick=False)
    (lo, _), (hi, _) = RP.RAMP_LIMITS[name]
    assert grades[0] == pytest.approx(lo) and grades[-1] == pytest.approx(hi)
    assert np.allclose(np.diff(grades), 0.01)  # every whole percent between: no gap
    for s in grades:
        got = slope_verified(name, s)
        assert got["CT exact"][0], (s, got)
        for corner in CORNERS:
            assert got[f"SMC {corner}"][0] == (corner in RP.walks_on(name, s)), (s, corner, got)


# -- beyond +-10 % (issue 18's feasible region "of slope", D75 (ramps)) ------------------------------
#: The grades tabulated since the continuation went past +-10 % (the human biped's past +8 %).
_BEFORE = {"tzafestas-small": (-0.10, 0.10), "tzafestas-human": (-0.10, 0.08)}


def new_grades(name):
    lo, hi = _BEFORE[name]
    return [g for g in RP.tabulated(name) if g < lo - 1e-9 or g > hi + 1e-9]


def test_the_range_is_wider_than_the_searched_one_and_each_end_says_what_binds():
    """Each biped's range reaches past where the work used to stop, and each end's words are a
    measured reason (the quantity that binds and its value), not where the search stopped."""
    for name in BIPEDS:
        (lo, why_lo), (hi, why_hi) = RP.RAMP_LIMITS[name]
        assert RP.tabulated(name)[0] == pytest.approx(lo) and RP.tabulated(name)[-1] == pytest.approx(hi)
        assert new_grades(name), name
        for why in (why_lo, why_hi):
            assert "not searched" not in why and re.search(r"[-+]?\d+\.\d+", why), why
            assert "necessary" in why, why  # beside the necessary condition's verdict there


def _steepest_quick():
    """The new grade checked in CI: the small biped's lowest (its descent is the cheapest plan)."""
    return "tzafestas-small", RP.tabulated("tzafestas-small")[0]


def test_the_steepest_descent_walks_clean_under_computed_torque():
    name, slope = _steepest_quick()
    assert slope < -0.10
    assert_clean_ramp_walk(walk(name, slope), name, slope)


def test_the_human_climb_past_eight_percent_starts_and_walks():
    """+9 %: refused before (no starting step from the upright posture reached the first
    foothold); the continuation's secant predictor found settings whose start does."""
    name = "tzafestas-human"
    assert 0.09 in [round(g, 2) for g in RP.tabulated(name)]
    assert_clean_ramp_walk(walk(name, 0.09), name, 0.09)


@pytest.mark.slow
@pytest.mark.parametrize("name, slope", [(n, g) for n in BIPEDS for g in new_grades(n)])
def test_the_new_grades_walk_as_tabulated(name, slope):
    """CT exact 20 clean steps at every new grade, and each 45 % corner exactly as the table says."""
    from bipedlab.studies.terrain_envelope import slope_verified

    assert_clean_ramp_walk(walk(name, slope), name, slope)
    got = slope_verified(name, slope)
    for corner in CORNERS:
        assert got[f"SMC {corner}"][0] == (corner in RP.walks_on(name, slope)), (slope, corner, got)


@pytest.mark.parametrize("name", BIPEDS)
@pytest.mark.parametrize("side", (0, 1))
def test_beyond_the_new_limit_the_refusal_names_the_measured_reason(name, side):
    """A grade half a percent past each end is refused with that end's reason; and the best
    settings found at the next whole percent (RAMP_BEYOND) fail there as the reason says: the
    planner refuses them naming the binding constraint, or the walk is not clean."""
    limit, why = RP.RAMP_LIMITS[name][side]
    sign = 1 if side else -1
    M = models.get(name)
    with pytest.raises(PlanRefused, match=re.escape(f"beyond: {why}")):
        plan_slope_walk(M, round(limit + sign * 0.005, 4), steps=5)
    pct = int(round(100 * limit)) + sign
    settings = RP.settings_of(RP.RAMP_BEYOND[(name, pct)])
    words = RP.refusal(M, pct / 100.0, settings)
    if words is not None:
        binds = re.search(r"binding: (.+), margin", words) or re.search(r"(no touchdown posture)", words)
        assert binds and binds.group(1) in why, (words, why)
    else:
        got = RP.case_margins(M, pct / 100.0, settings, steps=20, which=RP.cases(M)[:1])
        m, ok, r = got["CT exact"]
        assert not (ok and m > 0.0)
        assert RP.binding(r, pct / 100.0).rsplit(" ", 1)[0] in why, (RP.binding(r, pct / 100.0), why)


@pytest.mark.parametrize("slope", (-0.05, 0.05))
def test_a_model_file_walks_its_bases_ramp_settings_planned_for_itself(slope, restore_registries):
    """A biped of one's own (examples/models/heavy-torso-small.toml, the torso 5 % heavier) walks the ramp
    gait with its base's tabulated settings, each step planned for its own dynamics: 20 steps clean, as the
    catalogue biped's are checked."""
    from pathlib import Path

    own = models.load(Path(__file__).parents[1] / "examples" / "models" / "heavy-torso-small.toml")
    assert models.base_of(own.name) == "tzafestas-small" and own != models.get("tzafestas-small")
    r = walk(own.name, slope)
    assert_clean_ramp_walk(r, own.name, slope)
    assert r.model.torso.mass == own.torso.mass  # the walk is the file model's, not its base's
