"""The bands between the 1 cm rows at tread 0.362 m held to the table's own margins (docs/decisions.md
D80 (band)): tzafestas-small descends every rise strictly between -0.01 and -0.02 m and climbs every rise
strictly between 0.06 and 0.07 m by branch rows (``DESCENT_BRANCHES``, ``CLIMB_BRANCHES``) used only strictly
inside the interval, with ``walk_margin`` >= 0 over 20 stairs (going down: the swing foot clears the stance
tread's nose by 5 mm or more), where the table's own rows interpolated passed the nose 0.84 mm clear at
-0.015 m and strode 2.2 mm off the tread at 0.065 m (D72). At the tabulated rises themselves the table's
rows, so every plan made from them is unchanged."""

import numpy as np
import pytest

from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from test_low_stairs import check_walk
from test_stair_designs import SMALL, TREAD

NAME = "tzafestas-small"
#: The intervals (m) with their branch row's end, and the dict holding it.
BANDS = {(-0.02, -0.01): (-0.01, SD.DESCENT_BRANCHES), (0.06, 0.07): (0.07, SD.CLIMB_BRANCHES)}
#: Every millimetre strictly inside each band, and the 2.5 mm points D72 measured (slow).
SAMPLE = (-0.0125, -0.0175, *(-mm / 1000.0 for mm in range(11, 20)), 0.0625, 0.0675,
          *(mm / 1000.0 for mm in range(61, 70)))


def _branch(lo, hi):
    end, table = BANDS[(lo, hi)]
    return end, table[(NAME, 362)][(round(lo * 100), round(hi * 100))][round(end * 100)]


def _walk_checked(rise, steps=20):
    opts = SD.stair_design(NAME, rise, TREAD)
    r = SD.simulate_design(SMALL, rise, TREAD, opts, steps=steps)
    m = SD.walk_margin(r, rise, TREAD, steps)
    check_walk(r, rise, steps)  # on the trajectory, independently of the margin's own bookkeeping
    if rise < 0.0:
        assert SD.nose_clearance(r, TREAD) >= SD.NOSE_CLEARANCE
    else:
        stride = np.mean([i.step_length for i in r.impacts[-3:]])
        assert abs(stride - TREAD) <= SD.STRIDE_TOLERANCE
    return m


def test_the_middle_of_the_descent_band_walks_to_the_table_s_standard():
    """-0.015 m: 20 stairs, walk_margin >= 0, the swing foot 5 mm or more over the stance tread's nose."""
    assert _walk_checked(-0.015) >= 0.0


def test_the_table_s_own_interpolation_there_grazes_the_nose():
    """Why the branch row: the table's -0.01 and -0.02 m rows interpolated at -0.015 m pass the nose under
    5 mm clear (D72: 0.84 mm), though the walk has no contact event."""
    lo, hi = (SD.STAIR_TABLE[SD._key(NAME, h, TREAD)][0] for h in (-0.02, -0.01))
    x = 0.5 * np.asarray(lo) + 0.5 * np.asarray(hi)
    r = SD.simulate_design(SMALL, -0.015, TREAD, SD._options(x, -0.015), steps=20)
    assert SD.clean(r, -0.015) and SD.nose_clearance(r, TREAD) < SD.NOSE_CLEARANCE
    assert SD.walk_margin(r, -0.015, TREAD, 20) < 0.0


