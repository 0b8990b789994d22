"""The human-sized biped's treads other than 0.533 m (issue 18's region in (rise, tread), docs/decisions.md
D76 (humantread)): rows at treads 0.50 and 0.56 m continued in tread from the 0.533 m ones, and the treads
between blended from them (D72 (treadgrid)), walked and checked on the simulated trajectory; a rise
without a row at the new tread is refused there naming the range."""

import numpy as np
import pytest

import stair_checks
from bipedlab import models
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE
from test_stair_envelope import assert_clean_climb

HUMAN = "tzafestas-human"
#: The rows this work added: the human's treads other than its natural 0.533 m.
NEW_ROWS = sorted(k for k in SD.STAIR_TABLE if k[0] == HUMAN and k[2] != 533)
#: The blend sample walked 20 stairs (D76, D84): halfway between the rows, every whole centimetre there.
SAMPLE_TREADS = (0.485, 0.515, 0.545, 0.58)
#: The climbs between 0.50 and 0.533 m (D84 (humanmid)): the interval's 0.533 m end is branch rows.
MID = (HUMAN, 500, 533, 1)
#: Their sample, walked 20 stairs: every 5 mm strictly between the two treads.
MID_TREADS = (0.505, 0.51, 0.515, 0.52, 0.525, 0.53)


def _row_id(key):
    return f"{key[1]}cm:{key[2]}mm"


# -- quick (the default run) --------------------------------------------------------------------------------
def test_a_climb_at_an_untabulated_human_tread_walks_twenty_stairs_cleanly():
    """0.07 m at 0.545 m (between the 0.533 m rows and the new 0.56 m ones), CT on the exact model, on the
    trajectory: impacts admissible, reaction in the cone, no contact event, each foot 1 cm clear of riser
    and nose, the swing foot 5 mm clear of every stair corner, and the stride on the tread."""
    assert not SD.tabulated(HUMAN, 0.545) and SD.tread_neighbours(HUMAN, 0.545) == (0.533, 0.56)
    r = SE.simulate_case(models.get(HUMAN), 0.07, 0.545, SD.stair_design(HUMAN, 0.07, 0.545), steps=20)
    assert_clean_climb(r, 0.07, 0.545)
    assert SD.corner_clearance(r, (0.07,) * 22, 0.545) > 0.005
    assert abs(stair_checks.stride(r) - 0.545) < SD.STRIDE_TOLERANCE
    assert SD.walk_margin(r, 0.07, 0.545, 20) > 0.0


def test_a_descent_at_an_untabulated_human_tread_walks_twenty_stairs_cleanly():
    """-0.03 m at 0.515 m (between the new 0.50 m rows and the 0.533 m ones), held touchdowns, CT on the
    exact model: admissible impacts, the reaction in the cone, no event, the swing foot clear of the nose."""
    assert SD.tread_neighbours(HUMAN, 0.515, -1) == (0.50, 0.533)
    r = SE.simulate_case(models.get(HUMAN), -0.03, 0.515, SD.stair_design(HUMAN, -0.03, 0.515), steps=20)
    stair_checks.assert_clean_descent(r, -0.03, 0.515)
    assert SD.walk_margin(r, -0.03, 0.515, 20) > 0.0


def test_a_climb_between_the_0_50_and_0_533_m_rows_walks_twenty_stairs_cleanly():
    """0.10 m at 0.515 m (refused before D84: the blend's stance foot slipped in step 2), CT on the exact
    model, on the trajectory; the design is the 0.50 m row blended with the 0.533 m end's branch row (not
    the 0.533 m table row), its reach matched to the tread."""
    h, d = 0.10, 0.515
    a = (d - 0.50) / (0.533 - 0.50)
    lo = np.array(SD.STAIR_TABLE[(HUMAN, 10, 500)][0])
    hi = np.array(SD.TREAD_BRANCHES[MID][533][10][0])
    assert np.abs(hi - np.array(SD.STAIR_TABLE[(HUMAN, 10, 533)][0])).max() > 1.0  # another row (hip_rate)
    want = SD._options((1 - a) * lo + a * hi)
    got = SD.stair_design(HUMAN, h, d)
    for k in set(want) - {"reach"}:
        assert got[k] == pytest.approx(want[k], abs=1e-12), k
    r = SE.simulate_case(models.get(HUMAN), h, d, got, steps=20)
    assert_clean_climb(r, h, d)
    assert SD.corner_clearance(r, (h,) * 22, d) > 0.005
    assert abs(stair_checks.stride(r) - d) < SD.STRIDE_TOLERANCE
    assert SD.walk_margin(r, h, d, 20) > 0.0


