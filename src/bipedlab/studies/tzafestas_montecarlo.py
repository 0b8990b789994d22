"""Tzafestas Fig. 34 as a Monte Carlo sweep: tracking error and falls against the uncertainty.

Tzafestas, Raibert & Tzafestas (1996) §4.5 raise the uncertainty of the masses and inertias
e_m = e_I from 10 % to 200 % and plot the average tracking error (the time average of
sum_j |e_j|, §4.2, Fig. 24) of computed torque and of three sliding-mode variants (Fig. 34,
CT on top). They perturb one plant per level; here every level gets ``draws`` random plants
(``pattern = "random"``: every mass and inertia scaled by its own log-uniform factor in
[1/(1+e), 1+e], ``bipedlab.models.uncertainty``), so that each level has a mean, a worst
case and a fall rate. The paper's numbers beside ours:

* §4.5: at e_m = e_I = 0.45 (with e_l = 0.10, e_d = 0.20), CT's average tracking error over
  the first two steps is 0.0048 rad, twice the sliding mode's 0.0025 rad;
* §5: "if the uncertainty level is very high (higher than 80 %) it may not be possible to
  maintain a stable gait with usual PID control";
* Fig. 34: sliding mode below computed torque at every level, the gap growing with e.

The controllers are Fig. 34's four — computed torque and the sliding mode with the integral
term over the entire region of s, over 50 % and over 20 % of the boundary layer (the ``smc``
controller with ``integral_fraction`` None, 0.5, 0.2) — plus local PD (§5). At each level the
sliding mode's bounds assume that level (e_m = e_I = e, e_l = e_d = 0: the box the plants are
drawn from), as the paper designs the law for the uncertainty it faces. Every controller walks
the same plants: one sweep per (controller, level) with a seed per level, so the comparison is
paired draw by draw. The gait is the scenario's default flat gait, Tzafestas's (§4.1,
``bipedlab.gaits.tzafestas``). Controllers are looked up by name in the scenario registry; one
that is not registered is reported as missing, never replaced by another.
"""

from __future__ import annotations

import collections
import math
from pathlib import Path

import numpy as np

from .. import papers
from ..scenario import controller_names
from .base import StudyResult, register

NAME = "tzafestas-uncertainty-montecarlo"
#: (label, registered controller name, controller_options) in the order of Fig. 34's legend
#: (top to bottom), plus local PD (§5). "Over the entire region of s" is integral_fraction None
#: (the default), not 1.0: on the paper's gait s leaves the layer for a few samples after each
#: impact, where a fraction of 1.0 would freeze the integral (docs/sliding-mode.md).
CONTROLLERS = (
    ("CT", "ct", {}),
    ("SMC", "smc", {}),
    ("SMC 50%", "smc", {"integral_fraction": 0.5}),
    ("SMC 20%", "smc", {"integral_fraction": 0.2}),
    ("PD", "pd", {}),
)
#: Issue 20 item 2: Fig. 34's sliding-mode variants under the other readings of the integral
#: (``tzafestas_smc.READINGS``; SlidingMode's integral_reset / integral_outside), tag -> runs.
#: A window's reading changes nothing without a window, so "b-*" and "a+b-*" run the 50 % and 20 %
#: windows only and take the full integral from the default's and from reading a's runs.
READING_CONTROLLERS = (
    ("SMC [a]", "smc", {"integral_reset": "never"}),
    ("SMC 50% [a]", "smc", {"integral_fraction": 0.5, "integral_reset": "never"}),
    ("SMC 20% [a]", "smc", {"integral_fraction": 0.2, "integral_reset": "never"}),
    ("SMC 50% [b-reset]", "smc", {"integral_fraction": 0.5, "integral_outside": "reset"}),
    ("SMC 20% [b-reset]", "smc", {"integral_fraction": 0.2, "integral_outside": "reset"}),
    ("SMC 50% [b-drop]", "smc", {"integral_fraction": 0.5, "integral_outside": "drop"}),
    ("SMC 20% [b-drop]", "smc", {"integral_fraction": 0.2, "integral_outside": "drop"}),
    ("SMC 50% [a+b-reset]", "smc", {"integral_fraction": 0.5, "integral_reset": "never",
                                    "integral_outside": "reset"}),
    ("SMC 20% [a+b-reset]", "smc", {"integral_fraction": 0.2, "integral_reset": "never",
                                    "integral_outside": "reset"}),
    ("SMC 50% [a+b-drop]", "smc", {"integral_fraction": 0.5, "integral_reset": "never",
                                   "integral_outside": "drop"}),
    ("SMC 20% [a+b-drop]", "smc", {"integral_fraction": 0.2, "integral_reset": "never",
                                   "integral_outside": "drop"}),
)  # fmt: skip
#: Per reading, Fig. 34's four (CT, all, 50 %, 20 %) -> the variant whose runs give each.
READINGS = {
    "a": ("CT", "SMC [a]", "SMC 50% [a]", "SMC 20% [a]"),
    "b-reset": ("CT", "SMC", "SMC 50% [b-reset]", "SMC 20% [b-reset]"),
    "b-drop": ("CT", "SMC", "SMC 50% [b-drop]", "SMC 20% [b-drop]"),
    "a+b-reset": ("CT", "SMC [a]", "SMC 50% [a+b-reset]", "SMC 20% [a+b-reset]"),
    "a+b-drop": ("CT", "SMC [a]", "SMC 50% [a+b-drop]", "SMC 20% [a+b-drop]"),
}
#: Draws per level of the main controllers, and of the readings' variants (the first
#: READING_DRAWS of the same plants: CPU time; draw k is the same plant whatever the count).
DRAWS = 50
READING_DRAWS = 20
SEED = 19960401
#: Fig. 34's range, 10 % to 200 % in steps of 10 %, plus §4.5's 45 %.
LEVELS = tuple(sorted({round(0.1 * k, 10) for k in range(1, 21)} | {0.45}))
QUICK_LEVELS = (0.1, 0.45, 2.0)


