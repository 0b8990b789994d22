"""tzafestas-small below the table's deepest descent row (-0.07 m, tread 0.362 m): D85 and D92 (crouch).

D85: continued from the -0.07 m row with the stance knee kept on the periodic step's stance rate
(``benchmarks/stair_designs.py --deep``), the periodic step walks clean to -0.085 m; the starting step
from the upright posture yields its stance knee from straight and unloads the stance foot the deeper it
goes, and the first steady step scuffs the upper tread's edge. D92: the row at -0.075 m
(``DEEP_DESCENTS``) starts crouched (the starting posture's stance knee bent,
:func:`~bipedlab.gaits.tzafestas.crouched_posture`) and paces its re-anchored steps by the ratio of the
cycle's stance rate to the arrival's to the power 1.5 (``pace_gain``): the starting step from standing
arrives at 1.7 rad/s against the cycle's 2.3, and paced in proportion (D44) the first steady step's swing
comes down on the upper tread's edge. Each claim is checked on simulated walks.
"""

import math

import numpy as np
import pytest

import stair_checks
from bipedlab import cli, models
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import tzafestas as TZ

SMALL, TREAD = "tzafestas-small", 0.362
ROWS = SD.DEEP_DESCENTS[(SMALL, 362)]
DEEPEST = min(ROWS)
#: The searches' best designs (DESCENT_SEARCHED and the starting push, rounded to 4 decimals, D85):
#: -0.075 m on the 20-step walk and 3 steps on the periodic step (its 60-step walk: one 0.3 mm scuff);
#: -0.08 m to -0.09 m on the periodic step alone, each continued from the one before.
DEEP = {
    -0.075: (0.1257, 0.4948, 0.4489, 0.7914, 1.2485, 0.4225, 1.4135, 0.9285, 0.3076, 0.6375),
    -0.08: (0.1389, 0.4939, 0.4548, 0.8176, 1.2605, 0.4245, 1.4107, 0.9786, 0.3151, 0.6225),
    -0.085: (0.1495, 0.4934, 0.4595, 0.8191, 1.3121, 0.4267, 1.4107, 1.0198, 0.3166, 0.6205),
    -0.09: (0.149, 0.5006, 0.4615, 0.8198, 1.3068, 0.4242, 1.4104, 1.0594, 0.3154, 0.6216),
}


def _design(rise):
    if rise == -0.07:
        return SD.STAIR_TABLE[SD._key(SMALL, rise, TREAD)][0]
    return DEEP[rise]


def _starting_step(r):
    """The least normal force (N) under the stance foot through the starting step of the walk ``r``."""
    fn = r.reaction[:, 1]
    first = np.isfinite(fn) & (r.t < r.impacts[0].time)
    return float(fn[first].min())


def _starting_step_least_load(rise):
    """The least normal force (N) under the stance foot through the starting step, and the walk."""
    r = SD.simulate_design(models.get(SMALL), rise, TREAD, SD._options(_design(rise), rise), steps=3)
    return _starting_step(r), r


# -- the crouched posture (D92) -------------------------------------------------------------------------
def _com_by_hand(model, theta):
    """The centre of mass and the swing foot from the segments' lengths, masses and centres (the stance
    foot at the origin, each angle from the vertical; the stance leg and torso point up from their lower
    ends, the swing leg down from its upper ends, a positive angle its far end forward), independently of
    the engine (Tzafestas et al. 1996 eq. (1), (3))."""
    (shank, thigh), (shank_b, thigh_b) = model.legs
    torso = model.torso
    t1, t2, t3, t4, t5 = theta
    up = lambda a: np.array([math.sin(a), math.cos(a)])  # noqa: E731
    down = lambda a: np.array([math.sin(a), -math.cos(a)])  # noqa: E731
    knee = shank.length * up(t1)
    hip = knee + thigh.length * up(t2)
    parts = [(shank.mass, shank.com * up(t1)), (thigh.mass, knee + thigh.com * up(t2))]
    swing_knee = hip + thigh_b.length * down(t4)
    parts += [(thigh_b.mass, hip + (thigh_b.length - thigh_b.com) * down(t4)),
              (shank_b.mass, swing_knee + (shank_b.length - shank_b.com) * down(t5)),
              (torso.mass, hip + torso.com * up(t3))]
    m = sum(p[0] for p in parts)
    return sum(p[0] * p[1] for p in parts) / m, swing_knee + shank_b.length * down(t5)