def test_the_reach_matching_backs_off_a_secant_step_whose_walk_fails(monkeypatch):
    """The blend of the two treads' table rows at 0.10 m, 0.515 m strides 7.6 mm long; the secant's first
    step (1.5 mm of reach per mm of stride, the small biped's) overshoots: the human's stride moves ~5 mm per
    mm of reach, and that walk fails. Before D84 the matching gave up there and kept the long stride; now it
    halves the step back and the matched stride is within 0.2 mm of the tread."""
    monkeypatch.delitem(SD.TREAD_BRANCHES, MID)  # the plain blend of the table rows (as D76 walked it)
    h, d, m = 0.10, 0.515, models.get(HUMAN)
    o = SD.tread_blend(HUMAN, h, d, match=False)
    own = SD.simulate_design(m, h, d, o, steps=SD.MATCH_STEPS)
    err = stair_checks.stride(own, SD.STRIDE_MEAN) - d
    assert err > 2 * SD.STRIDE_TOLERANCE
    first = SD.simulate_design(m, h, d, {**o, "reach": o["reach"] + 1.5 * err}, steps=SD.MATCH_STEPS)
    assert not first.status.success or first.n_steps < SD.MATCH_STEPS  # the first secant step's walk fails
    reach = SD.matched_reach(HUMAN, h, d, tuple(sorted(o.items())))
    on = SD.simulate_design(m, h, d, {**o, "reach": reach}, steps=SD.MATCH_STEPS)
    assert abs(stair_checks.stride(on, SD.STRIDE_MEAN) - d) < 2e-4


def test_the_new_rows_are_contiguous_centimetres_with_their_corners_measured():
    """Each new tread's rows of one sign are whole centimetres 1 cm apart (the lookup interpolates only
    between such), each with its stored 60-step margin at least the table's and its 45 % corners measured."""
    assert {k[2] for k in NEW_ROWS} >= {470, 500, 560, 600}
    for mm in {k[2] for k in NEW_ROWS}:
        for sign in (1, -1):
            cms = sorted(k[1] for k in NEW_ROWS if k[2] == mm and k[1] * sign > 0)
            assert cms == list(range(cms[0], cms[-1] + 1)) if cms else True, (mm, sign, cms)
    for key in NEW_ROWS:
        assert SD.STAIR_TABLE[key][1] >= SD.MIN_MARGIN, key
        assert key in SE.REGION_45 and set(SE.REGION_45[key]) <= set(SE.CORNERS), key


