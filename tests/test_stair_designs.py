"""In-motion stair designs per rise (bipedlab.gaits.stair_designs): the table walks, refusals name limits."""

import numpy as np
import pytest

from bipedlab import Scenario, models
from bipedlab.cli import main
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD

SMALL = models.get("tzafestas-small")
TREAD = 0.362
VIOLATIONS = ("SLIP", "LIFTOFF", "SCUFF", "PENETRATION", "TRIP", "INADMISSIBLE_IMPACT")
#: Descents walked 20 steps (quick): tabulated ones, the stance knee straight at touchdown (-0.01,
#: -0.02 m) and bent, re-anchored and paced (-0.04 m, D44); the rest of the grid is slow: the other
#: tabulated rise and the interpolated ones (-0.025 m: between the two kinds; -0.055 m between the two
#: delayed-yield designs, D47). The former gaps' rises (-0.035, -0.045 m, D63): tests/test_descent_gaps.py.
DESCENTS = (-0.01, -0.02, -0.04, -0.05, -0.06)  # -0.05, -0.06 m: the stance knee's yield delayed (D47)
#: -0.065 m: between the -0.06 m row (its push validated) and the -0.07 m one (its push stored, D56).
DESCENT_GRID = (-0.015, -0.017, -0.025, -0.03, -0.055, -0.065, -0.07)  # -0.017: re-pushed (descfix)
#: Mixed staircases that walk: a seeded random one going down (rises drawn in the tabulated range,
#: to the millimetre), and one going up by 1 cm after a few stairs of each rise.
MIXED = (MS.random_staircase("tzafestas-small", TREAD, 10, seed=1, deepest=-0.0475),  # D90's depth
         (0.08, 0.08, 0.08, 0.08, 0.09, 0.09, 0.09, 0.09, 0.09, 0.10, 0.10, 0.10),
         # down to up across the sign (D44), and whole-centimetre jumps down (paced re-anchoring)
         (-0.01, -0.01, -0.02, -0.02, -0.03, -0.03, -0.02, 0.05, 0.06, 0.07),
         # whole centimetres down to the delayed yield's -0.06 m (D47; -0.04 -> -0.05 m crosses the
         # gap between the two yields)
         (-0.04, -0.04, -0.05, -0.05, -0.06, -0.06))


def _walk(rise, steps=20):
    s = Scenario(model="tzafestas-small", terrain="stairs", stair_height=rise, stair_count=steps + 2,
                 steps=steps)
    assert s.gait_name() == "tzafestas-stairs"
    return s.run(contact="record")  # every violation logged, none ends the walk


