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

Controllers are looked up by name in the scenario registry; one that is not registered (the
sliding mode until its branch is merged) is reported as missing, never replaced by another.
"""

from __future__ import annotations

import collections
import math
from pathlib import Path

import numpy as np

from ..scenario import controller_names
from .base import StudyResult, register

NAME = "tzafestas-uncertainty-montecarlo"
#: (label, registered controller name) in the order of Fig. 34's legend, plus local PD (§5).
CONTROLLERS = (("CT", "ct"), ("SMC", "smc"), ("PD", "pd"))
#: Fig. 34's range, 10 % to 200 % in steps of 10 %, plus §4.5's 45 %.
LEVELS = tuple(sorted({round(0.1 * k, 10) for k in range(1, 21)} | {0.45}))
QUICK_LEVELS = (0.1, 0.45, 2.0)


def sweep_config(controllers, *, quick: bool) -> dict:
    """The sweep (a plain mapping for :func:`bipedlab.sweep.load_config`)."""
    return {
        "sweep": {"name": NAME, "seed": 19960401, "draws": 3 if quick else 50},
        "base": {
            "model": "tzafestas-small",
            "bandwidth": 150.0,  # lambda of Table III
            "pattern": "random",
            "steps": 3 if quick else 10,
        },
        "axes": [
            {"name": "controller", "values": list(controllers)},
            {"name": "uncertainty", "values": list(QUICK_LEVELS if quick else LEVELS)},
        ],
    }


def _level(table, controller, level):
    for d in table:
        if d["by"] == controller and math.isclose(d["x"], level):
            return d
    return None


@register(
    NAME, "Fig. 34 with Monte Carlo plants: tracking error and falls against uncertainty", "Tzafestas 1996"
)
def run(quick: bool, out: Path, progress=None) -> StudyResult:
    from ..sweep import load_config, read_results, run_sweep
    from ..sweep.plots import summarize

    res = StudyResult(NAME, "Uncertainty sweep with Monte Carlo plants (Tzafestas Fig. 34)")
    known = controller_names()
    present = [(label, c) for label, c in CONTROLLERS if c in known]
    for label, c in CONTROLLERS:
        if c not in known:
            res.notes.append(f"controller {c!r} ({label}) is not registered: not run, no numbers")
    if not present:
        res.notes.append("no controller of the study is registered")
        res.passed = False
        return res
    config = load_config(sweep_config([c for _, c in present], quick=quick))
    results = Path(out) / "runs.csv"
    summary = run_sweep(
        config, results, workers=0 if quick else None, overwrite=True, progress=bool(progress)
    )
    rows = read_results(results)
    table = summarize(rows, "uncertainty", "average_tracking_error", by="controller")
    res.settings.update(
        runs=summary.n_runs,
        draws=config.draws,
        steps=config.base["steps"],
        levels=list(QUICK_LEVELS if quick else LEVELS),
        controllers=[c for _, c in present],
        config_hash=config.hash,
        results_file=results.name,
        simulated_s_per_wall_s=round(summary.rate, 1),
    )
    for label, c in present:
        errors = sum(d["errors"] for d in table if d["by"] == c)
        if errors:
            first = next(r["error"] for r in rows if r["controller"] == c and r["status"] == "error")
            res.notes.append(f"{label} ({c!r}): {errors} runs raised instead of simulating: {first}")
    for label, c in present:
        # "fall rate" counts every run that did not complete: say which statuses those were
        ended = collections.Counter(
            r["status"] for r in rows if r["controller"] == c and not r["success"] and r["status"] != "error"
        )
        if ended:
            how = ", ".join(f"{k} {v}" for k, v in sorted(ended.items()))
            res.notes.append(f"{label}: runs that did not complete, by status: {how}")
    _paper_rows(res, table, present, quick)
    for label, c in present:
        for d in (d for d in table if d["by"] == c):
            e = f"e = {d['x']:g}"
            n = f"{d['completed']} of {d['n'] - d['errors']} plants completed"
            res.add(f"{label} mean avg tracking error, {e}", None, d["mean"], "rad", n)
            res.add(f"{label} worst avg tracking error, {e}", None, d["worst"], "rad", n)
            res.add(f"{label} fall rate, {e}", None, d["fall_rate"], "1", n)
    _figure(res, table, present, out)
    res.notes.append(
        "Not the paper's gait: the 'posture' gait of bipedlab.scenario (vertical torso, quintic "
        "swing, step-start errors blended out over 0.15 s) stands in for Tzafestas's reference "
        "(Fig. 6-8); the tracking error is the time average of sum_j |e_j| over the whole walk "
        "(Result.average_tracking_error), not over the first two steps, and over random plants, "
        "not the paper's single perturbed plant (whose pattern it does not state). The levels "
        "vary e_m = e_I only (e_l = e_d = 0), as Fig. 34 does."
    )
    return res


def _paper_rows(res, table, present, quick):
    names = dict((c, label) for label, c in present)
    ct = _level(table, "ct", 0.45) if "ct" in names else None
    smc = _level(table, "smc", 0.45) if "smc" in names else None
    note = "mean over random plants, whole walk; paper: first two steps, one plant, e_l=0.1, e_d=0.2"
    res.add("CT avg tracking error at e = 0.45", 0.0048, ct["mean"] if ct else None, "rad", note)
    res.add(
        "SMC avg tracking error at e = 0.45",
        0.0025,
        smc["mean"] if smc else "smc not registered",
        "rad",
        note,
    )
    if "smc" in names and "ct" in names:
        pairs = [(_level(table, "smc", d["x"]), d) for d in table if d["by"] == "ct"]
        below = all(s is not None and s["mean"] < c["mean"] for s, c in pairs)
        res.add("SMC below CT at every level (Fig. 34)", "yes", "yes" if below else "no", "", "")
    else:
        res.add("SMC below CT at every level (Fig. 34)", "yes", "smc not registered", "", "")
    if "pd" in names:
        high = [d for d in table if d["by"] == "pd" and d["x"] > 0.8 and d["n"] > d["errors"]]
        if high:
            rate = float(np.mean([d["fall_rate"] for d in high]))
            res.add(
                "PD fall rate above 80 % uncertainty (§5)",
                "may not keep a gait",
                rate,
                "1",
                "mean over the levels > 0.8",
            )
        else:
            res.add(
                "PD fall rate above 80 % uncertainty (§5)", "may not keep a gait", None, "1", "no PD runs"
            )
    if "ct" in names:
        ds = [d for d in table if d["by"] == "ct"]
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
    for label, c in present:
        ds = [d for d in table if d["by"] == c]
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