def test_a_rise_beyond_the_new_tread_s_rows_is_refused_naming_the_range():
    """At a new tread and between it and 0.533 m, a rise with no row there is refused, naming the range
    at that tread (from the table) and why it ends, not walked (the climbs between 0.50 and 0.533 m, refused
    as a whole before D84, end where the 0.50 m rows do)."""
    up = SD.tabulated(HUMAN, 0.56)
    with pytest.raises(ValueError, match=rf"climbs {up[0]:.2f}-{up[-1]:.2f} m, .* at tread 0.56 m"):
        SD.stair_design(HUMAN, up[-1] + 0.02, 0.56)
    lo, hi = SD.tread_range(HUMAN, 0.545)[:2]
    assert (lo, hi) == (max(up[0], 0.01), min(up[-1], 0.16))  # where both 0.533 and 0.56 m have rows
    blended = rf"climbs {lo:.2f}-{hi:.2f} m \(blended from treads 0.533 and 0.56 m\)"
    with pytest.raises(ValueError, match=blended):
        SD.stair_design(HUMAN, hi + 0.01, 0.545)
    at_50 = SD.tabulated(HUMAN, 0.50)
    assert SD.tread_range(HUMAN, 0.515)[:2] == (at_50[0], at_50[-1])  # the 0.50 m rows' range (D84: walked)
    blended = rf"climbs {at_50[0]:.2f}-{at_50[-1]:.2f} m \(blended from treads 0.5 and 0.533 m\)"
    with pytest.raises(ValueError, match=blended + rf".*: the rows at tread 0.5 m end at {at_50[-1]:.2f} m"):
        SD.stair_design(HUMAN, at_50[-1] + 0.01, 0.515)
    with pytest.raises(ValueError, match=rf"the rows at tread 0.5 m start at {at_50[0]:.2f} m"):
        SD.stair_design(HUMAN, at_50[0] - 0.01, 0.515)
    with pytest.raises(ValueError, match="at -0.06 m the blend of the two treads' rows has no periodic step"):
        SD.stair_design(HUMAN, -0.06, 0.515)  # 0.50 m has a -0.06 m row, but the blend there does not walk
    with pytest.raises(ValueError, match="tread 0.47 m"):
        SD.stair_design(HUMAN, 0.10, 0.47)  # below the shortest tread with rows: no neighbours


@pytest.mark.usefixtures("figures_unwritten")
def test_the_command_line_walks_the_issue_s_human_tread(tmp_path, capsys):
    """`bipedlab walk --model tzafestas-human --terrain stairs --stair-height 0.10 --stair-tread 0.50`
    (refused before D76) walks, exit 0, every impact admissible."""
    import json

    from bipedlab.cli import main

    out = tmp_path / "ok"
    code = main(["walk", "--model", HUMAN, "--terrain", "stairs", "--stair-tread", "0.50", "--stair-height",
                 "0.10", "--steps", "6", "--out", str(out), "--quiet", "--no-animation"])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == 6 and summary["all_impacts_admissible"], summary


def test_a_0_56_m_climb_above_0_09_m_walks_twenty_stairs_cleanly():
    """0.11 m at tread 0.56 m (refused before D93 (humanedge): no row above 0.09 m there), the row looked up,
    CT on the exact model, on the trajectory: impacts admissible (recomputed), reaction in the cone, no
    contact event, each foot 1 cm clear of riser and nose, the swing foot 5 mm clear of every stair corner,
    the stride on the tread, and the trailing foot lifting off at every impact (what binds at 0.12 m)."""
    assert {0.10, 0.11, 0.12} <= set(SD.tabulated(HUMAN, 0.56))
    r = SE.simulate_case(models.get(HUMAN), 0.11, 0.56, SD.stair_design(HUMAN, 0.11, 0.56), steps=20)
    assert_clean_climb(r, 0.11, 0.56)
    assert SD.corner_clearance(r, (0.11,) * 22, 0.56) > 0.005
    assert abs(stair_checks.stride(r) - 0.56) < SD.STRIDE_TOLERANCE
    assert min(i.trailing_foot_velocity[1] for i in r.impacts) > 0.002  # > 2 mm/s up, each impact
    assert SD.walk_margin(r, 0.11, 0.56, 20) >= SD.MIN_MARGIN


def test_a_0_56_m_climb_beyond_the_new_rows_is_refused_naming_what_binds():
    """0.13 m at 0.56 m: beyond the rows (0.05-0.12 m since D93), refused before the walk naming the range
    and what was measured at the end (the trailing foot's lift-off)."""
    with pytest.raises(ValueError, match=r"climbs 0.05-0.12 m, .*at tread 0.56 m.*above 0.12 m not searched "
                                         r"\(at 0.12 m the trailing foot lifts off at 1.8 mm/s"):
        SD.stair_design(HUMAN, 0.13, 0.56)
    assert SD.tread_range(HUMAN, 0.545)[:2] == (0.05, 0.12)  # the 0.533-0.56 m blend to the new end