def _check_walk(r, rises, mu=0.66, *, tread=TREAD, model=SMALL):
    """Every step one stair as designed, on the simulated trajectory (not on the design); ``tread`` (m) and
    ``model``: the staircase's and the biped's (the small one's at 0.362 m unless given).

    Impacts: Chevallereau eq. (20), (23) recomputed from the recorded impulse and the trailing
    foot's velocity; single support: the recorded reaction inside the cone and upward; clearance:
    the swing foot, placed from the recorded angles and stance foot, never below the staircase.
    Returns the worst margins (impulse cone N s, trailing-foot lift-off m/s, friction and normal
    force over the weight).
    """
    from bipedlab.terrain import Staircase

    n = len(rises)
    assert r.status.name == "COMPLETED_STEPS" and r.n_steps == n, r.status
    heights = np.cumsum(rises)
    assert [i.step_height for i in r.impacts] == pytest.approx(list(rises), abs=1e-9)  # one stair each
    assert [i.foot[1] for i in r.impacts] == pytest.approx(list(heights), abs=1e-9)
    assert not any(r.events_of(k) for k in VIOLATIONS)
    imp = np.array([i.impulse for i in r.impacts])
    cone = np.minimum(imp[:, 0] + mu * imp[:, 1], -imp[:, 0] + mu * imp[:, 1])
    lift = np.array([i.trailing_foot_velocity[1] for i in r.impacts])
    assert np.all(imp[:, 1] > 0.0) and np.all(cone > 0.0)  # upward, inside the cone
    assert np.all(lift > 0.0)  # the trailing foot lifts off
    assert all(i.admissible for i in r.impacts)
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    ok = np.isfinite(fn)
    w = r.total_mass * r.gravity
    assert np.all(fn[ok] > 0.0) and np.all(np.abs(ft[ok]) < mu * fn[ok])
    # Every foot lands on its own tread, clear of the riser and the nose.
    edges = 0.2 + tread * np.arange(n)
    x = np.array([i.foot[0] for i in r.impacts])
    assert np.all(x > edges + 0.02) and np.all(x < edges + tread - 0.02)
    # Clearance: the swing foot above the staircase at every sample but the touchdown instants.
    stairs = Staircase(rises=tuple(rises), tread=tread, start=0.2)
    gap = []
    for k in range(0, len(r.t), 5):
        if r.step[k] >= n:
            continue
        foot = r.foot[k] + model.swing_foot(r.theta[k], int(r.stance[k]))
        gap.append(foot[1] - stairs.height(foot[0]))
    gap = np.array(gap)
    assert np.all(gap > -1e-6), gap.min()
    return dict(impulse=cone.min(), liftoff=lift.min(), friction=np.min(mu * fn[ok] - np.abs(ft[ok])) / w,
                normal=np.min(fn[ok]) / w)


@pytest.mark.parametrize("rise", [0.05, 0.08, 0.11, 0.075])  # 0.075: interpolated between two entries
def test_twenty_stairs_climb_with_every_impact_admissible_and_no_contact_violation(rise):
    """On the simulated trajectory (CT, lambda = 150, exact model, mu = 0.66), not on the design."""
    r = _walk(rise)
    assert r.status.name == "COMPLETED_STEPS" and r.n_steps == 20
    assert [i.step_height for i in r.impacts] == pytest.approx([rise] * 20, abs=1e-9)  # one stair each
    assert all(i.admissible for i in r.impacts)
    assert min(i.margins[2] for i in r.impacts) > 0.0  # the trailing foot lifts off (Chevallereau (20))
    assert not any(r.events_of(k) for k in VIOLATIONS)
    # Independently of the monitors: the recorded reaction stays inside the cone, upward.
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    ok = np.isfinite(fn)
    assert np.all(fn[ok] > 0.0) and np.all(np.abs(ft[ok]) < 0.66 * fn[ok])
    # Every foot lands on its own tread, clear of the riser and the nose (the stride is the tread).
    treads = 0.2 + TREAD * np.arange(20)
    x = np.array([i.foot[0] for i in r.impacts])
    assert np.all(x > treads + 0.02) and np.all(x < treads + TREAD - 0.02)


# -- descents (held touchdown one stair down, torso vertical) ------------------------------------
@pytest.mark.parametrize("rise", [*DESCENTS, *(pytest.param(r, marks=pytest.mark.slow)
                                                for r in DESCENT_GRID)])  # fmt: skip
def test_twenty_stairs_descend_with_every_impact_admissible_and_no_contact_violation(rise):
    """On the simulated trajectory (CT, lambda = 150, exact model, mu = 0.66), not on the design."""
    r = _walk(rise)
    m = _check_walk(r, (rise,) * 20)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0
    # The torso vertical at every touchdown (Tzafestas §4.3 (ii)): the held posture, tracked.
    assert max(abs(i.theta[2]) for i in r.impacts) < 0.01
    # Held touchdowns land where designed: the stride is the tread at every step, to the tracking
    # error (the in-motion climbs land up to 5 cm off it).
    assert [i.step_length for i in r.impacts[1:]] == pytest.approx([TREAD] * 19, abs=1e-4)


