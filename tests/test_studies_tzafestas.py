"""Tzafestas studies 1, 2, 5: quick forms in CI, full forms marked slow; paper beside ours."""

from __future__ import annotations

import json

import numpy as np
import pytest

import bipedlab.studies.tzafestas as tz  # noqa: F401 - registers the studies
from bipedlab import studies


def _rows(res):
    return {r.quantity: r for r in res.rows}


def _ate(rows, prefix):
    return next(r.ours for q, r in rows.items() if q.startswith(prefix))


def test_ct_bandwidth_quick_writes_the_papers_numbers_beside_ours(quick_study):
    res, folder = quick_study("tzafestas-ct-bandwidth")
    data = json.loads((folder / "results.json").read_text())
    rows = _rows(res)
    papers = [r["paper"] for r in data["rows"]
              if r["quantity"].startswith("average tracking error") and "construction" not in r["quantity"]]
    assert papers == [0.0123, 0.0070, 0.0014]
    ate = [_ate(rows, f"average tracking error, lambda={lam}") for lam in (100, 150, 200)]
    # Physics, not the paper: a critically damped error driven by the impact's rate jump shrinks
    # as the bandwidth grows (integral of |e| ~ de0 / lambda^2).
    assert ate[0] > ate[1] > ate[2] > 0.0
    settle = [_ate(rows, f"error back to zero after impact, lambda={lam}") for lam in (100, 150, 200)]
    assert settle[0] > settle[1] > settle[2] > 0.0
    assert res.passed  # every walk completed with no contact violation
    # issue 20 item 1: the paper-like construction (0.52/0.52, at-rest starts, mu = inf) beside
    # ours; measured: errors 1.6-4.6x ours, still 4-8x below the paper's; every impact inadmissible
    tag = "(paper's construction)"
    paper_c = [_ate(rows, f"average tracking error, lambda={lam} {tag}") for lam in (100, 150, 200)]
    assert paper_c[0] > paper_c[1] > paper_c[2]
    assert all(p > a for p, a in zip(paper_c, ate, strict=True))
    assert all(p < paper for p, paper in zip(paper_c, papers, strict=True))
    assert rows[f"steps / contact violations recorded, lambda=100 {tag}"].note.split()[0] != "0"
    # the measure: sum e_j^2 falls ~lambda^-3 (measured 11.5x from 100 to 200), |e| ~lambda^-2
    sq = rows[f"error falls from lambda 100 to 150; to 200, measure sum e_j^2, {tag[1:-1]}"].ours
    ab = rows[f"error falls from lambda 100 to 150; to 200, measure sum |e_j|, {tag[1:-1]}"].ours
    assert float(sq.split("; ")[1]) > 8.0 > float(ab.split("; ")[1]) > 3.0
    assert {f for f, _ in res.figures} >= {"ct_errors.png", "ct_impact.png", "ct_stick.png"}
    assert all((folder / f).stat().st_size > 1000 for f, _ in res.figures)


def test_pd_vs_ct_quick_pd_tracks_worse_than_ct_and_worse_on_the_human_sized_biped(quick_study):
    res, _ = quick_study("tzafestas-pd-vs-ct")
    rows = _rows(res)
    for tag in ("small, lambda=200", "human, lambda=150"):
        pd = rows[f"PD average tracking error, {tag}"].ours
        ct = rows[f"CT average tracking error, {tag}"].ours
        assert pd > ct > 0.0
        # Eq. (26) gains at the paper's 2 ms sampling: the local loops are unstable.
        assert rows[f"PD at T_s = 2 ms (eq. (26) gains), {tag}"].ours != "COMPLETED_DURATION"
    small = rows["PD / CT error ratio, small, lambda=200"].ours
    human = rows["PD / CT error ratio, human, lambda=150"].ours
    assert human > small  # §4.2: the heavier biped makes the local PD much worse
    assert rows["PD max |theta3 - theta3_ref| (torso drift), human, lambda=150"].ours > (
        rows["CT max |theta3 - theta3_ref|, human, lambda=150"].ours
    )  # Fig. 17
    assert res.passed
    # issue 20 item 1 on the paper-like construction: PD still worse than CT, the human / small
    # torque ratio measured 4.1 (rms), not the paper's ~10
    tag = "(paper's construction)"
    for lam_tag in ("small, lambda=200", "human, lambda=150"):
        assert rows[f"PD average tracking error, {lam_tag} {tag}"].ours > (
            rows[f"CT average tracking error, {lam_tag} {tag}"].ours)
    assert 2.0 < rows[f"CT torque human / small (rms) {tag}"].ours < 10.0


