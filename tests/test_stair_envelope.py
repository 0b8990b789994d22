"""The walk-verified stair envelope (issue 18): the tabulated designs climb 20 stairs, CT exact and SMC
at Table III's corners, checked on the simulated trajectory; outside the table, refusals name it."""

import numpy as np
import pytest

from bipedlab import models
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE

MU = 0.66
TREAD = 0.362


def _grid(name, tread):
    """Every tabulated rise (up and, once tabulated, down) and the midpoints between neighbours."""
    rises = SD.tabulated(name, tread)
    mids = [round(0.5 * (a + b), 4) for a, b in zip(rises[:-1], rises[1:], strict=True)
            if abs(b - a) < 0.0101]  # fmt: skip
    return sorted(rises + mids)


def _claimed(name, tread):
    """(rise, case label) pairs the 45 % region claims, from REGION_45, and CT exact at every grid rise."""
    out = [(h, "CT exact") for h in _grid(name, tread)]
    for (n, cm, mm), corners in SE.REGION_45.items():
        if n == name and mm == int(round(tread * 1000)):
            out += [(cm / 100.0, f"SMC {c}") for c in corners]
    return out


def assert_clean_climb(r, rise, tread, steps=20):
    """On the simulated trajectory: every touchdown one stair up on its tread, every impact admissible
    (impulse upward, inside the friction cone, the trailing foot lifting off: Chevallereau et al.
    2004, eq. (20), (23)), the reaction upward and inside the cone throughout, no contact event."""
    assert r.status.success and r.n_steps == steps, r.status
    assert [i.step_height for i in r.impacts] == pytest.approx([rise] * steps, abs=1e-9)
    for i in r.impacts:
        ix, iy = i.impulse[0], i.impulse[1]
        assert iy > 0.0 and abs(ix) < MU * iy  # upward, inside the cone (recomputed, not the flag)
        assert i.trailing_foot_velocity[1] > 0.0  # the old stance foot leaves the ground
        assert i.admissible
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    ok = np.isfinite(fn)
    assert np.all(fn[ok] > 0.0) and np.all(np.abs(ft[ok]) < MU * fn[ok])
    for kind in ("slip", "liftoff", "scuff", "penetration", "trip", "inadmissible_impact"):
        assert not r.events_of(kind), kind
    edges = 0.2 + tread * np.arange(steps)  # each foot on its own tread, clear of riser and nose
    x = np.array([i.foot[0] for i in r.impacts])
    assert np.all(x > edges + 0.01) and np.all(x < edges + tread - 0.01)


def _case(name, label):
    M = models.get(name)
    return {lab: (plant, smc) for lab, plant, smc in SE.cases(M)}[label]


def _walk(name, rise, tread, label):
    M = models.get(name)
    plant, smc = _case(name, label)
    opts = SD.stair_design(name, rise, tread)
    return SE.simulate_case(M, rise, tread, opts, plant=plant, smc=smc, steps=20)


def _all_claims():
    out = []
    for name in ("tzafestas-small", "tzafestas-human"):
        for mm in sorted({k[2] for k in SD.STAIR_TABLE if k[0] == name}):
            out += [(name, mm / 1000.0, h, lab) for h, lab in _claimed(name, mm / 1000.0)]
    return out


QUICK = [("tzafestas-small", 0.362, 0.085, "CT exact"), ("tzafestas-small", 0.362, 0.10, "SMC heavy"),
         ("tzafestas-human", 0.533, 0.14, "CT exact")]  # fmt: skip


@pytest.mark.parametrize("name, tread, rise, label", QUICK)
def test_quick_grid_cases_climb_twenty_stairs_cleanly(name, tread, rise, label):
    assert (rise, label) in _claimed(name, tread), "a quick case outside the claimed region"
    assert_clean_climb(_walk(name, rise, tread, label), rise, tread)


@pytest.mark.slow
def test_the_grid_spans_at_least_eight_rises_per_biped():
    for name, tread in (("tzafestas-small", 0.362), ("tzafestas-human", 0.533)):
        assert len(_grid(name, tread)) >= 8, name


def _grid_down(name, tread):
    """The tabulated descents and the midpoints between neighbours that are designed (not in a gap)."""
    rises = SD.tabulated(name, tread, -1)
    mids = []
    for a, b in zip(rises[:-1], rises[1:], strict=True):
        try:
            SD.stair_design(name, round(0.5 * (a + b), 4), tread)
        except ValueError:
            continue  # a gap between two kinds of design (DESCENT_GAPS, none since D63): refused, not claimed
        mids.append(round(0.5 * (a + b), 4))
    return sorted(rises + mids)