def test_the_crouched_posture_stands_with_its_centre_of_mass_over_the_foot():
    """The starting posture's static check, recomputed by hand: the stance knee bent by the crouch, the
    centre of mass over the stance foot, the swing foot above the tread; the engine's kinematics agree."""
    M = models.get(SMALL)
    for crouch in (0.15, 0.5, 1.0):
        th = TZ.crouched_posture(M, crouch, 1.41)
        assert th[0] - th[1] == pytest.approx(crouch, abs=1e-12) and th[2] == th[3] == 0.0
        com, foot = _com_by_hand(M, th)
        assert abs(com[0]) < 1e-6 and com[1] == pytest.approx(M.engine.points(th)["com"][1], abs=1e-9)
        assert foot[1] == pytest.approx(M.engine.points(th)["swing_foot"][1], abs=1e-9)
        assert foot[1] > TZ.START_FOOT_CLEARANCE
        assert TZ.check_start_posture(M, th)["stance_knee"] == pytest.approx(crouch, abs=1e-12)


def test_a_posture_that_does_not_stand_is_refused_naming_why():
    M = models.get(SMALL)
    with pytest.raises(ValueError, match="start_crouch must be at most"):
        TZ.crouched_posture(M, 1.7, 1.41)
    with pytest.raises(ValueError, match="start_crouch"):
        TZ.crouched_posture(M, -0.1, 1.41)
    with pytest.raises(ValueError, match="the stance knee is bent -0.1000 rad"):  # hyperextended
        TZ.check_start_posture(M, [0.0, 0.1, 0.0, 0.0, -1.0])
    with pytest.raises(ValueError, match="the centre of mass is .* mm from over the stance foot"):
        TZ.check_start_posture(M, [0.1, 0.1, 0.0, 0.0, -1.0])
    with pytest.raises(ValueError, match="the swing foot is .* mm above the tread"):  # a straight swing leg
        TZ.crouched_posture(M, 0.3, 0.0)


def test_an_upright_start_and_every_tabulated_descent_are_as_before():
    """start_crouch 0 is Fig. 8's upright posture, bit for bit, and no tabulated descent row (nor the
    plans made from them: the mixed staircases' included) carries a crouch or a pacing gain."""
    M = models.get(SMALL)
    o = SD._options(SD.STAIR_TABLE[SD._key(SMALL, -0.07, TREAD)][0], -0.07)
    a = TZ.descent_gait(M, -0.07, tread=TREAD, **o)
    b = TZ.descent_gait(M, -0.07, tread=TREAD, **o, start_crouch=0.0)
    assert a.theta0.tolist() == b.theta0.tolist() == [0.0, 0.0, 0.0, 0.0, -o["start_knee"]]
    for ta, tb in zip(a.reference.tables, b.reference.tables, strict=True):
        assert np.array_equal(ta.knots, tb.knots) and np.array_equal(ta.coefficients, tb.coefficients)
    for h in SD.tabulated(SMALL, TREAD, -1):
        opts = SD.stair_design(SMALL, h, TREAD)
        assert SD.DESCENT_CROUCH not in opts and SD.DESCENT_PACE not in opts


# -- the deepest row, walked (D92) ------------------------------------------------------------------------
def test_the_deepest_row_walks_20_stairs_on_the_trajectory_from_its_crouched_start():
    """The CLI's path (Scenario) at the deepest row: every touchdown one stair down 2 cm inside its tread,
    every impact admissible, the reaction in the cone, no contact event, the swing foot over the staircase
    and 5 mm over the stance tread's nose; the start's posture passes its static check and its stance foot
    stays loaded (a tenth of the weight at least: D85's upright start left 1.5 N of its 292 N at -0.08 m)."""
    r = stair_checks.scenario_walk(SMALL, DEEPEST, 20)
    stair_checks.assert_clean_flight(r, DEEPEST, 20, TREAD, models.get(SMALL), SD.MU)
    assert SD.nose_clearance(r, TREAD) >= SD.NOSE_CLEARANCE
    o = SD.stair_design(SMALL, DEEPEST, TREAD)
    th0 = r.theta[0]
    assert o[SD.DESCENT_CROUCH] > 0.0 and th0[0] - th0[1] == pytest.approx(o[SD.DESCENT_CROUCH], abs=1e-9)
    TZ.check_start_posture(models.get(SMALL), th0)
    assert _starting_step(r) > 0.1 * r.total_mass * r.gravity