def test_stairs_quick_reports_what_each_biped_climbs(quick_study):
    res, folder = quick_study("tzafestas-stairs")
    rows = _rows(res)
    climbed = rows["stairs of 10 cm climbed, small"].ours
    assert climbed == 3 and res.passed
    r, _ = tz.climb("tzafestas-small", 0.10, stairs=3)
    assert climbed == tz.stairs_climbed(r, 0.10)  # the row is the run's count
    assert rows["contact violations, small"].ours == 0
    assert rows["trailing-foot lift-off velocity (min over impacts), small"].ours > 0.0
    assert rows["stairs of 10 cm climbed, human"].ours == 1  # lands the first stair, then slips and trips
    margins = [r.ours for q, r in rows.items() if q.startswith("best impact margin")]
    assert margins[0] < 0.0 and margins[1] < 0.0 and margins[2] > 0.0  # only the leaning torso admits one
    # The step planner's design beside it (issue 18): no held touchdown with the torso vertical
    # meets its margins at 10 cm, and its rise limit (at that tread) is below 10 cm accordingly.
    assert rows["planner: best held touchdown margin at 10 cm, torso vertical, small"].ours < 0.0
    assert 0.0 < rows["planner: largest rise with an admissible held touchdown, small"].ours < 0.10
    # issue 20 item 4: SMC against CT on the stairs at the sweep's levels (quick: 45 %). Measured:
    # with the sweep's length and COM errors neither climbs past the first stair; with mass and
    # inertia errors only both climb, SMC with half CT's error
    assert rows["stairs climbed of 3, sweep's box, e = 0.45: CT; SMC (per plant)"].ours == (
        "CT: heavy 1, draw 0 1; SMC: heavy 1, draw 0 1")
    ratio = rows["stairs, masses and inertias only, e = 0.45: CT / SMC error, first two steps, plants both "
                 "climb"].ours  # fmt: skip
    assert float(ratio.split(" to ")[0]) > 1.0
    assert rows["stairs: plants CT climbs and SMC does not (all levels, both boxes)"].ours == 0
    assert {f for f, _ in res.figures} == {"stairs_stick.png", "stairs_signals.png", "stairs_reference.png"}
    assert all((folder / f).stat().st_size > 1000 for f, _ in res.figures)


def test_settling_time_of_a_known_exponential():
    """A synthetic result: e(t) = exp(-t / 0.01) after each impact settles (5 %) at 0.01 ln 20."""

    class Fake:
        t = np.linspace(0.0, 1.0, 100001)
        impacts = [type("I", (), {"time": 0.0})(), type("I", (), {"time": 0.5})()]
        error = np.column_stack([np.exp(-(t % 0.5) / 0.01), np.zeros_like(t)])

    ts = tz.settling_times(Fake())
    assert ts == pytest.approx([0.01 * np.log(20.0)] * 2, abs=2e-5)


@pytest.mark.slow
def test_ct_bandwidth_full(tmp_path):
    res = studies.run("tzafestas-ct-bandwidth", quick=False, out=tmp_path)
    assert res.passed
    rows = _rows(res)
    # issue 20 item 1, measured (0-4 s): on the paper's construction the error returns to zero
    # within the paper's times (0.056 / 0.036 / 0.026 s against <= 0.1 / 0.05 / 0.04 s)
    tag = "(paper's construction)"
    for lam in (100, 150, 200):
        row = rows[f"error back to zero after impact, lambda={lam} {tag}"]
        assert row.ours <= row.paper


@pytest.mark.slow
def test_pd_vs_ct_full(tmp_path):
    res = studies.run("tzafestas-pd-vs-ct", quick=False, out=tmp_path)
    assert res.passed


def test_stairs_full_small_biped_climbs_ten_stairs(tmp_path):
    """Study 5 in full (fast: a 10-stair run takes well under a second once compiled)."""
    res = studies.run("tzafestas-stairs", quick=False, out=tmp_path)
    rows = _rows(res)
    assert rows["stairs of 10 cm climbed, small"].ours == 10 and res.passed
    # issue 20 item 4 (measured): SMC loses no plant CT climbs and tracks better on all 9 both
    # climb; neither climbs a plant of the sweep's box (length and COM errors)
    assert rows["stairs: plants CT climbs and SMC does not (all levels, both boxes)"].ours == 0
    assert rows["stairs: plants both climb where SMC's error is not below CT's"].ours == 0
    sweep_box = "".join(r.ours for q, r in rows.items() if q.startswith("stairs climbed of 10, sweep's"))
    assert sweep_box and " 10" not in sweep_box
    assert rows["all impacts admissible, small"].ours is True