def test_a_0_60_m_descent_below_0_04_m_walks_twenty_stairs_cleanly():
    """-0.07 m at tread 0.60 m (refused before D93 (humanedge): the rows there ended at -0.04 m), held
    touchdowns, CT on the exact model, on the trajectory: admissible impacts, the reaction in the cone, no
    contact event, each foot on its tread, the swing foot 5 mm clear of the stance tread's nose."""
    assert {-0.05, -0.06, -0.07, -0.08, -0.09, -0.10, -0.11} <= set(SD.tabulated(HUMAN, 0.60, -1))
    r = SE.simulate_case(models.get(HUMAN), -0.07, 0.60, SD.stair_design(HUMAN, -0.07, 0.60), steps=20)
    stair_checks.assert_clean_descent(r, -0.07, 0.60)
    assert SD.walk_margin(r, -0.07, 0.60, 20) >= SD.MIN_MARGIN


def test_beyond_the_0_60_m_descents_the_refusal_names_what_binds():
    """-0.12 m at 0.60 m: refused naming where the rows end and what the other family's stall measured (the
    slip and the nose); -0.09 ... -0.11 m between 0.56 and 0.60 m designed (both ends of one search, D93)."""
    with pytest.raises(ValueError, match=r"descends -0.01 to -0.11 m at tread 0.6 m.*stalls at -0.106 m, "
                                         r"where its best walk's stance foot slips \(\|F_t\|/F_n 0.67"):
        SD.stair_design(HUMAN, -0.12, 0.60)
    assert SD.tread_range(HUMAN, 0.58, -1)[:2] == (-0.11, -0.01)
    assert SD.stair_design(HUMAN, -0.095, 0.58)


def test_a_0_50_m_descent_below_0_06_m_is_refused_naming_friction():
    """-0.07 m at tread 0.50 m and -0.065 m there: refused before the walk, naming what binds (D93: the
    friction the deeper designs need, |F_t|/F_n 0.65-0.92 against mu = 0.66), and what the -0.06 m row needs
    is recomputed on its walk: below mu, so the row itself is inside the cone."""
    words = r"descends -0.01 to -0.06 m at tread 0.5 m.*what binds is friction"
    for h in (-0.07, -0.065):
        with pytest.raises(ValueError, match=words):
            SD.stair_design(HUMAN, h, 0.50)
    r = SE.simulate_case(models.get(HUMAN), -0.06, 0.50, SD.stair_design(HUMAN, -0.06, 0.50), steps=20)
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    ok = np.isfinite(fn)
    assert 0.5 < np.max(np.abs(ft[ok]) / fn[ok]) < SD.MU  # the -0.06 m row: 0.57 of 0.66


def test_a_0_47_m_descent_below_0_04_m_is_refused_naming_friction_and_the_nose():
    """-0.05 m at 0.47 m and between 0.47 and 0.50 m (0.485 m): refused naming what the continuation's
    stall measured (D93: the slip and the nose), and the -0.04 m row's own friction need recomputed."""
    words = r"below 0.04 m down .* at tread 0.47 m, and what binds is friction, with the nose"
    for d in (0.47, 0.485):
        with pytest.raises(ValueError, match=r"descends -0.01 to -0.04 m.*" + words):
            SD.stair_design(HUMAN, -0.05, d)
    r = SE.simulate_case(models.get(HUMAN), -0.04, 0.47, SD.stair_design(HUMAN, -0.04, 0.47), steps=20)
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    ok = np.isfinite(fn)
    assert np.max(np.abs(ft[ok]) / fn[ok]) < SD.MU


# -- slow (-m slow) ----------------------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("key", NEW_ROWS, ids=_row_id)
def test_each_new_row_walks_sixty_stairs_with_its_stored_margin(key):
    """The generator's verification walk recomputed (CT, exact model, 60 steps): clean on the trajectory,
    its margin the stored one and at least :data:`~bipedlab.gaits.stair_designs.MIN_MARGIN`."""
    _, cm, mm = key
    x, stored = SD.STAIR_TABLE[key]
    h, d = cm / 100.0, mm / 1000.0
    r = SD.simulate_design(models.get(HUMAN), h, d, SD._options(x, h), steps=SD.VERIFY_STEPS)
    m = SD.walk_margin(r, h, d, SD.VERIFY_STEPS)
    assert m == pytest.approx(stored, abs=1e-4) and m >= SD.MIN_MARGIN, key
    if h > 0.0:
        assert_clean_climb(r, h, d, steps=SD.VERIFY_STEPS)
    else:
        stair_checks.assert_clean_descent(r, h, d, steps=SD.VERIFY_STEPS)


