"""The Tzafestas sliding-mode studies (§4.4-4.5) on the paper's gait: quick forms in CI, full
forms on demand."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bipedlab import models
from bipedlab.studies import tzafestas_smc as T
from bipedlab.studies.base import run


def _rows(out):
    data = json.loads((out / "results.json").read_text())
    return data, {r["quantity"]: r for r in data["rows"]}


def test_the_studies_use_the_papers_gait_without_blend():
    """gait_plan is the registered Tzafestas gait: its references start at the post-impact
    posture, so no blend is used and the raw error is the one compared with the paper."""
    from bipedlab.scenario import Scenario

    for name in ("tzafestas-small", "tzafestas-human"):
        plan, ref = T.gait_plan(name), Scenario(model=name, gait="tzafestas").gait_plan()
        assert plan.blend == 0.0
        assert np.array_equal(plan.theta0, ref.theta0) and np.array_equal(plan.outputs, ref.outputs)
        ctrl = T.controller("all", models.get(name), plan)
        assert ctrl.blend == 0.0 and ctrl.integral_fraction is None


def test_smc_vs_ct_quick(tmp_path, capsys):
    """Through the command line, ``bipedlab study tzafestas-smc-vs-ct --quick --out DIR``."""
    from bipedlab.cli import main

    rc = main(["study", "tzafestas-smc-vs-ct", "--quick", "--out", str(tmp_path)])
    assert "average tracking error, SMC (heavy plant)" in capsys.readouterr().out
    data, rows = _rows(tmp_path)
    assert rc == (0 if data["passed"] else 1)
    smc = rows["average tracking error, SMC (heavy plant)"]
    ct = rows["average tracking error, CT (heavy plant)"]
    assert smc["paper"] == 0.0025 and ct["paper"] == 0.0048
    # Fig. 24 vs 29: SMC tracks better than CT at Table III's 45 % (the paper: by a factor 1.9).
    assert smc["ours"] < ct["ours"]
    assert rows["CT / SMC error ratio (heavy plant)"]["ours"] == pytest.approx(ct["ours"] / smc["ours"])
    # Fig. 24's "zero final value" against Fig. 29's nonzero steady state: SMC's late error smaller.
    late = {law: rows[f"error after the impact transient, {law}"]["ours"] for law in ("SMC", "CT")}
    assert late["SMC"] < late["CT"]
    # After the impact transient the surfaces are inside the layer (Fig. 25).
    assert rows["largest |s_i| / Phi_i later than 0.05 s into a step"]["ours"] <= 1.0
    # Plants of Table III's box on which SMC walks the quick form's 10 steps, on each biped.
    for name, what in ((n, w) for n in ("tzafestas-small", "tzafestas-human")
                       for w in ("heavy", "torso-light", "random draw 2")):  # fmt: skip
        row = rows[f"{name}, {what}: steps under SMC (Table III plant)"]
        assert row["ours"] == row["paper"] == 10, row
    # "passed" is the paper's claims: SMC below CT, and SMC walks wherever CT walks.
    lost = sum(rows[f"{n}: plants CT walks and SMC does not"]["ours"]
               for n in ("tzafestas-small", "tzafestas-human"))  # fmt: skip
    assert data["passed"] is (smc["ours"] < ct["ours"] and lost == 0)
    for fig in data["figures"]:
        assert (tmp_path / fig["file"]).stat().st_size > 1000
    # issue 20 item 1, the paper-like construction: SMC still below CT on the heavy corner
    # (measured CT 0.0044 rad, near the paper's 0.0048; SMC 0.0010 against its 0.0025)
    tag = "(paper's construction)"
    assert rows[f"average tracking error, SMC (heavy plant) {tag}"]["ours"] < (
        rows[f"average tracking error, CT (heavy plant) {tag}"]["ours"])


def test_uncertainty_sweep_quick(quick_study):
    res, folder = quick_study("tzafestas-uncertainty-sweep")
    _, rows = _rows(folder)
    runs = json.loads((folder / "runs.json").read_text())
    assert len(runs) == len(T.LEVELS_QUICK) * len(T.variants()) * (len(T.PATTERNS) + 2)
    _check_readings(rows, runs, T.LEVELS_QUICK)
    # The acceptance rows agree with the runs they summarise, plant by plant.
    labels = list(T.FIG34)
    better = survive = True
    for level in T.LEVELS_QUICK:
        for r_ct in (r for r in runs if r["level"] == level and r["controller"] == "CT" and r["walks"]):
            for label in labels[1:]:
                r = next(x for x in runs if (x["level"], x["controller"], x["pattern"], x["seed"])
                         == (level, label, r_ct["pattern"], r_ct["seed"]))  # fmt: skip
                survive &= r["walks"]
                better &= (not r["walks"]) or r["error"] < r_ct["error"]
    assert rows["SMC walks on every plant where CT walks (all levels, all variants)"]["ours"] is survive
    q = "SMC error below CT's on every plant where both walk (all levels, all variants)"
    assert rows[q]["ours"] is better
    assert res.passed is (better and survive)
    # At 45 % SMC with the integral over all of s is better than CT on every plant where both walk
    # (the Table III comparison).
    pairs = 0
    for r_ct in (r for r in runs if r["level"] == 0.45 and r["controller"] == "CT" and r["walks"]):
        r = next(x for x in runs if (x["level"], x["controller"], x["pattern"], x["seed"])
                 == (0.45, labels[1], r_ct["pattern"], r_ct["seed"]))  # fmt: skip
        if r["walks"]:
            pairs += 1
            assert r["error"] < r_ct["error"], (r, r_ct)
    assert pairs >= 2


def _reading_cells(runs, levels, tag):
    """Per level and plant set (corners: max, draws: mean), over the plants CT and the reading's
    three SMC variants all walk: the four errors (CT, all, 50 %, 20 %), recomputed from the runs."""
    runs_of = T.reading_labels(tag)
    cells = {}
    for level in levels:
        for random in (False, True):
            mine = [r for r in runs if r["level"] == level and (r["pattern"] == "random") == random]
            plants = sorted({(r["pattern"], r["seed"] if r["seed"] is not None else -1) for r in mine})

            def run_of(label, plant, mine=mine):
                def key(r):
                    return r["pattern"], r["seed"] if r["seed"] is not None else -1

                return next(r for r in mine if r["controller"] == runs_of[label] and key(r) == plant)

            common = [p for p in plants if all(run_of(lab, p)["walks"] for lab in runs_of)]
            agg = np.mean if random else np.max
            cells[level, random] = [float(agg([run_of(lab, p)["error"] for p in common])) if common
                                    else float("nan") for lab in runs_of]  # fmt: skip
    return cells


def _check_readings(rows, runs, levels):
    """The readings' rows (issue 20 item 2) agree with the runs: errors, order, 20 % best count."""
    for tag, (what_tag, _) in ({"default": T.DEFAULT_READING} | T.READINGS).items():
        cells = _reading_cells(runs, levels, tag)
        labels = list(T.reading_labels(tag))
        best = order = n = 0
        for (level, random), vals in cells.items():
            what = "random draws, mean" if random else "worst-case patterns, max"
            for label, v in zip(labels[1:], vals[1:], strict=True):
                got = rows[f"e={level:g} {what}: {label}, average tracking error"]["ours"]
                assert (got is None and np.isnan(v)) or got == pytest.approx(v, rel=1e-12)
            if np.all(np.isfinite(vals)):
                n += 1
                best += vals[3] < vals[1] and vals[3] < vals[2]
                order += vals[0] > vals[1] > vals[2] > vals[3]
        q = f"reading {tag} (integral {what_tag}): 20 % window the best SMC variant"
        assert rows[q]["ours"] == f"{best} of {n} level/plant-set cells"
        assert rows[f"reading {tag}: Fig. 34's order CT > all > 50% > 20%"]["ours"] == f"{order} of {n} cells"


