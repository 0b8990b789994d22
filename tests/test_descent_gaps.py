"""The descent gaps bridged (docs/decisions.md D63 (gaps)): tzafestas-small at tread 0.362 m descends every
rise from -0.01 to -0.07 m, -0.031 ... -0.039 and -0.041 ... -0.049 m included, by branch rows
(``DESCENT_BRANCHES``) used only strictly inside the two intervals whose tabulated ends are of different
searches. Every walk is checked on the simulated trajectory (computed torque, lambda = 150, exact model,
mu = 0.66) by test_stair_designs._check_walk (each impact admissible, recomputed from the recorded impulse;
the reaction inside the cone; no contact event; every foot on its own tread; the swing foot never below
the staircase), and the swing foot's clearance over the stance tread's nose."""

import numpy as np
import pytest

from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE
from test_stair_designs import SMALL, TREAD, _check_walk, _walk

NAME = "tzafestas-small"
#: The two intervals (m) bridged by a branch row, and the end each replaces there.
BRIDGED = {(-0.04, -0.03): -0.03, (-0.05, -0.04): -0.04}
#: Every 2.5 mm inside each interval (the issue's fine sample), and the 1 mm sweep (slow).
FINE = (-0.0325, -0.035, -0.0375, -0.0425, -0.045, -0.0475)
SWEEP = tuple(-mm / 1000.0 for mm in (*range(31, 40), *range(41, 50)))


def _vector(opts):
    return np.array([opts[k] for k in SD.DESCENT_SEARCHED])


def _interpolated(h, lo, x_lo, hi, x_hi):
    """The linear interpolation at ``h`` of two descent rows (8 values read as yield 0), computed here."""
    a = (h - lo) / (hi - lo)
    x_lo, x_hi = (np.append(x, 0.0) if len(x) == 8 else np.asarray(x, float) for x in (x_lo, x_hi))
    return (1 - a) * x_lo + a * x_hi


def _table(h):
    return SD.STAIR_TABLE[SD._key(NAME, h, TREAD)][0]


def _branch(lo, hi):
    rows = SD.DESCENT_BRANCHES[(NAME, 362)][(round(lo * 100), round(hi * 100))]
    return rows[round(BRIDGED[(lo, hi)] * 100)][0]


def _check_descent(rise, steps=20):
    r = _walk(rise, steps)
    m = _check_walk(r, (rise,) * steps)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0
    assert SD.nose_clearance(r, TREAD) >= SD.NOSE_CLEARANCE  # the swing foot clears the upper nose
    assert max(abs(i.theta[2]) for i in r.impacts) < 0.01  # torso vertical at every touchdown
    return r


@pytest.mark.parametrize("rise", [-0.035, -0.045])  # the middle of each former gap
def test_a_rise_inside_each_former_gap_descends_twenty_stairs_cleanly(rise):
    _check_descent(rise)


@pytest.mark.slow
@pytest.mark.parametrize("rise", FINE + SWEEP)
def test_every_rise_inside_the_former_gaps_descends_twenty_stairs_cleanly(rise):
    _check_descent(rise)


def test_a_branch_row_is_used_strictly_inside_its_interval_and_nowhere_else():
    """At the tabulated rises and in every other interval the table's rows, as before the branches; inside,
    the branch end interpolated with the table's other end (each computed here from the rows)."""
    rows = SD.DESCENT_BRANCHES[(NAME, 362)]
    assert set(rows) == {(-4, -3), (-5, -4), (-2, -1)}  # -0.02 ... -0.01 m: D80 (band), tests/test_band.py
    down = SD.tabulated(NAME, TREAD, -1)
    assert down == pytest.approx([-0.07, -0.06, -0.05, -0.04, -0.03, -0.02, -0.01])  # no branch rise listed
    for h in down:  # a tabulated rise: its own row, never a branch's
        assert _vector(SD.stair_design(NAME, h, TREAD)) == pytest.approx(_vector(SD._options(_table(h), h)))
    for lo, hi in zip(down[:-1], down[1:], strict=True):
        for a in (0.01, 0.5, 0.99):
            h = lo + a * (hi - lo)
            got = _vector(SD.stair_design(NAME, h, TREAD))
            if lo < -0.065:  # the -0.07 m row stores its push (D56): its interpolation is tested apart
                continue
            plain = _interpolated(h, lo, _table(lo), hi, _table(hi))
            key = (round(lo, 2), round(hi, 2))
            if key == (-0.02, -0.01):  # its branch row stores its push (D80 (band)): tests/test_band.py
                continue
            if key not in BRIDGED:
                assert got == pytest.approx(plain), h
                continue
            end = BRIDGED[key]
            x_lo, x_hi = (_branch(*key) if r == end else _table(r) for r in (lo, hi))
            assert got == pytest.approx(_interpolated(h, lo, x_lo, hi, x_hi)), h
            assert np.max(np.abs(got - plain)) > 1e-3, h  # not the table's interpolation there
    # Just outside an interval: the table's rows only (the branch's end is not reached).
    for h, (lo, hi) in ((-0.0299, (-0.03, -0.02)), (-0.0501, (-0.06, -0.05))):
        assert _vector(SD.stair_design(NAME, h, TREAD)) == pytest.approx(
            _interpolated(h, lo, _table(lo), hi, _table(hi)))