def _sample():
    out = []
    for d in SAMPLE_TREADS:
        for sign in (1, -1):
            rng = SD.tread_range(HUMAN, d, sign)
            if rng:
                out += [(cm / 100.0, d) for cm in range(round(rng[0] * 100), round(rng[1] * 100) + 1)]
    return out


@pytest.mark.slow
@pytest.mark.parametrize("rise, tread", _sample())
def test_the_blend_between_the_human_s_treads_walks_twenty_stairs_cleanly(rise, tread):
    """Halfway between the rows, every whole centimetre designed there: 20 stairs, CT on the exact model,
    clean on the trajectory with a positive margin (a climb's stride on the tread)."""
    r = SE.simulate_case(models.get(HUMAN), rise, tread, SD.stair_design(HUMAN, rise, tread), steps=20)
    assert SD.walk_margin(r, rise, tread, 20) > 0.0
    if rise > 0.0:
        assert_clean_climb(r, rise, tread)
        assert abs(stair_checks.stride(r) - tread) < SD.STRIDE_TOLERANCE
    else:
        stair_checks.assert_clean_descent(r, rise, tread)


def _mid_sample():
    lo, hi = (round(v * 200) for v in SD.tread_range(HUMAN, 0.515)[:2])
    return [(k / 200.0, d) for d in MID_TREADS for k in range(lo, hi + 1)]


@pytest.mark.slow
@pytest.mark.parametrize("rise, tread", _mid_sample())
def test_every_climb_between_0_50_and_0_533_m_walks_twenty_stairs_cleanly(rise, tread):
    """D84's sample: every whole centimetre 0.07-0.12 m and the midpoints at every 5 mm strictly between the
    0.50 and 0.533 m treads (66 pairs), CT on the exact model, 20 stairs clean on the trajectory: margin
    positive, the swing foot 5 mm clear of every stair corner, the stride on the tread."""
    r = SE.simulate_case(models.get(HUMAN), rise, tread, SD.stair_design(HUMAN, rise, tread), steps=20)
    assert SD.walk_margin(r, rise, tread, 20) > 0.0
    assert_clean_climb(r, rise, tread)
    assert SD.corner_clearance(r, (rise,) * 22, tread) > 0.005
    assert abs(stair_checks.stride(r) - tread) < SD.STRIDE_TOLERANCE


@pytest.mark.slow
@pytest.mark.parametrize("cm", sorted(SD.TREAD_BRANCHES[MID][533]))
def test_the_0_533_m_end_s_branch_rows_walk_sixty_stairs_with_their_stored_margin(cm):
    """Each branch row walks 60 stairs at 0.533 m itself, clean, at its stored margin >= MIN_MARGIN."""
    x, stored = SD.TREAD_BRANCHES[MID][533][cm]
    h = cm / 100.0
    r = SD.simulate_design(models.get(HUMAN), h, 0.533, SD._options(x, h), steps=SD.VERIFY_STEPS)
    m = SD.walk_margin(r, h, 0.533, SD.VERIFY_STEPS)
    assert m == pytest.approx(stored, abs=1e-4) and m >= SD.MIN_MARGIN, cm
    assert_clean_climb(r, h, 0.533, steps=SD.VERIFY_STEPS)


@pytest.mark.slow
@pytest.mark.parametrize("key", NEW_ROWS, ids=_row_id)
def test_the_new_rows_45_percent_corners_are_exactly_what_walks(key):
    """REGION_45 measured both ways at the new rows: a corner it names walks 20 stairs clean (SMC, Table
    III's bounds), one it leaves out does not."""
    _, cm, mm = key
    h, d = cm / 100.0, mm / 1000.0
    stair_checks.assert_corners_as_claimed(HUMAN, h, d, SD.stair_design(HUMAN, h, d), SE.REGION_45[key])


