"""Treads between the tabulated ones (issue 18's region in (rise, tread), docs/decisions.md D72 (treadgrid)):
the small biped's designs at an untabulated tread are its two neighbouring treads' blended (bilinear in
(rise, tread), a climb's stride matched to the tread), walked and checked on the simulated trajectory;
outside the range walked there, or in a band where the blend was walked and failed, the rise is refused
with the limit named."""

import numpy as np
import pytest

import stair_checks
from bipedlab import models
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE
from bipedlab.studies import terrain_envelope as TE
from test_stair_envelope import assert_clean_climb

SMALL = "tzafestas-small"
MU = 0.66


# -- quick (the default run) --------------------------------------------------------------------------------
def test_a_climb_at_an_untabulated_tread_walks_twenty_stairs_cleanly():
    """0.08 m at 0.39 m (between the 0.362 and 0.42 m rows), CT on the exact model, on the trajectory:
    impacts admissible, reaction in the cone, no contact event, each foot 1 cm clear of riser and nose,
    the swing foot 5 mm clear of every nose, and the stride on the tread (the feet do not drift)."""
    assert not SD.tabulated(SMALL, 0.39) and SD.tread_neighbours(SMALL, 0.39) == (0.362, 0.42)
    r = SE.simulate_case(models.get(SMALL), 0.08, 0.39, SD.stair_design(SMALL, 0.08, 0.39), steps=20)
    assert_clean_climb(r, 0.08, 0.39)
    assert SD.corner_clearance(r, (0.08,) * 22, 0.39) > 0.005
    assert abs(stair_checks.stride(r) - 0.39) < SD.STRIDE_TOLERANCE


def test_a_descent_at_an_untabulated_tread_walks_twenty_stairs_cleanly():
    """-0.03 m at 0.38 m (between the 0.362 and 0.40 m rows), held touchdowns, CT on the exact model."""
    r = SE.simulate_case(models.get(SMALL), -0.03, 0.38, SD.stair_design(SMALL, -0.03, 0.38), steps=20)
    stair_checks.assert_clean_descent(r, -0.03, 0.38)


def test_a_climb_between_the_0_30_and_0_35_m_rows_walks_twenty_stairs_cleanly():
    """0.11 m at 0.33 m (refused before D72 addendum (tread3035)): the two treads' rows blended, the reach
    matched, CT on the exact model, checked on the trajectory as at 0.39 m."""
    assert SD.tread_neighbours(SMALL, 0.33) == (0.30, 0.35)
    r = SE.simulate_case(models.get(SMALL), 0.11, 0.33, SD.stair_design(SMALL, 0.11, 0.33), steps=20)
    assert_clean_climb(r, 0.11, 0.33)
    assert SD.corner_clearance(r, (0.11,) * 22, 0.33) > 0.005
    assert abs(stair_checks.stride(r) - 0.33) < SD.STRIDE_TOLERANCE


def test_the_design_between_treads_is_bilinear_in_rise_and_tread_and_its_reach_matches_the_stride():
    """At 0.075 m, 0.39 m: every value but ``reach`` is the bilinear blend of the four rows around it (0.07
    and 0.08 m at 0.362 and 0.42 m); ``reach`` is the one whose nominal limit cycle strides the tread: the
    blend's own reach strides it more than the table's 2 mm off, the matched one within 0.2 mm."""
    h, d = 0.075, 0.39
    a = (d - 0.362) / (0.42 - 0.362)
    x = {(cm, mm): np.array(SD.STAIR_TABLE[(SMALL, cm, mm)][0]) for cm in (7, 8) for mm in (362, 420)}
    want = SD._options((1 - a) * 0.5 * (x[7, 362] + x[8, 362]) + a * 0.5 * (x[7, 420] + x[8, 420]))
    got = SD.stair_design(SMALL, h, d)
    assert set(got) == set(want)
    for k in set(want) - {"reach"}:
        assert got[k] == pytest.approx(want[k], abs=1e-12), k
    assert SD.tread_blend(SMALL, h, d, match=False)["reach"] == pytest.approx(want["reach"], abs=1e-12)
    m = models.get(SMALL)
    steps = SD.MATCH_STEPS
    off = SD.simulate_design(m, h, d, want, steps=steps)
    on = SD.simulate_design(m, h, d, got, steps=steps)
    assert abs(stair_checks.stride(off, SD.STRIDE_MEAN) - d) > SD.STRIDE_TOLERANCE
    assert abs(stair_checks.stride(on, SD.STRIDE_MEAN) - d) < 2e-4