def sweep_config(controller: str, options: dict, level: float, seed: int, *, quick: bool,
                 draws: int = DRAWS) -> dict:
    """The sweep of one controller at one level (a plain mapping for :func:`bipedlab.sweep.load_config`).

    ``draws`` random plants at uncertainty ``level``; the sliding mode's bounds are set to the
    plants' box (e_m = e_I = level, e_l = e_d = 0). The run seeds depend on ``seed`` and the
    draw only, so every controller given the same ``seed`` walks the same plants.
    """
    opts = dict(options)
    if controller == "smc":
        opts.update(e_m=float(level), e_I=float(level), e_l=0.0, e_d=0.0)
    return {
        "sweep": {"name": NAME, "seed": int(seed), "draws": 3 if quick else int(draws)},
        "base": {
            "model": "tzafestas-small",
            "bandwidth": 150.0,  # lambda of Table III
            "pattern": "random",
            "steps": 3 if quick else 10,
            "controller_options": opts,
        },
        "axes": [
            {"name": "controller", "values": [controller]},
            {"name": "uncertainty", "values": [float(level)]},
        ],
    }


def _level(table, controller, level):
    for d in table:
        if d["by"] == controller and math.isclose(d["x"], level):
            return d
    return None


@register(
    NAME, "Fig. 34 with Monte Carlo plants: tracking error and falls against uncertainty", papers.TZAFESTAS
)
def run(quick: bool, out: Path, progress=None) -> StudyResult:
    from ..sweep import load_config, read_results, run_sweep
    from ..sweep.plots import summarize
    from ..sweep.store import write_table

    res = StudyResult(NAME, "Uncertainty sweep with Monte Carlo plants (Tzafestas Fig. 34)")
    known = controller_names()
    present = [(label, c, o) for label, c, o in CONTROLLERS if c in known]
    for label, c, _ in CONTROLLERS:
        if c not in known:
            res.notes.append(f"controller {c!r} ({label}) is not registered: not run, no numbers")
    if not present:
        res.notes.append("no controller of the study is registered")
        res.passed = False
        return res
    levels = QUICK_LEVELS if quick else LEVELS
    parts = Path(out) / "runs"
    parts.mkdir(parents=True, exist_ok=True)
    rows, n_runs, sim_s, wall_s, hashes = [], 0, 0.0, 0.0, {}
    readings = [v for v in READING_CONTROLLERS if v[1] in known]
    draws_of = {label: DRAWS for label, _, _ in present} | {label: READING_DRAWS for label, _, _ in readings}
    for label, c, options in present + readings:
        for k, level in enumerate(levels):
            if callable(progress):
                progress(f"{label}, e = {level:g}")
            spec = sweep_config(c, options, level, SEED + k, quick=quick, draws=draws_of[label])
            config = load_config(spec)
            part = parts / f"{_slug(label)}-e{level:g}.csv"
            summary = run_sweep(config, part, workers=0, overwrite=True, progress=False)
            n_runs += summary.n_runs
            sim_s += summary.sim_seconds
            wall_s += summary.wall_seconds
            hashes[f"{label}, e = {level:g}"] = config.hash
            rows += [r | {"variant": label} for r in read_results(part)]
    results = Path(out) / "runs.csv"
    write_table(rows, results)
    table = summarize(rows, "uncertainty", "average_tracking_error", by="variant")
    res.settings.update(
        runs=n_runs,
        draws=3 if quick else DRAWS,
        draws_per_variant={label: 3 if quick else n for label, n in draws_of.items()},
        steps=3 if quick else 10,
        levels=list(levels),
        controllers=[label for label, _, _ in present + readings],
        controller_options={label: dict(o) for label, _, o in present + readings},
        seeds={f"e = {lv:g}": SEED + k for k, lv in enumerate(levels)},
        config_hashes=hashes,
        results_file=results.name,
        simulated_s_per_wall_s=round(sim_s / wall_s, 1) if wall_s > 0 else float("nan"),
    )
    for label, _, _ in present + readings:
        errors = sum(d["errors"] for d in table if d["by"] == label)
        if errors:
            first = next(r["error"] for r in rows if r["variant"] == label and r["status"] == "error")
            res.notes.append(f"{label}: {errors} runs raised instead of simulating: {first}")
    for label, _, _ in present + readings:
        # "fall rate" counts every run that did not complete: say which statuses those were
        ended = collections.Counter(
            r["status"] for r in rows if r["variant"] == label and not r["success"] and r["status"] != "error"
        )
        if ended:
            how = ", ".join(f"{k} {v}" for k, v in sorted(ended.items()))
            res.notes.append(f"{label}: runs that did not complete, by status: {how}")
    _paper_rows(res, table, present, rows)
    _reading_rows(res, rows, levels, {label for label, _, _ in present + readings},
                  3 if quick else READING_DRAWS)  # fmt: skip
    for label, _, _ in present + readings:
        for d in (d for d in table if d["by"] == label):
            e = f"e = {d['x']:g}"
            n = f"{d['completed']} of {d['n'] - d['errors']} plants completed"
            res.add(f"{label} mean avg tracking error, {e}", None, d["mean"], "rad", n)
            res.add(f"{label} worst avg tracking error, {e}", None, d["worst"], "rad", n)
            res.add(f"{label} fall rate, {e}", None, d["fall_rate"], "1", n)
    _figure(res, table, present, out)
    res.notes.append(
        "The paper's gait (bipedlab.gaits.tzafestas, the scenario's default flat gait). The tracking "
        "error is the time average of sum_j |e_j| over the whole walk (Result.average_tracking_error), "
        "not over the first two steps, and over random plants, not the paper's single perturbed plant "
        "(whose pattern it does not state). The levels vary e_m = e_I only (e_l = e_d = 0), as Fig. 34 "
        "does; the sliding mode's bounds assume the level."
    )
    return res