@pytest.mark.slow
def test_the_descent_table_is_continuous_and_every_entry_still_scores_its_stored_margin():
    down = SD.tabulated("tzafestas-small", TREAD, -1)
    assert down[-1] == pytest.approx(-0.01) and np.allclose(np.diff(down), 0.01)
    for rise in down:
        x, margin = SD.STAIR_TABLE[SD._key("tzafestas-small", rise, TREAD)]
        r = SD.simulate_design(SMALL, rise, TREAD, SD._options(x, rise), steps=SD.VERIFY_STEPS)
        m = SD.walk_margin(r, rise, TREAD, SD.VERIFY_STEPS)
        assert m == pytest.approx(margin, abs=1e-4) and m > 0.0 and SD.clean(r, rise), rise


@pytest.mark.parametrize("rise", [-0.02, -0.04])  # the stance leg straight at touchdown, bent (D44)
def test_descent_step_at_the_cycle_state_is_the_periodic_step(rise):
    """descent_step started at the cycle's post-impact state reproduces descent_gait's steady step."""
    from bipedlab.gaits.tzafestas import _cycle, _descent_posture, descent_gait, descent_step

    opts = SD.stair_design("tzafestas-small", rise, TREAD)
    assert (opts["stance_knee"] > 0.5) == (rise < -0.03)
    plan = descent_gait(SMALL, rise, tread=TREAD, **opts)
    ks = opts["stance_knee"]
    qh, qk = _descent_posture(SMALL, rise, TREAD, opts["swing_knee"], ks)
    T = opts["step_time"]
    c = _cycle(SMALL, T, qh, qk, opts["swing_fraction"], opts["knee_fraction"], opts["knee_lift"],
               opts["lift_fraction"], rise, ks)  # fmt: skip
    # The held posture (R theta_minus: stance knee, torso, swing hip, swing knee) is the design's.
    z = SMALL.engine.layouts[0].R @ c.theta_minus
    assert z[1] == pytest.approx(ks, abs=1e-12) and z[4] == pytest.approx(qk, abs=1e-12)
    table = descent_step(SMALL, rise, c.theta_plus, c.dtheta_plus, tread=TREAD, **opts)
    for t in np.linspace(0.0, 0.6, 13):
        assert table(t)[0] == pytest.approx(plan.reference.tables[1](t)[0], abs=1e-9)


@pytest.mark.parametrize("rise, swing_knee, stance_knee", [
    (-0.02, 0.112, 0.0), (-0.05, 0.10, 0.3), (-0.08, 0.20, 0.5), (-0.11, 0.15, 0.7)])
def test_the_descent_posture_puts_the_swing_foot_on_the_foothold_with_both_knees_as_given(
        rise, swing_knee, stance_knee):
    """descent_posture's hip (two circles) checked by forward kinematics, and touchdown_posture inverts it."""
    from bipedlab.gaits.tzafestas import descent_lean, descent_posture, touchdown_posture

    th, qh, qk = descent_posture(SMALL, rise, TREAD, swing_knee, stance_knee)
    (l1, l2), (l5, l4) = ((s.length for s in leg) for leg in SMALL.legs)
    assert th[0] - th[1] == pytest.approx(stance_knee, abs=1e-12)  # stance knee q1 = theta1 - theta2
    assert th[3] - th[4] == pytest.approx(swing_knee, abs=1e-9)  # swing knee q4 = theta4 - theta5
    assert th[2] == 0.0 and qh == th[3]  # torso vertical
    def up(a):
        return np.array([np.sin(a), np.cos(a)])

    def down(a):
        return np.array([np.sin(a), -np.cos(a)])

    hip = l1 * up(th[0]) + l2 * up(th[1])
    foot = hip + l4 * down(th[3]) + l5 * down(th[4])  # the swing leg hangs from the hip
    assert foot == pytest.approx([TREAD, rise], abs=1e-9)
    assert SMALL.swing_foot(th) == pytest.approx([TREAD, rise], abs=1e-9)  # the engine agrees
    assert hip[0] > 0.0  # the hip ahead of the stance foot (the upper intersection)
    back, stride = touchdown_posture(SMALL, qh, qk, rise, stance_knee)
    assert back == pytest.approx(th, abs=1e-9) and stride == pytest.approx(TREAD, abs=1e-9)
    if stance_knee == 0.0:  # the straight-stance family's lean, as tabulated before
        assert th[0] == pytest.approx(descent_lean(SMALL, rise, TREAD, swing_knee), abs=1e-9)


