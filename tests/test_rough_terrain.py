"""The planned walk over a user height function (issue 18: "the user height function the API
already has (bumps, for instance)"; Tzafestas et al. 1996 §4.3, "any anomalous surface"): a walk
over bumps checked on the simulated trajectory (impacts admissible in the local ground normal's
frame, Chevallereau et al. 2004 eq. (20), (23); the reaction in the cone in that frame; the swing
foot above the real profile), a refusal before the walk naming the step and the limit, the
terrain's options validated at the boundary, and (slow) the measured envelope sample."""

from __future__ import annotations

import re

import numpy as np
import pytest

from bipedlab import models
from bipedlab.planning import PlanRefused
from bipedlab.planning import ramps as RP
from bipedlab.planning import terrain_walk as TW

MU = 0.66
_PLANS: dict = {}


def planned(name, terrain_key, steps):
    """The plan of ``steps`` + 2 steps over ``bumps(*terrain_key)`` (cached per module)."""
    key = (name, terrain_key, steps)
    if key not in _PLANS:
        _PLANS[key] = TW.plan_terrain_walk(models.get(name), TW.bumps(*terrain_key), steps=steps + 2)
    return _PLANS[key]


def _normal_tangent(terrain, x):
    s = float(terrain.gradient(x))
    k = 1.0 / np.hypot(1.0, s)
    return np.array([-s, 1.0]) * k, np.array([1.0, s]) * k


def assert_clean_over_profile(r, model, terrain, steps, wp=None):
    """The simulated walk: ``steps`` touchdowns on the profile, every impact admissible in the
    frame of the local normal at each foot (recomputed here from the impulse and the trailing
    foot's velocity, not read from the simulator's margins), the single-support reaction in the
    cone at mu in the stance foot's local frame, no contact event, the swing foot above the
    profile sample by sample (the engine's forward kinematics against the height function)."""
    assert r.status.success and r.n_steps == steps and len(r.impacts) >= steps, r.status
    for kind in ("slip", "liftoff", "scuff", "penetration", "trip"):
        assert not r.events_of(kind), kind
    feet = np.array([i.foot for i in r.impacts])
    assert np.allclose(feet[:, 1], terrain.height(feet[:, 0]), atol=1e-4)  # touchdowns on the ground
    trailing = np.vstack([[0.0, terrain.height(0.0)], feet[:-1]])
    for imp, lead, trail in zip(r.impacts, feet, trailing, strict=True):
        n, t = _normal_tangent(terrain, lead[0])
        i_n, i_t = imp.impulse @ n, imp.impulse @ t
        assert i_n > 0.0 and abs(i_t) < MU * i_n, (lead, i_n, i_t)  # eq. (20) in the local frame
        n0, _ = _normal_tangent(terrain, trail[0])
        assert imp.trailing_foot_velocity @ n0 > 0.0, trail  # eq. (23): the trailing foot leaves
    assert r.all_impacts_admissible()
    # The reaction in single support, in the stance foot's local frame.
    ok = np.isfinite(r.reaction[:, 1])
    slopes = terrain.gradient(r.foot[ok, 0])
    k = 1.0 / np.hypot(1.0, slopes)
    fn = (r.reaction[ok, 1] - slopes * r.reaction[ok, 0]) * k
    ft = (r.reaction[ok, 0] + slopes * r.reaction[ok, 1]) * k
    assert fn.min() > 0.0 and np.all(np.abs(ft) <= MU * fn)
    # Clearance over the profile (middle 70 % of each swing), one sample at a time.
    gaps = []
    for s in range(r.n_steps):
        rows = np.flatnonzero(r.step == s)
        for i in rows[int(0.15 * rows.size) : rows.size - int(0.15 * rows.size) : 3]:
            foot = r.foot[i] + model.engine.swing_foot(r.theta[i], int(r.stance[i]))
            gaps.append(foot[1] - terrain.height(foot[0]))
    assert gaps and min(gaps) > 0.0
    if wp is not None:  # the feet land where the plan put them (computed torque tracks exactly)
        assert np.allclose(feet[:, 0], np.array(wp.stance_x[1 : steps + 1]), atol=2e-3), (
            feet[:, 0] - np.array(wp.stance_x[1 : steps + 1]))  # fmt: skip