def _reading_rows(res, rows, levels, names, draws):
    """Issue 20 item 2: Fig. 34's order under each reading of the integral, on paired plants.

    Per reading and level, the means of CT and of the reading's three SMC variants over the draws
    (of the first ``draws``, which every variant ran) on which all four completed; the default
    reading's four on the same draws beside them. Counted: the levels where the 20 % window is
    the best SMC variant (the paper's finding) and where the full order CT > all > 50 % > 20 %
    holds.
    """
    default = ("CT", "SMC", "SMC 50%", "SMC 20%")

    def by_draw(label, level):
        return {r["draw"]: r for r in rows if r["variant"] == label and math.isclose(r["uncertainty"], level)
                and r["draw"] < draws}  # fmt: skip

    for tag, labels in READINGS.items():
        if not set(labels) | set(default) <= names:
            continue
        best20 = order = n = 0
        cells = []
        for lv in levels:
            runs = {lab: by_draw(lab, lv) for lab in set(labels) | set(default)}
            common = [d for d in range(draws)
                      if all(d in runs[lab] and runs[lab][d]["success"] for lab in runs)]  # fmt: skip
            if not common:
                continue
            mean = {lab: float(np.mean([runs[lab][d]["average_tracking_error"] for d in common]))
                    for lab in runs}  # fmt: skip
            vals = [mean[lab] for lab in labels]
            n += 1
            best20 += bool(vals[3] < vals[1] and vals[3] < vals[2])
            order += bool(vals[0] > vals[1] > vals[2] > vals[3])
            cells.append(f"{lv:g}: " + " / ".join(f"{v:.3g}" for v in vals) + " (default "
                         + " / ".join(f"{mean[lab]:.3g}" for lab in default[1:]) + f"; {len(common)} draws)")
        res.add(f"reading {tag}: means CT / all / 50% / 20% per level (paired draws)", None,
                "; ".join(cells), "rad",
                f"the first {draws} draws, those all of CT, the reading's and the default's SMC variants "
                "completed; in brackets the default reading's all / 50% / 20% on the same draws")  # fmt: skip
        res.add(f"reading {tag}: 20% window the best SMC variant (paired means)", "every level (Fig. 34)",
                f"{best20} of {n} levels", "")  # fmt: skip
        res.add(f"reading {tag}: Fig. 34's order CT > all > 50% > 20% (paired means)", "every level",
                f"{order} of {n} levels", "")  # fmt: skip