def test_nose_clearance_sees_a_foot_that_grazes_the_nose():
    """The descents' clearance margin: measured on the trajectory, lower for a lower knee lift."""
    rise = -0.02
    x = np.array(SD.STAIR_TABLE[SD._key("tzafestas-small", rise, TREAD)][0])
    r = SD.simulate_design(SMALL, rise, TREAD, SD._options(x, rise), steps=4)
    low = x.copy()
    low[4] -= 0.2  # the swing knee lifted less
    r_low = SD.simulate_design(SMALL, rise, TREAD, SD._options(low, rise), steps=4)
    c, c_low = SD.nose_clearance(r, TREAD), SD.nose_clearance(r_low, TREAD)
    assert c > SD.NOSE_CLEARANCE and c_low < c


# -- the starting step (Fig. 8) of every descent lands one stair down, admissibly -------------------
#: The descent range to the millimetre: -0.010 ... -0.070 m (since D63 (gaps) -0.031 ... -0.039 and
#: -0.041 ... -0.049 m too, by the branch rows).
DESCENT_MM = tuple(-mm / 1000.0 for mm in range(10, 71))
START_SAMPLE = (-0.01, -0.016, -0.017, -0.023, -0.04, -0.05, -0.055, -0.06)


def _check_starting_step(rise):
    m = _check_walk(_walk(rise, steps=1), (rise,))
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0


@pytest.mark.parametrize("rise", START_SAMPLE)
def test_a_descent_s_starting_step_lands_one_stair_down_admissibly(rise):
    """On the simulated trajectory, checked by _check_walk (independently of starting_push's own test)."""
    _check_starting_step(rise)


@pytest.mark.slow
@pytest.mark.parametrize("rise", DESCENT_MM)
def test_every_descent_s_starting_step_lands_admissibly_swept_at_1_mm(rise):
    _check_starting_step(rise)


def test_the_push_that_ends_on_the_cycle_is_replaced_where_its_starting_step_does_not_land():
    """-0.017 m (the table's -0.01 and -0.02 m rows interpolated, as stair_design did before the branch row
    that stores its push, D80 (band)): the matched push (descent_gait's own) lands short, on the upper tread;
    starting_push falls back to one that lands. At -0.01 m (tabulated) the matched push is kept."""
    from bipedlab.gaits.tzafestas import descent_gait

    lo, hi = (np.asarray(SD.STAIR_TABLE[SD._key(SMALL.name, h, TREAD)][0]) for h in (-0.02, -0.01))
    designs = {-0.017: SD._options(0.7 * lo + 0.3 * hi, -0.017),
               -0.01: SD.stair_design(SMALL.name, -0.01, TREAD)}
    for rise, replaced in ((-0.017, True), (-0.01, False)):
        items = tuple(sorted(designs[rise].items()))
        matched = float(descent_gait(SMALL, rise, tread=TREAD, **dict(items)).dtheta0[0])
        push = SD.starting_push(SMALL, rise, TREAD, items)
        assert SD.starting_step_landing(SMALL, rise, TREAD, items, push)[0]
        assert SD.starting_step_landing(SMALL, rise, TREAD, items, matched)[0] is not replaced
        assert (abs(push - matched) > 1e-6) is replaced


# -- mixed staircases (each step re-anchored at the state the previous one leaves) -----------------
def _mixed(rises):
    s = Scenario(model="tzafestas-small", terrain="stairs", stair_height=list(rises), steps=len(rises))
    return s.run(contact="record")


@pytest.mark.parametrize("rises", MIXED)
def test_a_mixed_staircase_walks_every_stair_with_every_margin(rises):
    m = _check_walk(_mixed(rises), rises)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