def _deepest_with(index, value, steps=3):
    """The deepest row with its value ``index`` replaced, walked ``steps`` stairs."""
    row = list(ROWS[DEEPEST][0])
    row[index] = value
    return SD.simulate_design(models.get(SMALL), DEEPEST, TREAD, SD._options(row, DEEPEST), steps=steps)


def test_paced_in_proportion_the_first_steady_step_comes_down_short():
    """Without the row's pacing gain (1, the table's D44 pacing) the deepest row's first steady step scuffs
    the upper tread's edge and lands on its own tread, and the walk does not make its third stair."""
    r = _deepest_with(11, 1.0)
    assert [e.step for e in r.events_of("scuff")][:1] == [1]
    assert len(r.impacts) < 3 or abs(r.impacts[1].foot[1] - 2 * DEEPEST) > 1e-6


def test_from_the_upright_posture_the_starting_step_lifts_the_stance_foot_off():
    """Without the row's crouch (0: Fig. 8's upright posture) the deepest row's starting step unloads the
    stance foot to a lift-off (the crouched start's least normal force is above a tenth of the weight)."""
    r = _deepest_with(10, 0.0)
    assert _starting_step(r) < 0.0 and [e.step for e in r.events_of("liftoff")][:1] == [0]
    assert _starting_step(_deepest_with(10, ROWS[DEEPEST][0][10])) > 0.1 * r.total_mass * r.gravity


# -- beyond it: refused, naming what binds ----------------------------------------------------------------
@pytest.mark.parametrize("rise", [-0.085, -0.10])
def test_a_descent_below_the_rows_is_refused_naming_what_binds(rise):
    with pytest.raises(ValueError) as e:
        SD.stair_design(SMALL, rise, TREAD)
    words = str(e.value)
    assert f"descends 0 to {DEEPEST:g} m at tread 0.362 m" in words
    assert SD.DESCENT_LIMIT[(SMALL, 362)] in words


def test_a_mixed_staircase_keeps_the_table_s_end_naming_why():
    """The rows below -0.07 m are for a flight walked from standing: a mixed plan's lookup (bands=False,
    branches=False) refuses them, naming it, and its range stays the table's."""
    for kw in ({"bands": False}, {"branches": False}):
        with pytest.raises(ValueError, match="only a uniform flight descends") as e:
            SD.stair_design(SMALL, DEEPEST, TREAD, **kw)
        assert "descends 0 to -0.07 m at tread 0.362 m" in str(e.value)


#: The best of D92's ten searches at -0.085 m (from the -0.08 m row; 12 values, as DEEP_DESCENTS' rows),
#: and the best of the searches that slip in the starting step.
BEST_085 = (0.1382, 0.5015, 0.4667, 0.8209, 1.3539, 0.4289, 1.4227, 1.0187, 0.3167, 0.5027, 0.1053, 1.6785)
SLIPS_085 = (0.1382, 0.5016, 0.4664, 0.821, 1.3506, 0.4295, 1.4205, 1.0186, 0.3169, 0.5413, 0.1913, 1.6712)