def test_a_planned_walk_over_bumps_is_clean_on_the_simulated_trajectory():
    name, key, steps = "tzafestas-small", (0.01, 1.0, 0.5), 8
    wp = planned(name, key, steps)
    terrain = wp.terrain
    # The bumps make the local grade vary step to step (the test is not a ramp in disguise), and
    # each planned foothold is on the profile where the local grade says.
    g = np.array(wp.grades)
    assert g.max() - g.min() > 0.05
    for x, d, s in zip(wp.stance_x, wp.strides, wp.grades, strict=True):
        assert (terrain.height(x + d) - terrain.height(x)) / d == pytest.approx(s, abs=1e-9)
    M = models.get(name)
    r = RP.simulate_plan(M, wp, steps=steps)
    assert_clean_over_profile(r, M, terrain, steps, wp)
    # The control: the same plan walked on level ground is not clean over the bumps' profile
    # (the checks read the profile, not the plan).
    from dataclasses import replace

    from bipedlab.terrain import Flat

    flat = RP.simulate_plan(M, replace(wp, terrain=Flat()), steps=steps)
    with pytest.raises(AssertionError):
        assert_clean_over_profile(flat, M, terrain, steps, wp)


def test_the_planned_gait_walks_bumps_from_the_scenario():
    """The registered terrain reaches the planner through Scenario and the gait ``planned``."""
    from bipedlab.scenario import Scenario

    s = Scenario(model="tzafestas-small", terrain="bumps", steps=4,
                 terrain_options={"bump_amplitude": 0.01, "bump_wavelength": 1.0})  # fmt: skip
    assert s.gait_name() == "planned"
    t = s.terrain_object()
    xs = np.linspace(0.5, 3.0, 11)
    assert np.allclose(t.height(xs), 0.01 * (1.0 - np.cos(2.0 * np.pi * (xs - 0.5))), atol=1e-6)
    assert t.height(0.2) == 0.0
    r = s.run()
    assert r.status.success and r.n_steps == 4 and r.all_impacts_admissible()


def test_a_user_height_function_registered_for_the_planned_gait():
    from bipedlab.scenario import Scenario
    from bipedlab.terrain import HeightFunction
    from bipedlab.terrain_registry import register_terrain, unregister_terrain

    def ground(values, scenario):
        return HeightFunction(lambda x: 0.004 * np.sin(3.0 * x), -2.0, 20.0)

    register_terrain("test-undulating", ground, gaits=("planned",))
    try:
        assert Scenario(model="tzafestas-small", terrain="test-undulating").gait_name() == "planned"
    finally:
        unregister_terrain("test-undulating")


def test_too_steep_a_bump_is_refused_before_the_walk_naming_the_step_and_the_limit(tmp_path, capsys):
    from bipedlab.cli import main

    M = models.get("tzafestas-small")
    # Steepest grade 2 pi A / L = 34 %, its chord over a stride past the ramps' +18 % (D75 (ramps); at
    # A = 3 cm, L = 1 m, 19 %, the chord stays inside the wider range).
    terrain = TW.bumps(0.08, 1.5, 0.5)
    (lo, _), (hi, _) = RP.RAMP_LIMITS["tzafestas-small"]
    words = (r"step (\d+) \(stance foot at x = ([0-9.]+) m: local grade ([+-][0-9.]+)%, rise [+-][0-9.]+ m "
             r"over a stride of ([0-9.]+) m\) is beyond tzafestas-small's ramps: the limit: local grades "
             + re.escape(f"{lo:+.0%} to {hi:+.0%}, the walk-verified ramp range"))  # fmt: skip
    with pytest.raises(PlanRefused, match=words) as err:
        TW.plan_terrain_walk(M, terrain, steps=12)
    k, x, grade, d = re.search(words, str(err.value)).groups()
    # The step named is beyond the range, by the profile's own chord from that stance foot.
    chord = (terrain.height(float(x) + float(d)) - terrain.height(float(x))) / float(d)
    assert chord == pytest.approx(float(grade) / 100.0, abs=2e-4) and chord > hi
    assert int(k) > 1
    code = main(["walk", "--model", "tzafestas-small", "--terrain", "bumps", "--bump-amplitude", "0.08",
                 "--bump-wavelength", "1.5", "--steps", "6", "--no-animation", "--quiet",
                 "--out", str(tmp_path)])  # fmt: skip
    assert code == 2
    msg = capsys.readouterr().err
    assert re.search(words, msg) and "Traceback" not in msg