@pytest.mark.slow
def test_a_seeded_random_mixed_staircase_of_50_steps():
    rises = MS.random_staircase("tzafestas-small", TREAD, 50, seed=0)
    down = SD.tabulated("tzafestas-small", TREAD, -1)
    assert len(rises) == 50 and len(set(rises)) > 5 and all(down[0] <= r <= down[-1] for r in rises)
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(1, 10))
def test_seeded_random_descents_of_50_steps_walk_at_other_seeds(seed):
    rises = MS.random_staircase("tzafestas-small", TREAD, 50, seed=seed)
    _check_walk(_mixed(rises), rises)


@pytest.mark.slow
def test_a_seeded_random_mixed_staircase_of_100_steps_walks_where_a_step_needs_a_neighbouring_design():
    """Seed 0's 100 rises: step 77 (-0.018 to -0.010 m, arriving at 1.86 rad/s) slips with every step
    of the -0.010 m design; the plan re-anchors it with the previous design's shape (D44, descfix)."""
    rises = MS.random_staircase("tzafestas-small", TREAD, 100, seed=0, deepest=-0.03)  # the range before D73
    assert rises[76:78] == (-0.018, -0.01)
    _check_walk(_mixed(rises), rises)


def test_a_mixed_staircase_is_planned_once_and_cached():
    import time

    rises = MIXED[0][:4]
    MS._mixed_plan.cache_clear()
    t0 = time.perf_counter()
    a = MS.mixed_staircase_gait(SMALL, rises, TREAD)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    b = MS.mixed_staircase_gait(SMALL, rises, TREAD)
    assert b is a and time.perf_counter() - t0 < first
    assert len(a.reference.tables) == len(rises)


@pytest.mark.parametrize("rise", [-0.015, 0.08])
def test_a_mixed_staircase_s_cached_periodic_step_is_the_design_gait_s_own(rise):
    # The plan skips the descent's starting-step search for the candidate it discards: the
    # periodic table must not depend on that search.
    opts = SD.stair_design("tzafestas-small", rise, TREAD)
    full = SD._gait(SMALL, rise, TREAD, opts).reference.tables[1]
    fast = MS._periodic_table(SMALL, rise, TREAD, tuple(sorted(opts.items())))
    assert np.array_equal(fast.knots, full.knots)
    assert np.array_equal(fast.coefficients, full.coefficients)


@pytest.mark.parametrize("rises, words", [
    # up to down (D55 walks (0.10, 0.10, -0.02, -0.03), D73 (0.11, 0.11, -0.03, -0.03), D83 (0.10, 0.10,
    # -0.05, -0.05) and (0.11, 0.11, -0.06), all refused here before: test_mixed_staircase.py,
    # test_mixed_wide.py, test_mixed_transitions.py; D115 the climbs onto -0.06/-0.07 m refused here before);
    # a jump up by 10 cm from a 1 cm climb trips (D99)
    ((0.01, 0.11, -0.02, -0.02), "step 1 (onto a rise of 0.11 m from one of 0.01 m) would"),
    # down to 11 cm up (D83 walks (-0.01, -0.01, 0.11), refused here before; two stairs of 0.11 m trip)
    pytest.param((-0.01, -0.01, 0.11, 0.11), "step 2 (onto a rise of 0.11 m from one of -0.01 m) would",
                 marks=pytest.mark.slow),
])
def test_a_mixed_staircase_that_cannot_be_walked_is_refused_before_the_walk_naming_the_step(rises, words):
    with pytest.raises(ValueError) as e:
        MS.mixed_staircase_gait(SMALL, rises, TREAD)
    assert words in str(e.value) and "on the nominal model" in str(e.value)


