"""The Monte Carlo form of Tzafestas Fig. 34 (study tzafestas-uncertainty-montecarlo) and the
sweep figures."""

from __future__ import annotations

import json
import math

import pytest

import bipedlab.studies.tzafestas_montecarlo as mc
from bipedlab import studies
from bipedlab.scenario import controller_names
from bipedlab.sweep import read_results
from bipedlab.sweep.plots import plot_results, summarize


def _check(out, quick):
    data = json.loads((out / "results.json").read_text())
    rows = {r["quantity"]: r for r in data["rows"]}
    runs = read_results(out / data["settings"]["results_file"])
    levels = mc.QUICK_LEVELS if quick else mc.LEVELS
    known = controller_names()
    present = [(label, c, o) for label, c, o in mc.CONTROLLERS + mc.READING_CONTROLLERS if c in known]
    draws_of = data["settings"]["draws_per_variant"]
    assert set(draws_of) == {label for label, _, _ in present}
    assert len(runs) == len(levels) * sum(draws_of.values())
    assert all(draws_of[label] == data["settings"]["draws"] for label, c, _ in mc.CONTROLLERS if c in known)
    for label, c, _ in mc.CONTROLLERS:
        if c not in known:  # reported, not faked
            assert any(f"{c!r} ({label}) is not registered" in n for n in data["notes"])
            assert not any(r["variant"] == label for r in runs)
    # each level's numbers recomputed by hand from the raw rows
    for label, c, options in present:
        for e in levels:
            mine = [r for r in runs if r["variant"] == label and math.isclose(r["uncertainty"], e)]
            assert {r["controller"] for r in mine} == {c}
            for r in mine:  # the variant's options, and SMC's bounds at the plants' level
                opts = json.loads(r["scenario"])["scenario"]["controller_options"]
                assert {k: opts[k] for k in options} == options
                if c == "smc":
                    assert opts["e_m"] == opts["e_I"] == e and opts["e_l"] == opts["e_d"] == 0.0
            physics = [r for r in mine if r["status"] != "error"]
            done = [r["average_tracking_error"] for r in physics if r["status"].startswith("completed")]
            key = f"e = {e:g}"
            mean = rows[f"{label} mean avg tracking error, {key}"]["ours"]
            worst = rows[f"{label} worst avg tracking error, {key}"]["ours"]
            fall = rows[f"{label} fall rate, {key}"]["ours"]
            if done:
                assert mean == pytest.approx(sum(done) / len(done), rel=1e-12)
                assert worst == max(done)
            else:
                assert mean is None and worst is None
            if physics:
                assert fall == pytest.approx(1 - len(done) / len(physics), rel=1e-12)
    # Paired plants: at each level and draw every controller walks the same plant (same seed).
    for e in levels:
        for d in range(data["settings"]["draws"]):
            seeds = {r["seed"] for r in runs if math.isclose(r["uncertainty"], e) and r["draw"] == d}
            assert len(seeds) == 1, (e, d, seeds)
    _check_readings(rows, runs, levels, min(draws_of.values()))
    assert rows["CT avg tracking error at e = 0.45"]["paper"] == 0.0048
    assert rows["SMC avg tracking error at e = 0.45"]["paper"] == 0.0025
    assert (out / "montecarlo.png").stat().st_size > 10_000
    # issue 20 item 2's wording: the gap and the ratio per level, recomputed from the rows
    gap = rows["CT - SMC gap (rad) / CT / SMC ratio of the means, per level"]["ours"]
    for cell in filter(None, gap.split("; ")):
        e, vals = cell.split(": ")
        ct = rows[f"CT mean avg tracking error, e = {e}"]["ours"]
        smc = rows[f"SMC mean avg tracking error, e = {e}"]["ours"]
        g, r = (float(v) for v in vals.split(" / "))
        assert g == pytest.approx(ct - smc, rel=1e-2) and r == pytest.approx(ct / smc, rel=5e-2)
    return data, runs