@pytest.mark.parametrize("band", sorted(BANDS))
def test_a_band_s_branch_row_is_used_strictly_inside_it_and_the_rows_are_unchanged(band):
    """At the tabulated ends the table's rows (the mixed staircases' plans); strictly inside, the branch end
    interpolated with the table's other end (computed here); just outside, the neighbours' rows only."""
    lo, hi = band
    end, (x_b, _) = _branch(lo, hi)
    for h in band:
        assert SD.stair_design(NAME, h, TREAD) == SD._options(SD.STAIR_TABLE[SD._key(NAME, h, TREAD)][0], h)
    other = lo if end == hi else hi
    x_o = SD.STAIR_TABLE[SD._key(NAME, other, TREAD)][0]
    keys = SD.SEARCHED if lo > 0 else SD.DESCENT_SEARCHED
    for a in (0.1, 0.5, 0.9):
        h = lo + a * (hi - lo)
        w = (h - other) / (end - other)
        n = min(len(x_b), len(x_o), len(keys))
        want = (1 - w) * np.asarray(x_o[:n]) + w * np.asarray(x_b[:n])
        got = SD.stair_design(NAME, h, TREAD)
        assert [got[k] for k in keys[:n]] == pytest.approx(list(want)), h
        if lo < 0.0:  # the push too: the branch row's stored one, the -0.02 m row's validated one
            p_o = SD._with_push(NAME, other, TREAD, x_o)[-1]
            assert got[SD.DESCENT_PUSH] == pytest.approx((1 - w) * p_o + w * x_b[-1]), h
    assert SD.branch_rows(NAME, lo, hi, TREAD) == {end: x_b}


@pytest.mark.slow
@pytest.mark.parametrize("rise", SAMPLE)
def test_every_millimetre_inside_the_bands_walks_to_the_table_s_standard(rise):
    assert _walk_checked(rise) >= 0.0


@pytest.mark.slow
@pytest.mark.parametrize("band", sorted(BANDS))
def test_the_branch_rows_walk_sixty_stairs_at_their_stored_margin(band):
    end, (x, margin) = _branch(*band)
    r = SD.simulate_design(SMALL, end, TREAD, SD._options(x, end), steps=SD.VERIFY_STEPS)
    m = SD.walk_margin(r, end, TREAD, SD.VERIFY_STEPS)
    assert m == pytest.approx(margin, abs=1e-4) and m >= SD.MIN_MARGIN
    check_walk(r, end, SD.VERIFY_STEPS)


def test_a_band_is_no_junction_of_two_families_for_the_mixed_plans():
    """The band rows continue one end's own family: the mixed plans neither stop a design rise on the band's
    ends nor retry a climb beside 0.07 m with the branch row (D73, D78): plans outside the bands as before."""
    junctions = MS._junctions(NAME, TREAD)
    assert -0.03 in junctions and -0.01 not in junctions and -0.02 not in junctions
    assert MS._design_rises((-0.025, -0.005)) == MS._design_rises((-0.025, -0.005), junctions)
    rises = (0.06, 0.07, 0.06, 0.05, 0.04)
    designs = [SD.stair_design(NAME, r, TREAD) for r in rises]
    got = MS._junction_designs(NAME, TREAD, rises, designs)
    assert got[:3] == designs[:3]  # 0.07 m beside 0.06 m keeps its table row
    assert got[4] != designs[4]  # while the 0.04 ... 0.05 m junction (D69) still takes its branch row


@pytest.mark.parametrize("rise", [-0.015, 0.065])
def test_the_mixed_plans_keep_the_table_s_rows_inside_the_bands(rise):
    """bands=False (what mixed_staircase_gait plans with, its plans verified before D80): the table's two
    rows interpolated, computed here; the uniform flight's lookup takes the branch row."""
    lo, hi = (np.floor(rise * 100) / 100, np.ceil(rise * 100) / 100)
    x_lo, x_hi = (np.asarray(SD.STAIR_TABLE[SD._key(NAME, h, TREAD)][0]) for h in (lo, hi))
    a = (rise - lo) / (hi - lo)
    keys = SD.SEARCHED if rise > 0 else SD.DESCENT_SEARCHED
    got = SD.stair_design(NAME, rise, TREAD, bands=False)
    assert [got[k] for k in keys[:len(x_lo)]] == pytest.approx(list((1 - a) * x_lo + a * x_hi))
    assert SD.stair_design(NAME, rise, TREAD, branches=False) == got
    assert SD.stair_design(NAME, rise, TREAD) != got