@pytest.mark.parametrize(
    "opts, words",
    [
        ({"bump_wavelength": -1.0}, "bump_wavelength must be a positive finite number, got -1.0"),
        ({"bump_amplitude": float("nan")}, "bump_amplitude must be a finite number, got nan"),
        ({"bump_amplitude": 0.5}, "bump_amplitude must be within"),
        ({"bump_start": float("inf")}, "bump_start must be a finite number"),
        ({"bump_seed": -2}, "bump_seed must be a nonnegative integer, got -2"),
        ({"bump_wavelenght": 1.0}, "is not an option of terrain 'bumps'"),
    ],
)
def test_bad_bump_options_are_refused_at_the_boundary(opts, words):
    from bipedlab.scenario import Scenario

    with pytest.raises(ValueError, match=re.escape(words)):
        Scenario(model="tzafestas-small", terrain="bumps", terrain_options=opts)


def test_a_ramp_setting_is_not_an_option_of_the_walk_over_bumps():
    from bipedlab.scenario import Scenario

    s = Scenario(model="tzafestas-small", terrain="bumps", steps=2, gait_options={"q_h": 0.4})
    words = "gait_options 'q_h': not options of the planned walk over terrain 'bumps' (its option there: "
    with pytest.raises(ValueError, match=re.escape(words + "start_knee)")):
        s.gait_plan(cache=False)


def test_bad_bump_options_exit_2_on_the_cli(tmp_path, capsys):
    from bipedlab.cli import main

    base = ["walk", "--model", "tzafestas-small", "--terrain", "bumps", "--no-animation", "--quiet",
            "--out", str(tmp_path)]  # fmt: skip
    for flag, value, field in (("--bump-wavelength", "-1", "bump_wavelength"),
                               ("--bump-amplitude", "nan", "bump_amplitude")):  # fmt: skip
        try:
            code = main(base + [flag, value])
        except SystemExit as exc:
            code = exc.code
        assert code == 2
        err = capsys.readouterr().err
        assert field in err and "Traceback" not in err
    with pytest.raises(ValueError, match="bump_wavelength"):
        TW.bumps(0.01, -0.5)
    with pytest.raises(ValueError, match="random profile seed"):
        TW.random_profile(1.5)


def test_the_random_profile_is_seeded_and_smooth():
    a, b, c = TW.random_profile(3), TW.random_profile(3), TW.random_profile(4)
    xs = np.linspace(-1.0, 10.0, 2001)
    assert np.array_equal(a.height(xs), b.height(xs)) and not np.allclose(a.height(xs), c.height(xs))
    assert np.all(a.height(xs[xs < 0.5]) == 0.0)
    # Its amplitudes sum to the amplitude asked, so it stays within it; smooth: the slope is
    # bounded by sum a_i 2 pi / lambda_i (the fade adds at most pi a / 2 L more).
    assert np.abs(a.height(xs)).max() <= 0.02 + 1e-12
    steepest = 0.02 * 2 * np.pi / (0.6 * 1.5) + 0.02 * np.pi / 3
    assert np.abs(np.diff(a.height(xs)) / np.diff(xs)).max() < steepest