def test_the_descent_grid_spans_at_least_eight_rises_down():
    """Issue 18: at least 8 rises down (D47: -0.01 ... -0.06 m, the midpoints but the refused gaps; since
    D63 (gaps) every midpoint: -0.035 and -0.045 m bridged by the branch rows)."""
    grid = _grid_down("tzafestas-small", TREAD)
    assert len(grid) >= 8 and grid[0] <= -0.06, grid
    down = SD.tabulated("tzafestas-small", TREAD, -1)
    assert -0.035 in grid and -0.045 in grid and len(grid) == 2 * len(down) - 1


def _grid_down_listed(name, tread):
    """The tabulated descents and every midpoint between neighbours, listed without designing them (a
    parametrize list is built at collection, where designing a descent compiles the zero dynamics on
    every worker, ~10 s of CPU each cold: D126); :func:`_grid_down`, which designs them, is this list while
    no midpoint is refused (the test above asserts it)."""
    rises = SD.tabulated(name, tread, -1)
    return sorted(rises + [round(0.5 * (a + b), 4) for a, b in zip(rises[:-1], rises[1:], strict=True)])


def test_the_listed_descent_grid_is_the_designed_one():
    assert _grid_down_listed("tzafestas-small", TREAD) == _grid_down("tzafestas-small", TREAD)


@pytest.mark.slow
@pytest.mark.parametrize("rise", _grid_down_listed("tzafestas-small", TREAD))
def test_every_rise_of_the_descent_grid_walks_twenty_stairs_cleanly_on_the_exact_model(rise):
    assert_clean_climb(_walk("tzafestas-small", rise, TREAD, "CT exact"), rise, TREAD)


@pytest.mark.slow
@pytest.mark.parametrize("name, tread, rise, label", _all_claims())
def test_every_claimed_case_climbs_twenty_stairs_cleanly(name, tread, rise, label):
    """The full grid: CT exact at every tabulated and interpolated rise, SMC at the 45 % region's pairs."""
    assert_clean_climb(_walk(name, rise, tread, label), rise, tread)


@pytest.mark.slow
def test_the_45_percent_region_is_exactly_what_walks():
    """REGION_45 is measured, not assumed: a corner it leaves out at a tabulated rise does not walk clean."""
    for name, mm in sorted({(k[0], k[2]) for k in SD.STAIR_TABLE}):
        tread = mm / 1000.0
        for h in SD.tabulated(name, tread):
            key = SD._key(name, h, tread)
            if h < 0.0 and key not in SE.REGION_45:
                continue  # a descent whose corners were not measured here: its CT walk is in the grid
            assert key in SE.REGION_45, key  # every climb's corners measured
            for c in SE.CORNERS:
                r = _walk(name, h, tread, f"SMC {c}")
                assert SD.clean(r, h) == (c in SE.REGION_45[key]), (name, h, c)


def test_froude_scaling_keeps_angles_and_scales_times_rates_lengths():
    small, human = models.get("tzafestas-small"), models.get("tzafestas-human")
    x = SD.STAIR_TABLE[SD._key("tzafestas-small", 0.10, 0.362)][0]
    y = SE.froude_scaled(x, small, human)
    r = 0.933 / 0.634
    o, p = SD._options(x), SD._options(y)
    assert p["lean"] == o["lean"] and p["torso_lean"] == o["torso_lean"] and p["dip"] == o["dip"]
    assert p["step_time"] == pytest.approx(o["step_time"] * np.sqrt(r))
    assert p["stance_rate"] * p["step_time"] == pytest.approx(o["stance_rate"] * o["step_time"])
    assert p["reach"] == pytest.approx(o["reach"] * r)


def test_a_tread_or_rise_outside_the_tables_is_refused_naming_what_is_tabulated():
    with pytest.raises(ValueError) as e:
        SD.stair_design("tzafestas-small", 0.08, 0.25)
    words = str(e.value)
    assert "no stair design is tabulated at tread 0.25 m" in words and "; tabulated: tread " in words
    for mm in sorted({k[2] for k in SD.STAIR_TABLE if k[0] == "tzafestas-small"}):  # every tabulated tread
        assert f"tread {mm / 1000.0:g} m: " in words, mm
    human = SD.tabulated("tzafestas-human", 0.533)
    down = SD.tabulated("tzafestas-human", 0.533, -1)
    assert human[0] == down[-1] * -1 == 0.01  # from level ground to 1 cm the held rows (D77 (humannear))
    words = rf"climbs 0-{human[-1]:.2f} m, descends 0 to {down[0]:.2f} m at tread 0.533 m"
    with pytest.raises(ValueError, match=words):
        SD.stair_design("tzafestas-human", human[-1] + 0.02, 0.533)