def _check_readings(rows, runs, levels, draws):
    """Issue 20 item 2's rows recomputed from the raw runs: per reading, the paired means of CT and
    its three SMC variants, the levels where the 20 % window is best and where Fig. 34's order holds."""
    default = ("CT", "SMC", "SMC 50%", "SMC 20%")
    for tag, labels in mc.READINGS.items():
        best = order = n = 0
        for e in levels:
            def done(label, d, e=e):
                r = [x for x in runs if x["variant"] == label and math.isclose(x["uncertainty"], e)
                     and x["draw"] == d]  # fmt: skip
                return r[0] if r and r[0]["success"] else None

            common = [d for d in range(draws) if all(done(lab, d) for lab in set(labels) | set(default))]
            if not common:
                continue
            m = [sum(done(lab, d)["average_tracking_error"] for d in common) / len(common) for lab in labels]
            n += 1
            best += m[3] < m[1] and m[3] < m[2]
            order += m[0] > m[1] > m[2] > m[3]
        q = f"reading {tag}: 20% window the best SMC variant (paired means)"
        assert rows[q]["ours"] == f"{best} of {n} levels"
        q = f"reading {tag}: Fig. 34's order CT > all > 50% > 20% (paired means)"
        assert rows[q]["ours"] == f"{order} of {n} levels"


def test_quick_study_reports_mean_worst_and_fall_rate_per_level(quick_study):
    res, folder = quick_study(mc.NAME)
    assert res.settings["runs"] == len(res.settings["controllers"]) * 3 * 3
    assert len(res.settings["controllers"]) == len(mc.CONTROLLERS) + len(mc.READING_CONTROLLERS)
    _check(folder, quick=True)


@pytest.mark.slow
def test_full_study(tmp_path):
    res = studies.run(mc.NAME, quick=False, out=tmp_path)
    assert res.settings["draws"] == 50 and len(res.settings["levels"]) == 21
    data, _ = _check(tmp_path, quick=False)
    rows = {r["quantity"]: r for r in data["rows"]}
    assert {data["settings"]["draws_per_variant"][label] for label, _, _ in mc.READING_CONTROLLERS} == {20}
    # Issue 20 item 2, as measured (docs/reproductions/tzafestas.md, "Fig. 34's integral windows"):
    # under no reading of the integral is the 20 % window the best sliding mode at any level.
    for tag in mc.READINGS:
        q = f"reading {tag}: 20% window the best SMC variant (paired means)"
        assert rows[q]["ours"] == "0 of 21 levels"


def test_sweep_figures_and_summary(tmp_path):
    rows = [
        {"controller": c, "uncertainty": e, "status": s, "success": s.startswith("completed"), "m": m}
        for c, e, s, m in [
            ("a", 0.1, "completed_steps", 1.0),
            ("a", 0.1, "completed_steps", 3.0),
            ("a", 0.1, "fell", 100.0),  # a fall: counted in the fall rate, not in the mean
            ("a", 0.1, "error", float("nan")),  # an error: in neither
            ("a", 0.5, "slipped", 0.2),
            ("b", 0.1, "completed_steps", 2.0),
        ]
    ]
    table = summarize(rows, "uncertainty", "m", by="controller")
    a1 = next(d for d in table if d["by"] == "a" and d["x"] == 0.1)
    assert (a1["n"], a1["completed"], a1["errors"]) == (4, 2, 1) and a1["worst_run"] is None
    assert a1["mean"] == 2.0 and a1["worst"] == 3.0 and a1["fall_rate"] == pytest.approx(1 / 3)
    a5 = next(d for d in table if d["by"] == "a" and d["x"] == 0.5)
    assert a5["fall_rate"] == 1.0 and math.isnan(a5["mean"])
    with pytest.raises(ValueError, match="metric column 'nope' is not in the results"):
        summarize(rows, "uncertainty", "nope")


def test_plot_results_file(tmp_path):
    from bipedlab.sweep import load_config, run_sweep

    config = load_config(
        {
            "sweep": {"seed": 3, "draws": 2},
            "base": {"steps": 2, "pattern": "random"},
            "axes": [
                {"name": "uncertainty", "values": [0.2, 1.5]},
                {"name": "initial.speed_scale", "values": [1.0, 2.0]},
            ],
        }
    )
    out = tmp_path / "r.csv"
    run_sweep(config, out, workers=0, progress=False)
    files = plot_results(out, tmp_path / "fig")
    assert [f.name for f in files] == ["average_tracking_error.png", "fall_rate.png", "summary.txt"]
    assert all(f.stat().st_size > 5_000 for f in files[:2])
    rows = read_results(out)
    lines = files[2].read_text().splitlines()
    assert len(lines) == 1 + 2  # header + 2 levels (x = uncertainty; no string axis: no curves)
    worst = max(
        (r for r in rows if r["success"] and r["uncertainty"] == 0.2),
        key=lambda r: r["average_tracking_error"],
    )
    table = summarize(rows, "uncertainty", "average_tracking_error")
    assert next(d for d in table if d["x"] == 0.2)["worst_run"] == worst["run_index"]