def test_a_mixed_staircase_with_a_rise_beyond_the_table_is_refused_naming_it():
    with pytest.raises(ValueError, match=r"stair_height\[2\] = 0.3: rise 0.3 m is beyond tzafestas-small"):
        MS.mixed_staircase_gait(SMALL, (0.08, 0.09, 0.30), TREAD)
    with pytest.raises(ValueError, match="steps 5 is more than the 3 stairs of stair_height"):
        Scenario(terrain="stairs", stair_height=[0.08, 0.09, 0.10], steps=5).gait_plan(cache=False)


def test_every_tabulated_entry_still_scores_its_stored_margin():
    """The generator's verification walk (60 steps) recomputed: the table is not stale."""
    rises = SD.tabulated("tzafestas-small", TREAD)
    assert rises[0] <= 0.05 and rises[-1] >= 0.11 and np.allclose(np.diff(rises), 0.01)
    for rise in rises:
        x, margin = SD.STAIR_TABLE[SD._key("tzafestas-small", rise, TREAD)]
        r = SD.simulate_design(SMALL, rise, TREAD, SD._options(x), steps=SD.VERIFY_STEPS)
        m = SD.walk_margin(r, rise, TREAD, SD.VERIFY_STEPS)
        assert m == pytest.approx(margin, abs=1e-4) and m > 0.0 and SD.clean(r, rise), rise


def test_the_search_continues_from_a_neighbouring_design():
    """search_design from the 0.10 m entry finds an admissible 0.095 m design (continuation)."""
    x10 = SD.STAIR_TABLE[SD._key("tzafestas-small", 0.10, TREAD)][0]
    x, m, n, seconds = SD.search_design(SMALL, 0.095, TREAD, list(x10), maxiter=120)
    assert m >= SD.MIN_MARGIN and n >= 1
    r = SD.simulate_design(SMALL, 0.095, TREAD, SD._options(x), steps=SD.SCORE_STEPS)
    assert SD.clean(r, 0.095)


def test_walk_margin_is_negative_for_a_design_off_its_rise():
    """The 10 cm entry on 5 cm stairs: the stride drifts and the walk fails, scoring below zero."""
    x10 = SD.STAIR_TABLE[SD._key("tzafestas-small", 0.10, TREAD)][0]
    r = SD.simulate_design(SMALL, 0.05, TREAD, SD._options(x10), steps=SD.SCORE_STEPS)
    assert SD.walk_margin(r, 0.05, TREAD, SD.SCORE_STEPS) < 0.0 and not SD.clean(r, 0.05)


def test_interpolation_is_linear_between_tabulated_rises():
    lo, hi = (np.array(SD.STAIR_TABLE[SD._key("tzafestas-small", h, TREAD)][0]) for h in (0.07, 0.08))
    mid = SD.stair_design("tzafestas-small", 0.0725, TREAD)
    assert np.array([mid[k] for k in SD.SEARCHED]) == pytest.approx(0.75 * lo + 0.25 * hi)


@pytest.mark.parametrize("rise, words", [
    (0.30, "rise 0.3 m is beyond tzafestas-small at mu = 0.66 (climbs 0-0.11 m, descends"),
    (-0.30, "rise -0.3 m (stairs down) is beyond tzafestas-small at mu = 0.66 (climbs 0-0.11 m, "
            "descends "),
    (-0.30, "m: below 0.08 m down no design found walks"),  # and why the descents end there
    (-0.085, "at 0.085 m the best of ten searches walks 60 stairs"),  # what binds (D92 (crouch))
])
def test_a_rise_outside_the_table_is_refused_naming_the_limit(rise, words):
    with pytest.raises(ValueError) as e:
        SD.stair_design("tzafestas-small", rise, TREAD)
    assert words in str(e.value)


def test_a_model_or_tread_without_designs_is_refused():
    with pytest.raises(ValueError, match="tzafestas-human at mu = 0.66 \\(no stair design is tabulated"):
        SD.stair_design("tzafestas-human", 0.10, TREAD)
    with pytest.raises(ValueError, match="no stair design is tabulated at tread 0.25 m"):
        SD.stair_design("tzafestas-small", 0.10, 0.25)