def test_the_least_lean_climbs_and_the_vertical_torso_does_not_at_10_cm():
    """Tzafestas §4.3 (ii): the stair study's rows beside the old design (issue 20 item 4b)."""
    from bipedlab.studies.base import StudyResult
    from bipedlab.studies.tzafestas import _design_rows

    res = StudyResult("x", "x")
    _design_rows(res, 6)
    rows = {r.quantity: r.ours for r in res.rows}
    assert rows["stairs of 10 cm climbed, small, table's design (gaits.stair_designs)"] == 6
    assert rows["stairs of 10 cm climbed, small, torso lean held at 0.36 rad"] == 6
    assert rows["stairs of 10 cm climbed, small, torso lean held at 0.335 rad"] == 6
    assert rows["stairs of 10 cm climbed, small, torso lean held at 0 rad"] == 0  # first impact inadmissible
    least = min(lean for lean in SE.LEAN_DESIGNS if lean > 0.0)
    r = SE.simulate_case(models.get("tzafestas-small"), 0.10, 0.362, SD._options(SE.LEAN_DESIGNS[least]))
    assert_clean_climb(r, 0.10, 0.362)
    assert SD._options(SE.LEAN_DESIGNS[least])["torso_lean"] == least < 0.58
    human = [q for q in rows if q.endswith("human, tread 0.533 m (its own design)")]
    assert human and rows[human[0]] == 6


def test_terrain_envelope_quick_shows_the_walk_verified_designs(quick_study):
    """The study's quick form (CI): the middle tabulated rise of each biped walked, rows per case."""

    res, folder = quick_study("terrain-envelope")
    rows = {r.quantity: r.ours for r in res.rows}
    for short, name, tread in (("small", "tzafestas-small", 0.362), ("human", "tzafestas-human", 0.533)):
        rises = SD.tabulated(name, tread)
        h = rises[len(rises) // 2]
        ct = rows[f"walk-verified rises up, CT exact, {short}, tread {tread} m"]
        assert ct == f"{h:.3g}-{h:.3g} (1 of 1)"
        for c in SE.CORNERS:  # the study's live walks agree with the stored 45 % claim
            got = rows[f"walk-verified rises up, SMC {c} 45 %, {short}, tread {tread} m"]
            claimed = c in SE.REGION_45[SD._key(name, h, tread)]
            assert got.endswith("(1 of 1)" if claimed else "(0 of 1)"), (c, got)
    assert (folder / "terrain_envelope.png").stat().st_size > 1000


@pytest.mark.slow
@pytest.mark.parametrize("key", sorted(SE.EXTRA_DESIGNS))
def test_every_extra_design_still_scores_its_stored_60_step_margin(key):
    """The generator's verification walk recomputed (CT, exact model): the added table is not stale."""
    name, cm, mm = key
    x, margin = SE.EXTRA_DESIGNS[key]
    assert SD.STAIR_TABLE[key] == (x, margin)  # merged into the table stair_design reads
    rise, tread = cm / 100.0, mm / 1000.0
    r = SD.simulate_design(models.get(name), rise, tread, SD._options(x, rise), steps=SD.VERIFY_STEPS)
    m = SD.walk_margin(r, rise, tread, SD.VERIFY_STEPS)
    assert m == pytest.approx(margin, abs=1e-4) and m > 0.0 and SD.clean(r, rise), key


def test_graded_margin_keeps_a_clean_walks_stride_error_and_grades_a_failed_one():
    """A clean walk off its tread scores its (continuous) walk margin; a failed one by how far it got."""
    small = models.get("tzafestas-small")
    x = SD._options(SD.STAIR_TABLE[SD._key("tzafestas-small", 0.05, TREAD)][0])
    r = SE.simulate_case(small, 0.05, 0.355, x, steps=8)  # the 0.362 m design on 0.355 m treads
    assert SD.clean(r, 0.05)
    assert SE.graded_margin(r, 0.05, 0.355, 8) == SD.walk_margin(r, 0.05, 0.355, 8) < -1.0  # stride off
    bad = SE.simulate_case(small, 0.05, TREAD, SD._options(SE.LEAN_DESIGNS[0.0]), steps=8)
    g = SE.graded_margin(bad, 0.05, TREAD, 8)
    assert not SD.clean(bad, 0.05) and -9.0 <= g < -1.0