def test_the_gap_between_the_0_50_m_descent_rows_is_refused_naming_it():
    """-0.055 m at tread 0.50 m: the -0.05 and -0.06 m rows walk, their interpolation has no touchdown
    (found by the full terrain-envelope study): refused by the lookup, naming the gap, not raised from
    inside the touchdown search."""
    with pytest.raises(ValueError, match=r"rise -0.055 m falls in a gap of the designs \(-0.06 to -0.05 m\)"):
        SD.stair_design(HUMAN, -0.055, 0.50)
    assert SD.stair_design(HUMAN, -0.05, 0.50) and SD.stair_design(HUMAN, -0.06, 0.50)


def test_a_design_that_does_not_step_is_refused_naming_the_rise_and_range(monkeypatch):
    """Where a looked-up design's starting step cannot be built, the flight is refused as a PlanRefused
    naming the rise, the tread and the range (never the touchdown search's bare words alone)."""
    from bipedlab.planning import PlanRefused

    def no_touchdown(*args, **kwargs):
        raise ValueError("no touchdown within 4.2 s")

    monkeypatch.setattr(SD, "_gait", no_touchdown)
    words = r"rise -0.03 m at tread 0.5 m: the design for it does not walk from its starting step "
    with pytest.raises(PlanRefused, match=words + r"\(no touchdown within 4.2 s\); tzafestas-human"):
        SD.staircase_gait(models.get(HUMAN), (-0.03,) * 4, 0.50)


#: D93 (humanedge): the 0.56 m climbs 0.10-0.12 m, the rows' rise midpoints at 0.56 m and the 0.533-0.56 m
#: blends at three treads, every 5 mm of 0.09-0.12 m.
EDGE_56 = ([(k / 400.0, 0.56) for k in range(36, 49) if k % 4] +
           [(k / 200.0, d) for d in (0.54, 0.545, 0.55) for k in range(18, 25)])


@pytest.mark.slow
@pytest.mark.parametrize("rise, tread", EDGE_56)
def test_the_0_56_m_climbs_to_0_12_m_blend_in_rise_and_tread(rise, tread):
    """Between the new rows (every 2.5 mm at 0.56 m) and towards 0.533 m (0.54, 0.545, 0.55 m): 20 stairs, CT
    on the exact model, clean on the trajectory, margin positive, the stride on the tread, the swing foot
    5 mm clear of every corner."""
    r = SE.simulate_case(models.get(HUMAN), rise, tread, SD.stair_design(HUMAN, rise, tread), steps=20)
    assert SD.walk_margin(r, rise, tread, 20) > 0.0
    assert_clean_climb(r, rise, tread)
    assert SD.corner_clearance(r, (rise,) * 22, tread) > 0.005
    assert abs(stair_checks.stride(r) - tread) < SD.STRIDE_TOLERANCE


#: D93: the 0.60 m descents -0.05 ... -0.11 m, every 5 mm there, and the 0.56-0.60 m blends at three treads
#: every 5 mm of -0.11 ... -0.04 m.
EDGE_60 = ([(-k / 200.0, 0.60) for k in range(9, 23) if k % 2] +
           [(-k / 200.0, d) for d in (0.57, 0.58, 0.59) for k in range(8, 23)])


@pytest.mark.slow
@pytest.mark.parametrize("rise, tread", EDGE_60)
def test_the_0_60_m_descents_blend_in_rise_and_tread(rise, tread):
    """20 stairs, CT on the exact model, clean on the trajectory, a positive margin, the nose 5 mm clear."""
    r = SE.simulate_case(models.get(HUMAN), rise, tread, SD.stair_design(HUMAN, rise, tread), steps=20)
    assert SD.walk_margin(r, rise, tread, 20) > 0.0
    stair_checks.assert_clean_descent(r, rise, tread)