def test_a_shallow_descent_between_the_0_30_and_0_362_m_rows_clears_the_nose():
    """-0.01 m at 0.34 m: the 0.30 m row blended with its own family continued to 0.362 m (TREAD_BRANCHES)
    clears the nose by 5 mm or more; blended with the 0.362 m table row instead it grazes it."""
    m = models.get(SMALL)
    r = SE.simulate_case(m, -0.01, 0.34, SD.stair_design(SMALL, -0.01, 0.34), steps=20)
    stair_checks.assert_clean_descent(r, -0.01, 0.34)
    a = (0.34 - 0.30) / 0.062
    lo, hi = (SD.stair_design(SMALL, -0.01, t) for t in (0.30, 0.362))
    plain = {k: (1 - a) * lo[k] + a * hi[k] for k in lo}
    r = SE.simulate_case(m, -0.01, 0.34, plain, steps=20)
    assert SD.nose_clearance(r, 0.34) < SD.NOSE_CLEARANCE


def test_a_tabulated_tread_keeps_its_rows_and_a_branch_row_is_used_only_strictly_inside_its_interval():
    x = SD.STAIR_TABLE[(SMALL, 8, 362)][0]
    assert SD.stair_design(SMALL, 0.08, 0.362) == SD._options(x)  # the 0.362 m rows untouched
    rows = SD.TREAD_BRANCHES[(SMALL, 350, 362, 1)][362]
    assert SD._branch_design(rows, 0.08) == SD._options(rows[8][0])
    # just inside 0.362 m the 0.362 m end is the branch row (the 0.35 m family), not the table's
    near = SD.tread_blend(SMALL, 0.08, 0.361, match=False)
    a = (0.361 - 0.35) / 0.012
    lo, br = np.array(SD.STAIR_TABLE[(SMALL, 8, 350)][0]), np.array(rows[8][0])
    want = SD._options((1 - a) * lo + a * br)
    assert set(near) == set(want)
    for k, v in want.items():
        assert np.ravel(near[k]) == pytest.approx(np.ravel(v), abs=1e-12), k
    assert all(m > 0.0 for _, m in rows.values())