def _slug(label: str) -> str:
    return "".join(ch if ch.isalnum() else "-" for ch in label.lower()).strip("-")


def _paired(rows, a: str, b: str, level: float):
    """(draws where both completed, draws where a's error < b's) for variants a, b at ``level``."""
    def runs(v):
        return {r["draw"]: r for r in rows if r["variant"] == v and math.isclose(r["uncertainty"], level)}

    ra, rb = runs(a), runs(b)
    both = [k for k in ra if k in rb and ra[k]["success"] and rb[k]["success"]]
    better = sum(ra[k]["average_tracking_error"] < rb[k]["average_tracking_error"] for k in both)
    return len(both), better


def _paper_rows(res, table, present, rows):
    names = {label for label, _, _ in present}
    ct = _level(table, "CT", 0.45) if "CT" in names else None
    smc = _level(table, "SMC", 0.45) if "SMC" in names else None
    note = "mean over random plants, whole walk; paper: first two steps, one plant, e_l=0.1, e_d=0.2"
    res.add("CT avg tracking error at e = 0.45", 0.0048, ct["mean"] if ct else None, "rad", note)
    res.add("SMC avg tracking error at e = 0.45", 0.0025, smc["mean"] if smc else "smc not registered",
            "rad", note)  # fmt: skip
    smcs = [label for label, c, _ in present if c == "smc"]
    if smcs and "CT" in names:
        levels = sorted({d["x"] for d in table if d["by"] == "CT"})
        for label in smcs:
            below = [lv for lv in levels if (_level(table, label, lv) or {}).get("mean", math.nan)
                     < _level(table, "CT", lv)["mean"]]  # fmt: skip
            res.add(f"{label} mean below CT's (Fig. 34)", "at every level",
                    f"{len(below)} of {len(levels)} levels", "",
                    "levels where both have completed walks: NaN compares false")  # fmt: skip
            pairs = [_paired(rows, label, "CT", lv) for lv in levels]
            both, better = sum(p[0] for p in pairs), sum(p[1] for p in pairs)
            res.add(f"{label} error below CT's, paired draws where both walk", "every draw",
                    f"{better} of {both}", "", "same plant for both controllers (same seed)")  # fmt: skip
            gap = [_level(table, label, lv)["fall_rate"] - _level(table, "CT", lv)["fall_rate"]
                   for lv in levels]  # fmt: skip
            res.add(f"{label} fall rate minus CT's, mean over levels", None, float(np.mean(gap)), "1",
                    "positive: the SMC falls more often")  # fmt: skip
        if "SMC" in names:
            # "SMC's advantage grows with uncertainty" (Fig. 34): the gap and the ratio, per level
            cells = []
            for lv in levels:
                c, m = _level(table, "CT", lv)["mean"], (_level(table, "SMC", lv) or {}).get("mean", math.nan)
                if np.isfinite(c) and np.isfinite(m) and m > 0:
                    cells.append(f"{lv:g}: {c - m:.3g} / {c / m:.2g}")
            res.add("CT - SMC gap (rad) / CT / SMC ratio of the means, per level", "the gap grows with e",
                    "; ".join(cells), "",
                    "the gap grows while the ratio falls: larger absolutely, smaller relatively")  # fmt: skip
        order = [label for label in ("CT", "SMC", "SMC 50%", "SMC 20%") if label in names]
        if len(order) == 4:
            ranked = []
            for lv in levels:
                means = {lab: _level(table, lab, lv)["mean"] for lab in order}
                if all(np.isfinite(v) for v in means.values()):
                    ranked.append(sorted(order, key=lambda lab: -means[lab]) == order)
            res.add("Fig. 34's order CT > SMC > SMC 50% > SMC 20% (means)", "every level",
                    f"{sum(ranked)} of {len(ranked)} levels", "",
                    "levels where all four have completed walks")  # fmt: skip
    else:
        res.add("SMC below CT at every level (Fig. 34)", "yes", "smc not registered", "", "")
    if "PD" in names:
        high = [d for d in table if d["by"] == "PD" and d["x"] > 0.8 and d["n"] > d["errors"]]
        if high:
            rate = float(np.mean([d["fall_rate"] for d in high]))
            res.add("PD fall rate above 80 % uncertainty (§5)", "may not keep a gait", rate, "1",
                    "mean over the levels > 0.8")  # fmt: skip
        else:
            res.add("PD fall rate above 80 % uncertainty (§5)", "may not keep a gait", None, "1",
                    "no PD runs")  # fmt: skip
    if "CT" in names:
        ds = [d for d in table if d["by"] == "CT"]
        grows = ds[-1]["mean"] > ds[0]["mean"] if len(ds) > 1 else None
        res.add(
            "CT error larger at 200 % than at 10 % (Fig. 34)",
            "yes",
            None if grows is None else ("yes" if grows else "no"),
            "",
            f"{ds[0]['mean']:.4g} rad at e = {ds[0]['x']:g}, {ds[-1]['mean']:.4g} rad at e = {ds[-1]['x']:g}",
        )