@pytest.mark.parametrize("height, words", [
    ("0.30", "rise 0.3 m is beyond tzafestas-small at mu = 0.66 (climbs 0-0.11 m, descends"),
    ("-0.30", "rise -0.3 m (stairs down) is beyond tzafestas-small"),
    ("0.08,0.30", "stair_height[1] = 0.3: rise 0.3 m is beyond tzafestas-small"),
    ("0.08,nan", "stair_height[1] must be a finite number, got nan"),
    ("", "expected a rise or comma-separated rises (m), got ''"),
    ("0", "stair_height must be a nonzero finite number (up positive, down negative), got 0.0"),
    ("0.1,x", "expected a rise or comma-separated rises (m), got '0.1,x'"),
])
def test_the_command_line_refuses_with_the_limit_exit_2(tmp_path, capsys, height, words):
    try:
        code = main(["walk", "--terrain", "stairs", "--stair-height", height, "--steps", "2",
                     "--out", str(tmp_path / "x"), "--quiet"])  # fmt: skip
    except SystemExit as e:  # argparse's own usage error (a value it cannot parse)
        code = e.code
    err = capsys.readouterr().err
    assert code == 2 and words in err, err
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("height, steps", [("-0.02", "12"), ("0.08,0.08,0.09,0.09", "4")])
@pytest.mark.usefixtures("figures_unwritten")
def test_the_command_line_walks_down_and_a_list_exit_0(tmp_path, capsys, height, steps):
    """A descent longer than the default 10 stairs (the flight is lengthened), and a mixed list."""
    code = main(["walk", "--terrain", "stairs", "--stair-height", height, "--steps", steps,
                 "--out", str(tmp_path / "x"), "--quiet", "--no-animation"])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    import json

    summary = json.loads((tmp_path / "x" / "summary.json").read_text())
    assert summary["status"] == "completed_steps" and summary["steps"] == int(steps)
    assert summary["all_impacts_admissible"]


def test_a_uniform_list_is_one_flight_and_a_negative_height_builds_a_descending_staircase():
    from bipedlab.terrain import Staircase
    from bipedlab.terrain_registry import build

    s = Scenario(terrain="stairs", stair_height=[0.08, 0.08], steps=2)
    assert s.stair_height == (0.08, 0.08)
    one = Scenario(terrain="stairs", stair_height=0.08, steps=2).gait_plan(cache=False)
    assert s.gait_plan(cache=False).theta0.tolist() == one.theta0.tolist()
    t = build(s, {"stair_height": -0.05, "stair_tread": 0.3, "stair_count": 3})
    assert isinstance(t, Staircase) and t.rises == (-0.05,) * 3
    assert t.height(0.2 + 0.3 * 2.5) == pytest.approx(-0.15)


def test_a_gap_between_two_kinds_of_descent_design_is_refused_naming_it(monkeypatch):
    """DESCENT_GAPS (empty since D63 (gaps): the branch rows bridge both): a listed gap is refused with its
    reason."""
    monkeypatch.setitem(SD.DESCENT_GAPS, ("tzafestas-small", 362), [(-0.04, -0.03, "two searches")])
    with pytest.raises(ValueError, match=r"falls in a gap of the designs \(-0.04 to -0.03 m\).*two searches"):
        SD.stair_design("tzafestas-small", -0.035, TREAD)
    SD.stair_design("tzafestas-small", -0.025, TREAD)  # outside the listed gap: interpolated