def test_at_0_085_m_the_best_found_scuffs_the_upper_edge_in_its_transient():
    """The refusal's claim: the best design found at -0.085 m makes its first 7 stairs with every impact
    admissible and its starting step inside the cone, but steady step 4 scuffs the upper tread's edge
    (0.2 mm); another asks |F_t|/F_n 0.70 of its starting step (mu = 0.66) and slips there."""
    M = models.get(SMALL)
    r = SD.simulate_design(M, -0.085, TREAD, SD._options(BEST_085, -0.085), steps=7)
    assert len(r.impacts) == 7 and all(i.admissible for i in r.impacts)
    events = [e for k in stair_checks.EVENTS for e in r.events_of(k)]
    assert [(e.kind.name, e.step) for e in events] == [("SCUFF", 4)] and -0.0005 < events[0].value < 0.0
    r = SD.simulate_design(M, -0.085, TREAD, SD._options(SLIPS_085, -0.085), steps=2)
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    start = np.isfinite(fn) & (r.t < r.impacts[0].time)
    assert 0.68 < np.max(np.abs(ft[start]) / fn[start]) < 0.72 and fn[start].min() > 0.1 * 292.0
    assert [e.step for e in r.events_of("slip")][:1] == [0]


def test_the_cli_refuses_it_before_the_walk(capsys):
    assert cli.main(["walk", "--terrain", "stairs", "--stair-height=-0.085", "--steps", "3"]) == 2
    assert SD.DESCENT_LIMIT[(SMALL, 362)][:60] in capsys.readouterr().err


# -- D85's measurements, kept ------------------------------------------------------------------------------
def test_the_periodic_step_at_0_08_m_down_walks_clean_within_the_friction_cone():
    """3 steps started on the -0.08 m design's periodic step, checked on the trajectory: every impact
    admissible, the reaction inside the cone at mu = 0.66, no contact event, the swing foot over the
    stance tread's nose by the table's 5 mm, and the friction it uses well short of mu."""
    M = models.get(SMALL)
    r = SD.simulate_cycle(M, -0.08, TREAD, SD._options(DEEP[-0.08], -0.08))
    stair_checks.assert_contacts_clean(r, -0.08, SD.CYCLE_STEPS, SD.MU)
    assert SD.nose_clearance(r, TREAD) > SD.NOSE_CLEARANCE
    assert SD.walk_margin(r, -0.08, TREAD, SD.CYCLE_STEPS) > SD.MIN_MARGIN
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    ok = np.isfinite(fn)
    assert np.max(np.abs(ft[ok]) / fn[ok]) < 0.6  # of mu = 0.66 (measured 0.558)


def test_the_upright_starting_step_unloads_the_stance_foot_the_deeper_it_goes():
    """D85: the least normal force of the upright starting step falls with the depth (17 N at -0.07 m, the
    table's row, 10 N at -0.075 m, 1.5 N at -0.08 m, of the weight's 292 N), and at -0.08 m the stance foot
    slips in the starting step and the walk does not make its third stair."""
    loads = {}
    for rise in (-0.07, -0.075, -0.08):
        loads[rise], r = _starting_step_least_load(rise)
    weight = r.total_mass * r.gravity
    assert loads[-0.07] > loads[-0.075] > loads[-0.08] > 0.0
    assert loads[-0.075] < 0.05 * weight and loads[-0.08] < 0.01 * weight
    assert [e.step for e in r.events_of("slip")][:1] == [0]
    assert not SD.clean(r, -0.08) or len(r.impacts) < 3


def test_a_crouched_start_restores_the_load_at_0_08_m():
    """D92: the -0.08 m design started crouched (its push, D85's): the starting step's least normal force
    grows with the crouch (1.5 N upright; measured 54, 100, 201 N at 0.15, 0.3, 0.6 rad). Deep crouches
    lower the hip so far that the swing foot strikes the upper tread (0.6 rad: touchdown on it)."""
    M = models.get(SMALL)
    loads, feet = [], []
    for crouch in (0.0, 0.15, 0.3, 0.6):
        row = (*DEEP[-0.08], crouch, 1.0)
        r = SD.simulate_design(M, -0.08, TREAD, SD._options(row, -0.08), steps=1)
        loads.append(_starting_step(r))
        feet.append(r.impacts[0].foot[1])
    assert loads == sorted(loads) and loads[0] < 5.0 and loads[1] > 40.0 and loads[3] > 150.0
    assert feet[:3] == pytest.approx([-0.08] * 3, abs=1e-9) and feet[3] == pytest.approx(0.0, abs=1e-9)