def test_a_rise_outside_the_range_at_an_untabulated_tread_is_refused_naming_it_and_why():
    with pytest.raises(ValueError) as e:
        SD.stair_design(SMALL, 0.05, 0.39)
    words = str(e.value)
    assert "rise 0.05 m is beyond tzafestas-small at mu = 0.66" in words
    assert "climbs 0.06-0.08 m (blended from treads 0.362 and 0.42 m)" in words
    assert "descends -0.01 to -0.03 m (blended from treads 0.362 and 0.4 m) at tread 0.39 m" in words
    assert "the rows at tread 0.42 m start at 0.06 m" in words and SD.CLIMB_LIMIT[(SMALL, 420)] in words
    with pytest.raises(ValueError) as e:  # the measured cut of a blended range
        SD.stair_design(SMALL, -0.04, 0.38)
    assert SD.TREAD_LIMITS[(SMALL, 362, 400, -1)][1] in str(e.value)
    with pytest.raises(ValueError) as e:  # a band inside the range where the blend fails
        SD.stair_design(SMALL, -0.015, 0.398)
    assert "falls in a gap of the designs blended at tread 0.398 m" in str(e.value)
    assert SD.TREAD_HOLES[(SMALL, 362, 400, -1)][0][4] in str(e.value)
    with pytest.raises(ValueError) as e:  # the part of an interval where the blend trips (TREAD_SPANS)
        SD.stair_design(SMALL, 0.11, 0.302)
    words = str(e.value)
    assert "no climb is designed at tread 0.302 m: between treads 0.3 and 0.35 m the blend walks from " \
        "0.308 m to the 0.35 m row only" in words
    assert SD.TREAD_SPANS[(SMALL, 300, 350, 1)][1] in words and "climbs" not in words.split(";")[0]
    assert SD.tread_range(SMALL, 0.302, 1) is None and SD.tread_range(SMALL, 0.308, 1)[:2] == (0.11, 0.12)
    with pytest.raises(ValueError) as e:  # and the band at 0.12 m near 0.32 m whose stride drifts long
        SD.stair_design(SMALL, 0.12, 0.32)
    assert "falls in a gap of the designs blended at tread 0.32 m" in str(e.value)
    assert SD.TREAD_HOLES[(SMALL, 300, 350, 1)][0][4] in str(e.value)
    SD.stair_design(SMALL, 0.117, 0.32), SD.stair_design(SMALL, 0.12, 0.317)  # the band's walked edges
    for d in (0.37, 0.39, 0.41):  # the walked range is the blended one at every tread inside
        assert SD.tread_range(SMALL, d, 1)[:2] == (0.06, 0.08)