def test_late_step_error_counts_only_samples_past_the_settling_time():
    """Hand check of late_step_error on a real run: the mean of sum |e_j| over the samples at least
    ``after`` s into their step, up to t_max; a negative ``after`` is refused."""
    est = models.get("tzafestas-small")
    plan = T.gait_plan("tzafestas-small")
    r = T.walk(est, T.controller(None, est, plan), plan, 2)
    start = np.array([0.0] + [i.time for i in r.impacts])[r.step]
    err = np.abs(r.error).sum(axis=1)
    keep = np.isfinite(err) & (r.t - start >= 0.05)
    assert T.late_step_error(r, 0.05) == pytest.approx(err[keep].mean(), rel=1e-12)
    t1 = r.impacts[0].time
    first = keep & (r.t <= t1)
    assert T.late_step_error(r, 0.05, t_max=t1) == pytest.approx(err[first].mean(), rel=1e-12)
    # after = 0 keeps every sample: the plain mean (the samples within 0.05 s of a step's start
    # differ, so the two means differ). Since the references start at the post-impact state, the
    # error right after an impact no longer dominates on the nominal model (docs/sliding-mode.md).
    every = np.isfinite(err)
    assert T.late_step_error(r, 0.0) == pytest.approx(err[every].mean(), rel=1e-12)
    assert T.late_step_error(r, 0.0) != pytest.approx(T.late_step_error(r, 0.05), rel=1e-3)
    with pytest.raises(ValueError, match="after"):
        T.late_step_error(r, -0.1)