def test_the_periodic_step_walks_to_0_085_m_and_scuffs_at_0_09_m():
    """The periodic step's own limit: at -0.085 m clean (margin 0.15, its least normal force 21 N), at
    -0.09 m the swing foot scuffs the upper tread's edge at every step (4.4 mm deep)."""
    M = models.get(SMALL)
    r = SD.simulate_cycle(M, -0.085, TREAD, SD._options(DEEP[-0.085], -0.085))
    stair_checks.assert_contacts_clean(r, -0.085, SD.CYCLE_STEPS, SD.MU)
    assert SD.walk_margin(r, -0.085, TREAD, SD.CYCLE_STEPS) > SD.MIN_MARGIN
    r = SD.simulate_cycle(M, -0.09, TREAD, SD._options(DEEP[-0.09], -0.09))
    scuffs = r.events_of("scuff")
    assert [e.step for e in scuffs] == list(range(SD.CYCLE_STEPS))
    assert all(-0.006 < e.value < -0.003 for e in scuffs)


# -- slow: the rows' own standard ------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("rise", sorted(ROWS))
def test_each_deep_row_walks_60_stairs_at_its_margin(rise):
    """Each DEEP_DESCENTS row (the -0.07 m branch end too) walks the table's 60 stairs clean at its stored
    margin, at least MIN_MARGIN, checked on the trajectory."""
    row, margin = ROWS[rise]
    r = SD.simulate_design(models.get(SMALL), rise, TREAD, SD._options(row, rise), steps=SD.VERIFY_STEPS)
    m = SD.walk_margin(r, rise, TREAD, SD.VERIFY_STEPS)
    assert m == pytest.approx(margin, abs=1e-4) and m >= SD.MIN_MARGIN
    stair_checks.assert_clean_descent(r, rise, TREAD, SD.VERIFY_STEPS, SD.MU)


@pytest.mark.slow
@pytest.mark.parametrize("rise", [-0.071, -0.0725, -0.074, -0.076, -0.0775, -0.079])
def test_between_the_table_and_the_deepest_row_every_millimetre_walks(rise):
    """The lookup between -0.07 m (its branch end) and the deepest row, 20 stairs on the trajectory (the
    -0.0725 and -0.0775 m midpoints among them)."""
    r = SD.simulate_design(models.get(SMALL), rise, TREAD, SD.stair_design(SMALL, rise, TREAD), steps=20)
    assert SD.walk_margin(r, rise, TREAD, 20) >= SD.MIN_MARGIN
    stair_checks.assert_clean_flight(r, rise, 20, TREAD, models.get(SMALL), SD.MU)


@pytest.mark.slow
def test_at_0_085_m_only_the_transient_scuffs_within_60_stairs():
    """The best at -0.085 m over 60 stairs: that scuff only; its periodic step alone walks 60 stairs clean,
    but passes the upper tread's edge only 0.2 mm clear (no margin left for the transient's slow arrivals)."""
    M = models.get(SMALL)
    o = SD._options(BEST_085, -0.085)
    r = SD.simulate_design(M, -0.085, TREAD, o, steps=SD.VERIFY_STEPS)
    assert len(r.impacts) == SD.VERIFY_STEPS and all(i.admissible for i in r.impacts)
    assert [(e.kind.name, e.step) for k in stair_checks.EVENTS for e in r.events_of(k)] == [("SCUFF", 4)]
    c = SD.simulate_cycle(M, -0.085, TREAD, o, steps=SD.VERIFY_STEPS)
    stair_checks.assert_contacts_clean(c, -0.085, SD.VERIFY_STEPS, SD.MU)
    assert 0.0 < SD.corner_clearance(c, (-0.085,) * (SD.VERIFY_STEPS + 3), TREAD) < 0.0005


@pytest.mark.slow
@pytest.mark.parametrize("rise", [-0.075, -0.08])
def test_the_45_percent_corners_as_claimed(rise):
    """SMC at Table III's 45 % corners, 20 stairs (D92): heavy and light walk, torso-heavy scuffs the upper
    tread's edge, torso-light slips in the starting step."""
    stair_checks.assert_corners_as_claimed(SMALL, rise, TREAD, SD.stair_design(SMALL, rise, TREAD),
                                           ("heavy", "light"))