# -- the envelope sample (D74 (rough)): measured with benchmarks/rough_envelope.py --------------
#: (model, A, L): walks 20 steps clean on CT exact (measured).
#: The small biped's 5 cm bumps of 3 m (steepest chord -10.17 %) were refused beyond the ramps'
#: -10 % until D75 (ramps) widened them; they walk since (measured 2026-12-24).
WALKS = [("tzafestas-small", 0.03, 2.0), ("tzafestas-human", 0.03, 3.0), ("tzafestas-small", 0.05, 3.0)]
#: (model, A, L, words of the refusal): refused before the walk, as measured.
REFUSED = [
    # Refused beyond the ramps' +8 % until D75 (ramps); since, at the same step for its clearance.
    ("tzafestas-human", 0.02, 1.0, r"step 2 \(.*\) has no admissible step .*binding: swing-foot clearance"),
    ("tzafestas-small", 0.02, 0.5, r"step 3 \(.*\) has no admissible step .*binding: swing-foot clearance"),
    ("tzafestas-human", 0.02, 0.5, r"step 1 \(.*\): the starting step is not admissible .*below the ground"),
]
#: (model, A, L, corners that walk 20 steps clean under the sliding mode at 45 %; the others fail).
CORNER_WALKS = [
    ("tzafestas-small", 0.02, 2.0, ("heavy", "light", "torso-heavy", "torso-light")),
    ("tzafestas-small", 0.03, 2.0, ("heavy", "light", "torso-heavy")),
    ("tzafestas-human", 0.02, 1.5, ("heavy", "light", "torso-heavy")),
]


@pytest.mark.slow
@pytest.mark.parametrize("name, A, L", WALKS)
def test_envelope_sample_walks(name, A, L):
    wp = planned(name, (A, L, 0.5), 20)
    M = models.get(name)
    assert_clean_over_profile(RP.simulate_plan(M, wp, steps=20), M, wp.terrain, 20, wp)


@pytest.mark.slow
@pytest.mark.parametrize("name, A, L, words", REFUSED)
def test_envelope_sample_refused(name, A, L, words):
    with pytest.raises(PlanRefused, match=words):
        planned(name, (A, L, 0.5), 20)


@pytest.mark.slow
@pytest.mark.parametrize("name, A, L, walks", CORNER_WALKS)
def test_envelope_sample_under_sliding_mode_on_the_corners(name, A, L, walks):
    """Each 45 % corner walks where measured (checked on the trajectory) and fails where not."""
    from bipedlab.gaits.stair_envelope import CORNERS, corner_plant

    wp = planned(name, (A, L, 0.5), 20)
    M = models.get(name)
    for corner in CORNERS:
        r = RP.simulate_plan(M, wp, plant=corner_plant(M, corner), smc=True, steps=20)
        if corner in walks:
            assert_clean_over_profile(r, M, wp.terrain, 20)
        else:
            assert not RP.clean(r, 20), corner


@pytest.mark.slow
def test_random_profiles_walk_or_are_refused_as_measured():
    """Seeded random profiles (three sines summing to 2 cm, wavelengths 0.9-2.4 m): the human-sized
    biped walks seed 1 on CT exact and all four corners; the small biped's seed 1 is refused."""
    from bipedlab.gaits.stair_envelope import CORNERS, corner_plant

    M = models.get("tzafestas-human")
    terrain = TW.random_profile(1, 0.02, 1.5)
    wp = TW.plan_terrain_walk(M, terrain, steps=22)
    assert_clean_over_profile(RP.simulate_plan(M, wp, steps=20), M, terrain, 20, wp)
    for corner in CORNERS:
        r = RP.simulate_plan(M, wp, plant=corner_plant(M, corner), smc=True, steps=20)
        assert_clean_over_profile(r, M, terrain, 20)
    with pytest.raises(PlanRefused, match=r"step 8 \(.*\) has no admissible step"):
        TW.plan_terrain_walk(models.get("tzafestas-small"), terrain, steps=22)


def test_bumps_the_height_table_cannot_resolve_are_refused_naming_the_wavelength():
    # at 1e-6 m a 1 mm table reads level ground: the "bumps" walked exit 0 as a flat walk (D113)
    with pytest.raises(ValueError, match=r"bump_wavelength must be at least 0\.02 m .*got 1e-06"):
        TW.bumps(0.01, 1e-6)
    assert TW.bumps(0.01, 0.02) is not None  # 20 samples a wavelength: tabulated
    with pytest.raises(ValueError, match=r"bump_wavelength must be at least 0\.02 m .*its shortest sine"):
        TW.random_profile(3, 0.01, 0.0125)  # its sines 0.6-1.6 x 0.0125 m: the shortest below 0.02 m
    assert TW.random_profile(3, 0.01, 0.034) is not None  # every sine at least 0.6 x 0.034 > 0.02 m