def test_without_branches_a_rise_inside_a_bridged_interval_is_refused():
    """branches=False (the mixed plan's neighbouring shapes): the table's rows alone, refused there."""
    for h in (-0.035, -0.045):
        with pytest.raises(ValueError, match=r"between two kinds of descent design .*branch row"):
            SD.stair_design(NAME, h, TREAD, branches=False)
    assert SD.stair_design(NAME, -0.025, TREAD, branches=False) == SD.stair_design(NAME, -0.025, TREAD)


def test_a_listed_gap_still_wins_over_a_branch(monkeypatch):
    monkeypatch.setitem(SD.DESCENT_GAPS, (NAME, 362), [(-0.05, -0.04, "measured not to walk")])
    with pytest.raises(ValueError, match=r"falls in a gap of the designs \(-0.05 to -0.04 m\).*measured"):
        SD.stair_design(NAME, -0.045, TREAD)


def test_the_table_s_own_interpolation_across_a_former_gap_does_not_walk():
    """Why the branch rows: -0.045 m interpolated between the table's -0.04 m row (yield at the impact) and
    its -0.05 m one (yield delayed) slips within the first steps (D47), where the branch's walks clean."""
    x = _interpolated(-0.045, -0.05, _table(-0.05), -0.04, _table(-0.04))
    r = SD.simulate_design(SMALL, -0.045, TREAD, SD._options(x, -0.045), steps=4)
    assert not SD.clean(r, -0.045) and r.events_of("SLIP")


@pytest.mark.slow
def test_every_branch_row_still_scores_its_stored_margin():
    """The rows' 60-step verification walk (the table's standard) recomputed: clean, the stored margin."""
    for rows in SD.DESCENT_BRANCHES[(NAME, 362)].values():
        for cm, (x, margin) in rows.items():
            rise = cm / 100.0
            r = SD.simulate_design(SMALL, rise, TREAD, SD._options(x, rise), steps=SD.VERIFY_STEPS)
            m = SD.walk_margin(r, rise, TREAD, SD.VERIFY_STEPS)
            assert m == pytest.approx(margin, abs=1e-4) and m > 0.0 and SD.clean(r, rise), rise
            assert SD.nose_clearance(r, TREAD) >= SD.NOSE_CLEARANCE


def _neighbours_corners(h):
    """The 45 % corners both tabulated neighbours of ``h`` walk (REGION_45): what the gap rises claim."""
    lo, hi = (SD._key(NAME, r, TREAD) for r in (np.floor(h * 100) / 100, np.ceil(h * 100) / 100))
    return tuple(c for c in SE.CORNERS if c in SE.REGION_45[lo] and c in SE.REGION_45[hi])


@pytest.mark.slow
@pytest.mark.parametrize("rise", FINE)
def test_the_former_gaps_walk_on_the_45_percent_corners_their_neighbours_walk(rise):
    """SMC with Table III's bounds on Table III's corners (e_m = e_I = 0.45), 20 steps clean, checked on the
    trajectory, at the corners both neighbouring rows walk (heavy, light, torso-heavy); torso-light, which no
    tabulated descent walks, slips here too."""
    claimed = _neighbours_corners(rise)
    assert claimed == ("heavy", "light", "torso-heavy")
    opts = SD.stair_design(NAME, rise, TREAD)
    plants = {lab: (p, smc) for lab, p, smc in SE.cases(SMALL)}
    for corner in SE.CORNERS:
        plant, smc = plants[f"SMC {corner}"]
        r = SE.simulate_case(SMALL, rise, TREAD, opts, plant=plant, smc=smc, steps=20)
        if corner in claimed:
            _check_walk(r, (rise,) * 20)
        else:
            assert not SD.clean(r, rise) and r.events_of("SLIP"), corner


# -- mixed staircases through the former gaps ---------------------------------------------------------
@pytest.mark.parametrize("rises", [
    (-0.03, -0.035, -0.04, -0.045, -0.05),  # through both, each stair its own rise's design
    # a 1.5 cm jump into the first: the design rise slews (-0.02, -0.03, -0.035), and the -0.03 m row has no
    # periodic step at -0.035 m; before D63's guard that cycle search's error escaped the plan
    (-0.02, -0.035, -0.035, -0.035),
])
def test_a_mixed_staircase_through_the_former_gaps_walks_every_stair(rises):
    from test_stair_designs import _mixed

    m = _check_walk(_mixed(rises), rises)
    assert m["impulse"] > 0.0 and m["liftoff"] > 0.0 and m["friction"] > 0.0 and m["normal"] > 0.0


@pytest.mark.slow
def test_a_mixed_staircase_that_cannot_cross_a_former_gap_is_refused_naming_the_step():
    """A 1.5 cm jump into the second interval: refused before the walk naming the step (before D63's guard,
    "theta must be finite" from the slewed design's periodic step; until D73 at step 1, whose design rise
    now stops on the -0.04 m row, a junction of two families, and lands: refused at step 2)."""
    with pytest.raises(ValueError, match=r"step 2 \(onto a rise of -0.045 m from one of -0.045 m\) would"):
        MS.mixed_staircase_gait(SMALL, (-0.03, -0.045, -0.045, -0.045), TREAD)