def test_the_delayed_yield_holds_the_stance_knee_at_its_landing_bend_then_yields_to_the_held_one():
    """yield_fraction (D47): the stance knee leaves the impact at its rate, is back at rest at its landing
    bend at yield_fraction T, reaches the held bend at knee_fraction T; the other outputs are unchanged."""
    from bipedlab.gaits.tzafestas import _cycle, _descent_posture, descent_step

    rise = -0.04
    opts = SD.stair_design("tzafestas-small", rise, TREAD)
    assert opts["yield_fraction"] == 0.0  # a row from before the delayed yield reads as 0
    ks, T = opts["stance_knee"], opts["step_time"]
    qh, qk = _descent_posture(SMALL, rise, TREAD, opts["swing_knee"], ks)
    c = _cycle(SMALL, T, qh, qk, opts["swing_fraction"], opts["knee_fraction"], opts["knee_lift"],
               opts["lift_fraction"], rise, ks)  # fmt: skip
    now = descent_step(SMALL, rise, c.theta_plus, c.dtheta_plus, tread=TREAD, **opts)
    late = descent_step(SMALL, rise, c.theta_plus, c.dtheta_plus, tread=TREAD,
                        **{**opts, "yield_fraction": 0.3})
    z0, dz0 = now(0.0)[0][0], now(0.0)[1][0]
    assert late(0.0)[0][0] == pytest.approx(z0, abs=1e-12) and late(0.0)[1][0] == pytest.approx(dz0, abs=1e-9)
    q, dq = late(0.3 * T)[0][0], late(0.3 * T)[1][0]
    assert q == pytest.approx(z0, abs=1e-12) and dq == pytest.approx(0.0, abs=1e-9)  # at rest, as landed
    assert late(opts["knee_fraction"] * T)[0][0] == pytest.approx(ks, abs=1e-12)
    ts = np.linspace(0.3 * T, opts["knee_fraction"] * T, 20)
    assert np.all(np.diff([late(t)[0][0] for t in ts]) > 0.0)  # then it yields, monotonically
    for t in np.linspace(0.0, T, 11):
        assert late(t)[0][1:] == pytest.approx(now(t)[0][1:], abs=1e-12)  # torso and swing leg as before
    with pytest.raises(ValueError, match="yield_fraction must be below knee_fraction"):
        descent_step(SMALL, rise, c.theta_plus, c.dtheta_plus, tread=TREAD, **{**opts, "yield_fraction": 0.9})


# -- a descent's own starting push (a row of 10 values, D56) ------------------------------------------
def test_a_row_of_ten_values_carries_its_push_and_the_push_interpolates_with_a_validated_one():
    """-0.07 m stores its push (the tenth value); -0.06 m stores none (the validated one, starting_push);
    between them the push is interpolated like every other value."""
    x7, x6 = (SD.STAIR_TABLE[SD._key(SMALL.name, h, TREAD)][0] for h in (-0.07, -0.06))
    assert len(x7) == len(SD.DESCENT_SEARCHED) + 1 and len(x6) == len(SD.DESCENT_SEARCHED)
    o7, o6 = SD.stair_design(SMALL.name, -0.07, TREAD), SD.stair_design(SMALL.name, -0.06, TREAD)
    assert o7[SD.DESCENT_PUSH] == x7[-1] and SD.DESCENT_PUSH not in o6
    p6 = SD.starting_push(SMALL, -0.06, TREAD, tuple(sorted(o6.items())))
    mid = SD.stair_design(SMALL.name, -0.065, TREAD)
    assert mid[SD.DESCENT_PUSH] == pytest.approx(0.5 * (p6 + x7[-1]))
    assert mid["stance_knee"] == pytest.approx(0.5 * (x6[7] + x7[7]))


def test_the_stored_push_is_what_lets_the_deep_human_descent_walk():
    """tzafestas-human at -0.10 m: at the validated push (starting_push) the starting step arrives fast and
    the first steady step scuffs the nose; at the row's own push the same 3 steps are clean (D56)."""
    human = models.get("tzafestas-human")
    opts = SD.stair_design(human.name, -0.10, 0.533)
    auto = {k: v for k, v in opts.items() if k != SD.DESCENT_PUSH}
    assert SD.DESCENT_PUSH in opts
    own = SD.simulate_design(human, -0.10, 0.533, opts, steps=3)
    validated = SD.simulate_design(human, -0.10, 0.533, auto, steps=3)
    assert SD.clean(own, -0.10) and len(own.impacts) == 3
    assert validated.events_of("SCUFF") and not SD.clean(validated, -0.10)