@pytest.mark.usefixtures("figures_unwritten")
def test_the_command_line_walks_the_issue_s_untabulated_tread_and_refuses_outside(tmp_path, capsys):
    """`bipedlab walk --terrain stairs --stair-height 0.08 --stair-tread 0.40` (refused before D72) walks;
    0.05 m there is refused before the walk, exit 2, naming the range at that tread."""
    import json

    from bipedlab.cli import main

    out = tmp_path / "ok"
    code = main(["walk", "--terrain", "stairs", "--stair-tread", "0.40", "--stair-height", "0.08",
                 "--steps", "6", "--out", str(out), "--quiet", "--no-animation"])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == 6 and summary["all_impacts_admissible"], summary
    code = main(["walk", "--terrain", "stairs", "--stair-tread", "0.40", "--stair-height", "0.05",
                 "--steps", "4", "--out", str(tmp_path / "x"), "--quiet", "--no-animation"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2, err
    assert "climbs 0.06-0.08 m (blended from treads 0.362 and 0.42 m)" in err and "start at 0.06 m" in err
    assert not (tmp_path / "x").exists()


def test_the_envelope_samples_treads_between_rows_and_its_region_has_the_gaps_in_tread():
    up = TE.verified_treads(SMALL, 1, quick=False)
    down = TE.verified_treads(SMALL, -1, quick=False)
    assert {0.353, 0.356, 0.359, 0.377, 0.391, 0.405}.issubset(up)  # between 0.35/0.362 and 0.362/0.42
    (first, _), _ = SD.TREAD_SPANS[(SMALL, 300, 350, 1)]
    assert [d for d in up if 0.30 < d < 0.35] == [0.312, 0.325, 0.337]  # all inside the walked span
    assert first < 0.312 and not [d for d in up if 0.30 < d < first]
    assert {0.316, 0.331, 0.346, 0.371, 0.381, 0.391, 0.405, 0.41, 0.415}.issubset(down)
    assert TE.designed_rises(SMALL, 0.331, -1) == [-0.01]  # the 0.30 m tread's only descent
    assert all(SD.tabulated(SMALL, d) for d in TE.verified_treads(SMALL, 1, quick=True))
    assert TE.designed_rises(SMALL, 0.39, -1) == [-0.03, -0.02, -0.01]
    ok, bad = {"CT exact": True}, {"CT exact": False}
    walked = {(SMALL, 0.35): [(0.05, ok), (0.12, ok)], (SMALL, 0.356): [(0.05, ok), (0.11, ok)],
              (SMALL, 0.362): [(0.05, bad), (-0.01, ok)], (SMALL, 0.39): [(0.06, ok), (0.08, ok)]}
    runs = TE.walked_region(walked, SMALL, 1)
    assert runs == [[(0.35, 0.05, 0.12), (0.356, 0.05, 0.11)], [(0.39, 0.06, 0.08)]]
    assert TE.walked_region(walked, SMALL, -1) == [[(0.362, -0.01, -0.01)]]
    # no climb is designed halfway between 0.30 and 0.312 m (TREAD_SPANS): a gap; a tread walked going down
    # only (0.316 m) does not end the climbs' run
    walked = {(SMALL, 0.30): [(0.11, ok)], (SMALL, 0.312): [(0.11, ok)], (SMALL, 0.316): [(-0.01, ok)],
              (SMALL, 0.325): [(0.12, ok)]}
    runs = TE.walked_region(walked, SMALL, 1)
    assert runs == [[(0.30, 0.11, 0.11)], [(0.312, 0.11, 0.11), (0.325, 0.12, 0.12)]]


# -- slow: the sample, the new rows, the corners -----------------------------------------------------------
def _sample():
    """Every untabulated tread the envelope walks (and the issue's 0.355, 0.37, ..., 0.41 m), at every
    whole centimetre designed there and the midpoints: the (rise, tread) pairs, those refused apart."""
    inside, refused = [], []
    for sign in (1, -1):
        treads = sorted(set(TE.verified_treads(SMALL, sign, False)) | {0.355, 0.37, 0.38, 0.39, 0.40, 0.41})
        for d in (t for t in treads if not SD.tabulated(SMALL, t, sign)):
            rises = TE.designed_rises(SMALL, d, sign)
            mids = [round(0.5 * (a + b), 4) for a, b in zip(rises[:-1], rises[1:], strict=True)]
            for h in sorted(rises + mids):
                try:
                    SD.stair_design(SMALL, h, d)
                except ValueError:
                    refused.append((h, d))
                    continue
                inside.append((h, d))
    return inside, refused


@pytest.mark.slow
def test_every_sampled_rise_and_tread_walks_twenty_stairs_cleanly():
    """The D72 sample (150 pairs at 18 untabulated treads, 92 up and 58 down), CT on the exact model, 20
    steps each checked on the trajectory; the pairs refused are the TREAD_HOLES bands' (3, -0.015 m at
    0.405-0.415 m; since D80 (band) the 0.362-0.40 m band walks here: 156 pairs, 9 refused before)."""
    inside, refused = _sample()
    assert len(inside) >= 156 and all(h == -0.015 for h, _ in refused), refused
    m = models.get(SMALL)
    for h, d in inside:
        r = SE.simulate_case(m, h, d, SD.stair_design(SMALL, h, d), steps=20)
        if h > 0.0:
            assert_clean_climb(r, h, d)
            assert SD.corner_clearance(r, (h,) * 22, d) > 0.005, (h, d)
            assert abs(stair_checks.stride(r) - d) < SD.STRIDE_TOLERANCE, (h, d)
        else:
            stair_checks.assert_clean_descent(r, h, d)


@pytest.mark.slow
def test_the_refusals_inside_the_ranges_are_what_the_blend_does_there():
    """Each TREAD_HOLES band and TREAD_LIMITS cut is measured: the blend walked there fails as recorded."""
    m = models.get(SMALL)
    r = SE.simulate_case(m, -0.013, 0.398, SD.tread_blend(SMALL, -0.013, 0.398), steps=20)
    assert SD.nose_clearance(r, 0.398) < SD.NOSE_CLEARANCE  # grazes the nose (4.87 mm, D80 (band))
    r = SE.simulate_case(m, 0.063, 0.363, SD.tread_blend(SMALL, 0.063, 0.363), steps=20)
    assert SE.first_violation(r)[:2] == ("SLIP", 2)
    with pytest.raises(ValueError):  # no periodic step, or the stance leg stops before the touchdown
        SE.simulate_case(m, -0.035, 0.38, SD.tread_blend(SMALL, -0.035, 0.38), steps=20)
    r = SE.simulate_case(m, 0.11, 0.305, SD.tread_blend(SMALL, 0.11, 0.305), steps=60)
    assert SE.first_violation(r) is not None or r.n_steps < 60  # at 0.31-0.349 m it walks since D84


@pytest.mark.slow
@pytest.mark.parametrize("cm", range(-6, 0))
def test_each_new_row_at_tread_0_40_walks_sixty_stairs_with_its_stored_margin(cm):
    x, stored = SD.STAIR_TABLE[(SMALL, cm, 400)]
    h = cm / 100.0
    r = SD.simulate_design(models.get(SMALL), h, 0.40, SD._options(x, h), steps=SD.VERIFY_STEPS)
    assert SD.walk_margin(r, h, 0.40, SD.VERIFY_STEPS) == pytest.approx(stored, abs=1e-3)
    stair_checks.assert_clean_descent(r, h, 0.40, steps=SD.VERIFY_STEPS)


@pytest.mark.slow
@pytest.mark.parametrize("key", sorted(SE.REGION_45_TREADS), ids=lambda k: f"{k[0]}m:{k[1]}m")
def test_the_45_percent_corners_at_the_sample_are_exactly_what_walks(key):
    h, d = key
    m = models.get(SMALL)
    got = SE.case_margins(m, h, d, SD.stair_design(SMALL, h, d), steps=20)
    walks = tuple(c for c in SE.CORNERS if got[f"SMC {c}"][1])
    assert got["CT exact"][1]
    assert walks == SE.REGION_45_TREADS[key]


#: The fine sample between the 0.30 and 0.35 m climb rows (D72 addendum (tread3035)): every 5 mm of tread
#: from 0.305 m and the last millimetre before the 0.35 m row, at the rises both rows have and the midpoint.
FINE_TREADS = [round(0.305 + 0.005 * i, 3) for i in range(9)] + [0.349]
FINE_RISES = (0.11, 0.115, 0.12)


@pytest.mark.slow
def test_the_climbs_between_the_0_30_and_0_35_m_rows_walk_where_designed_and_fail_where_refused():
    """Each designed pair of the fine sample walks 20 stairs clean on the trajectory, a few 60 to a positive
    margin; the refused ones are exactly the tread below TREAD_SPANS' first (0.305 m) and the TREAD_HOLES
    band (0.12 m at 0.32 m), and there the blend walked fails 60 stairs (a trip, or its stride off)."""
    m = models.get(SMALL)
    refused = []
    for d in FINE_TREADS:
        for h in FINE_RISES:
            try:
                opts = SD.stair_design(SMALL, h, d)
            except ValueError:
                refused.append((h, d))
                continue
            r = SE.simulate_case(m, h, d, opts, steps=20)
            assert_clean_climb(r, h, d)
            assert SD.corner_clearance(r, (h,) * 22, d) > 0.005, (h, d)
            assert abs(stair_checks.stride(r) - d) < SD.STRIDE_TOLERANCE, (h, d)
    assert refused == [(h, 0.305) for h in FINE_RISES] + [(0.12, 0.32)]
    steps = SD.VERIFY_STEPS
    for h, d in ((0.11, 0.308), (0.115, 0.31), (0.12, 0.33), (0.12, 0.349)):  # 60 stairs at a few
        r = SD.simulate_design(m, h, d, SD.stair_design(SMALL, h, d), steps=steps)
        assert SD.walk_margin(r, h, d, steps) > 0.0, (h, d)
        assert_clean_climb(r, h, d, steps=steps)
    for h, d in refused:
        r = SD.simulate_design(m, h, d, SD.tread_blend(SMALL, h, d), steps=steps)
        assert SD.walk_margin(r, h, d, steps) < 0.0, (h, d)
        if d == 0.305:  # trips or slips before 60 stairs
            assert r.n_steps < steps or SE.first_violation(r) is not None
        else:  # walks, its stride drifting long
            assert stair_checks.stride(r) - d > SD.STRIDE_TOLERANCE