def _figure(res, table, present, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_e, ax_f) = plt.subplots(1, 2, figsize=(11, 4.2))
    for label, _, _ in present:
        ds = [d for d in table if d["by"] == label]
        x = [100 * d["x"] for d in ds]
        if not any(d["n"] > d["errors"] for d in ds):
            label = f"{label} (no run simulated, see the notes)"
        (line,) = ax_e.plot(x, [d["mean"] for d in ds], "o-", label=f"{label} mean")
        ax_e.plot(x, [d["worst"] for d in ds], "--", color=line.get_color(), label=f"{label} worst")
        ax_f.plot(x, [100 * d["fall_rate"] for d in ds], "o-", color=line.get_color(), label=label)
    ax_e.set_xlabel("uncertainty e_m = e_I (%)")
    ax_e.set_ylabel("average tracking error (rad)")
    ax_e.set_title("completed walks, random plants")
    ax_f.set_xlabel("uncertainty e_m = e_I (%)")
    ax_f.set_ylabel("plants that did not complete the walk (%)")
    ax_f.set_ylim(-3, 103)
    for ax in (ax_e, ax_f):
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(Path(out) / "montecarlo.png", dpi=120)
    plt.close(fig)
    res.figures.append(("montecarlo.png", "Fig. 34 with Monte Carlo plants: mean and worst error, fall rate"))