@pytest.mark.slow
def test_smc_vs_ct_full(tmp_path):
    run("tzafestas-smc-vs-ct", quick=False, out=tmp_path)
    _, rows = _rows(tmp_path)
    # On every corner of the box where both walk, SMC tracks better than CT.
    for pattern in T.PATTERNS[1:]:
        ratio = rows[f"CT / SMC error ratio, {pattern} plant"]["ours"]
        assert ratio is None or ratio > 1.0
    for name in ("tzafestas-small", "tzafestas-human"):
        walked = rows[f"{name}: plants walked 50 steps, SMC / CT"]["ours"]
        assert not walked.startswith("0 /"), walked


@pytest.mark.slow
def test_uncertainty_sweep_full(tmp_path):
    run("tzafestas-uncertainty-sweep", quick=False, out=tmp_path)
    _, rows = _rows(tmp_path)
    # At 45 %, where both walk, SMC (integral over all s) tracks better than CT.
    for what in ("worst-case patterns, max", "random draws, mean"):
        c = rows[f"e=0.45 {what}: CT, average tracking error"]["ours"]
        s = rows[f"e=0.45 {what}: SMC, integral over all s, average tracking error"]["ours"]
        assert s < c


@pytest.mark.slow
def test_uncertainty_sweep_full_readings_of_the_integral(tmp_path):
    """Issue 20 item 2, as measured (docs/reproductions/tzafestas.md, "Fig. 34's integral
    windows"): under no reading of the integral is the 20 % window the best SMC variant in any
    cell, and the reading with the constant fixed once at t = 0 loses plants that the default
    (reset at every step) walks: s leaves the layer at the first impact and the robot slips."""
    run("tzafestas-uncertainty-sweep", quick=False, out=tmp_path)
    _, rows = _rows(tmp_path)
    runs = json.loads((tmp_path / "runs.json").read_text())
    _check_readings(rows, runs, T.LEVELS)
    lost = {}
    for tag, (what_tag, _) in T.READINGS.items():
        best = rows[f"reading {tag} (integral {what_tag}): 20 % window the best SMC variant"]["ours"]
        assert best.startswith("0 of "), (tag, best)
        q = f"reading {tag}: plants where CT walks and SMC does not (all levels, variants)"
        lost[tag] = rows[q]["ours"]
    # measured: 39 for a, a+b-reset, a+b-drop; 3 for b-reset, b-drop; 0 for the default
    assert rows["SMC walks on every plant where CT walks (all levels, all variants)"]["ours"] is True
    q = f"reading default (integral {T.DEFAULT_READING[0]}): 20 % window the best SMC variant"
    assert rows[q]["ours"] == "1 of 12 level/plant-set cells"  # 70 % draws, by 0.02 % (a tie, in effect)
    assert min(lost.values()) > 0
    assert min(lost[t] for t in lost if t.startswith("a")) > max(lost[t] for t in lost if t.startswith("b"))
