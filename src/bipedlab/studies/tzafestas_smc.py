"""Tzafestas §4.4-4.5: sliding mode against computed torque under parametric uncertainty.

Two studies:

* ``tzafestas-smc-vs-ct`` — Table III (e_m = e_I = 0.45, e_l = 0.10, e_d = 0.20, eta = 30,
  T_s = 2 ms, lam = 150), the small biped: average tracking error over the first two steps
  (paper: SMC 0.0025 rad, CT 0.0048 rad), s_i within +-Phi_i (Fig. 25), Fig. 24-31; and the
  50-step walks of both bipeds under SMC.
* ``tzafestas-uncertainty-sweep`` — e_m = e_I from 0.1 to 2.0 (Fig. 34): CT and SMC with the
  integral term over all of s, over 50 % and over 20 % of the boundary layer, for the
  deterministic worst-case patterns and seeded random draws.

The plant is the estimate perturbed by :func:`bipedlab.models.uncertainty.perturb` at the levels
the SMC bounds assume (a corner or a random point of the box the law is designed for). The gait
is behind :func:`gait_plan` alone, so that the paper's gait (Fig. 6-8) can replace the posture
gait in one place.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .. import models
from ..control import ComputedTorque, SlidingMode
from ..models.uncertainty import perturb
from ..sim import simulate
from .base import StudyResult, register

__all__ = ["gait_plan", "controller", "walk", "blended_error_series", "blended_tracking_error",
           "late_step_error"]

LAMBDA = 150.0
TABLE_III = dict(e_m=0.45, e_I=0.45, e_l=0.10, e_d=0.20)
ETA = 30.0
PATTERNS = ("heavy", "light", "torso-heavy", "torso-light")
#: The controllers of Fig. 34, top to bottom: name -> integral fraction (None: CT; "all": always).
FIG34 = {"CT": None, "SMC, integral over all s": "all", "SMC, integral in 50 % of the layer": 0.5,
         "SMC, integral in 20 % of the layer": 0.2}  # fmt: skip


def gait_plan(model_name: str):
    """The reference gait of the studies (the one place to switch to the paper's gait).

    Until ``bipedlab.gaits.tzafestas`` (touchdown posture eq. (60)-(61), starting step of
    Fig. 8) is merged, the ``posture`` gait of :mod:`bipedlab.scenario`: straight stance knee,
    torso vertical (eq. (59)), quintic swing, step-start errors blended out over 0.15 s.
    """
    from ..scenario import Scenario

    return Scenario(model=model_name, gait="posture").gait_plan()


def controller(kind, estimate, plan, levels=TABLE_III):
    """CT (``kind=None``) or SMC with integral fraction ``kind`` ("all", 0.5, 0.2) for ``plan``."""
    if kind is None:
        return ComputedTorque(estimate, plan.reference, bandwidth=LAMBDA, outputs=plan.outputs,
                              blend=plan.blend)  # fmt: skip
    frac = None if kind == "all" else kind
    return SlidingMode(estimate, plan.reference, bandwidth=LAMBDA, eta=ETA, integral_fraction=frac,
                       outputs=plan.outputs, blend=plan.blend, **levels)  # fmt: skip


def walk(plant, ctrl, plan, steps):
    """The walk of the studies: flat ground, T_s = 2 ms, contact monitor 'stop' with mu = 0.66."""
    return simulate(plant, ctrl, initial=(plan.theta0, plan.dtheta0), steps=steps, mu=0.66)


def first_two_steps(result) -> float | None:
    """End time of the second step (the span of Tzafestas's average, §4.4-4.5), or None."""
    return result.impacts[1].time if len(result.impacts) >= 2 else None


def blended_error_series(result, blend: float) -> np.ndarray:
    """sum_j |e_j - p_j| per sample, p the blend's correction of each step's initial error.

    The posture gait's reference does not start where the impact leaves the robot; computed
    torque and sliding mode both fade the step-start error e0, de0 out over ``blend`` seconds
    (p = e0 h0 + de0 h1, :func:`bipedlab.control._laws.computed_torque`), so the raw error of
    :meth:`Result.average_tracking_error` holds that designed transient, the same for every
    controller. This is the error from the blended reference: what the law is asked to null.
    Both laws log e0, de0 in ``internal[:, 2 : 2 + 2 n_in]``.
    """
    n_in = result.error.shape[1]
    names = result.internal_names
    if names[2 : 2 + n_in] != tuple(f"blend_e0_{j + 1}" for j in range(n_in)):
        raise ValueError(f"result does not log the blend's e0 (internal names {names[:6]}...)")
    start = {0: result.t[0]} | {imp.step + 1: imp.time for imp in result.impacts}
    ts = result.t - np.array([start.get(int(k), np.nan) for k in result.step])
    p = np.zeros_like(result.error)
    if blend > 0:
        e0 = result.internal[:, 2 : 2 + n_in]
        de0 = result.internal[:, 2 + n_in : 2 + 2 * n_in]
        x = np.clip(ts / blend, 0.0, 1.0)[:, None]
        h0 = 1 - 10 * x**3 + 15 * x**4 - 6 * x**5
        h1 = blend * (x - 6 * x**3 + 8 * x**4 - 3 * x**5)
        p = np.where(x < 1.0, e0 * h0 + de0 * h1, 0.0)
    return np.abs(result.error - p).sum(axis=1)


def blended_tracking_error(result, blend: float, t_max: float | None = None) -> float:
    """Time average (trapezoidal, as Result's metric) of :func:`blended_error_series`."""
    err = blended_error_series(result, blend)
    keep = np.isfinite(err)
    if t_max is not None:
        keep &= result.t <= t_max
    t, err = result.t[keep], err[keep]
    return float(np.trapezoid(err, t) / (t[-1] - t[0]))


def late_step_error(result, blend: float, t_max: float | None = None) -> float:
    """Mean of sum |e_j| over the samples after each step's blend window (the "steady-state"
    error of Tzafestas's Fig. 24 vs 29, where raw and blended errors coincide)."""
    start = {0: result.t[0]} | {imp.step + 1: imp.time for imp in result.impacts}
    ts = result.t - np.array([start.get(int(k), np.nan) for k in result.step])
    err = np.abs(result.error).sum(axis=1)
    keep = np.isfinite(err) & (ts >= blend)
    if t_max is not None:
        keep &= result.t <= t_max
    return float(err[keep].mean()) if keep.any() else float("nan")


def _say(progress, msg):
    if callable(progress):
        progress(msg)


def _metrics(result, plan):
    t2 = first_two_steps(result)
    strides = np.array([i.step_length for i in result.impacts])
    return dict(
        status=result.status.name.lower(),
        steps=result.n_steps,
        walks=bool(result.success and result.all_impacts_admissible() and not result.events_of("scuff")),
        error=result.average_tracking_error(t_max=t2) if t2 else float("nan"),
        blended=blended_tracking_error(result, plan.blend, t_max=t2) if t2 else float("nan"),
        late=late_step_error(result, plan.blend, t_max=t2) if t2 else float("nan"),
        peak=result.peak_torque(),
        stride_spread=float(np.ptp(strides) / strides.mean()) if strides.size else float("nan"),
    )


# -- tzafestas-smc-vs-ct ---------------------------------------------------------------------------
@register("tzafestas-smc-vs-ct", "Sliding mode vs computed torque at 45 % uncertainty (Fig. 24-31)",
          "Tzafestas et al. 1996, §4.4-4.5, Table III")  # fmt: skip
def smc_vs_ct(quick: bool, out, progress=None) -> StudyResult:
    res = StudyResult("tzafestas-smc-vs-ct", "Sliding mode vs computed torque at 45 % uncertainty")
    steps = 6 if quick else 12
    accept_steps = 10 if quick else 50
    name = "tzafestas-small"
    est = models.get(name)
    plan = gait_plan(name)
    runs = {}
    for pattern in ("heavy",) if quick else PATTERNS:
        plant = perturb(est, **TABLE_III, pattern=pattern)
        for label, kind in (("CT", None), ("SMC", "all")):
            _say(progress, f"{label} {pattern}")
            ctrl = controller(kind, est, plan)
            r = walk(plant, ctrl, plan, steps)
            runs[label, pattern] = (ctrl, r, _metrics(r, plan))
    ct, smc = runs["CT", "heavy"][2], runs["SMC", "heavy"][2]
    note_raw = ("Result.average_tracking_error over the first two steps; holds the posture gait's step-start "
                "transient (blended out over 0.15 s), the same for both laws")  # fmt: skip
    note_bl = "error from the blended reference (blended_tracking_error), first two steps"
    res.add("average tracking error, SMC (heavy plant)", 0.0025, smc["error"], "rad", note_raw)
    res.add("average tracking error, CT (heavy plant)", 0.0048, ct["error"], "rad", note_raw)
    res.add("CT / SMC error ratio (raw error)", 0.0048 / 0.0025, ct["error"] / smc["error"], "1", note_raw)
    res.add("tracking error from the blended reference, SMC", 0.0025, smc["blended"], "rad", note_bl)
    res.add("tracking error from the blended reference, CT", 0.0048, ct["blended"], "rad", note_bl)
    ratio = ct["blended"] / smc["blended"]
    res.add("CT / SMC ratio (blended reference)", 0.0048 / 0.0025, ratio, "1", note_bl)
    res.add("error after the blend window, CT", "nonzero steady-state error (Fig. 29)", ct["late"], "rad",
            "mean sum |e_i| over t_step >= blend, first two steps")
    res.add("error after the blend window, SMC", "zero final value of error (Fig. 24)", smc["late"], "rad",
            "mean sum |e_i| over t_step >= blend, first two steps")
    for pattern in PATTERNS[1:] if not quick else ():
        c, s = runs["CT", pattern][2], runs["SMC", pattern][2]
        note = (f"CT {c['blended']:.5f}, SMC {s['blended']:.5f} rad; "
                f"raw CT {c['error']:.5f}, SMC {s['error']:.5f}")  # fmt: skip
        q = f"blended-reference error CT / SMC, {pattern} plant"
        res.add(q, None, c["blended"] / s["blended"], "1", note)
    sctrl, sres, _ = runs["SMC", "heavy"]
    rows = np.isfinite(sres.tau).all(axis=1)
    s_val, phi = sctrl.internal(sres, "surface")[rows], sctrl.internal(sres, "boundary_layer")[rows]
    inside = float((np.abs(s_val) <= phi).mean())
    res.add("fraction of samples with |s_i| <= Phi_i", 1.0, inside, "1", "Fig. 25: s_i inside the layer")
    res.add("largest |s_i| / Phi_i", "<= 1", float((np.abs(s_val) / phi).max()), "1")
    res.add("peak torque SMC / CT", "comparable (Fig. 28, 31)", smc["peak"] / ct["peak"], "1")
    # Acceptance: both bipeds walk under SMC at 45 % uncertainty.
    passed = smc["blended"] < ct["blended"] and inside == 1.0
    for model_name in ("tzafestas-small", "tzafestas-human"):
        e = models.get(model_name)
        p = gait_plan(model_name)
        _say(progress, f"SMC {accept_steps} steps, {model_name}")
        plant = perturb(e, 0.45, pattern="heavy")
        r = walk(plant, controller("all", e, p), p, accept_steps)
        m = _metrics(r, p)
        m_ct = _metrics(walk(plant, controller(None, e, p), p, steps), p)
        res.add(f"{model_name}: CT / SMC error, masses and inertias +45 %",
                "larger for the human-sized biped (abstract, §5)", m_ct["blended"] / m["blended"], "1",
                f"blended reference, first two steps: CT {m_ct['blended']:.5f}, SMC {m['blended']:.5f} rad")
        ok = m["walks"] and m["steps"] == accept_steps and m["stride_spread"] <= 0.01
        passed &= ok
        res.add(f"{model_name}: steps under SMC, masses and inertias +45 %", accept_steps, m["steps"],
                "steps", f"status {m['status']}, impacts admissible and no scuff: {m['walks']}, "
                f"stride spread {m['stride_spread']:.2e}")  # fmt: skip
    res.passed = bool(passed)
    res.settings.update(dict(model=name, lam=LAMBDA, eta=ETA, levels=TABLE_III, steps=steps, mu=0.66,
                             control_period=0.002, gait="posture (gait_plan)"))  # fmt: skip
    _figures_smc_vs_ct(res, out, runs["CT", "heavy"], runs["SMC", "heavy"], plan)
    return res


def _figures_smc_vs_ct(res, out, ct_run, smc_run, plan):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    (_, rc, _), (sctrl, rs, _) = ct_run, smc_run
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for r, label in ((rs, "SMC"), (rc, "CT")):
        ax[0].plot(r.t, np.abs(r.error).sum(axis=1), label=label, lw=0.8)
        ax[1].plot(r.t, blended_error_series(r, plan.blend), label=label, lw=0.8)
    ax[0].set_ylabel("sum |e_i| (rad)")
    ax[1].set_ylabel("from blended ref. (rad)")
    ax[1].set_xlabel("t (s)")
    ax[0].legend()
    fig.suptitle("Tracking error, 45 % uncertainty, lambda = 150 (Fig. 24, 29)")
    fig.savefig(out / "fig24_29_tracking_error.png", dpi=120)
    plt.close(fig)
    res.figures.append(("fig24_29_tracking_error.png", "tracking error of SMC and CT (Fig. 24, 29)"))
    rows = np.isfinite(rs.tau).all(axis=1)
    s, phi = sctrl.internal(rs, "surface")[rows], sctrl.internal(rs, "boundary_layer")[rows]
    fig, axs = plt.subplots(4, 1, figsize=(8, 8), sharex=True)
    for j, a in enumerate(axs):
        a.plot(rs.t[rows], s[:, j], lw=0.8, label=f"s_{j + 1}")
        a.plot(rs.t[rows], phi[:, j], "k--", lw=0.6)
        a.plot(rs.t[rows], -phi[:, j], "k--", lw=0.6)
        a.set_ylabel(f"s_{j + 1}")
    axs[-1].set_xlabel("t (s)")
    fig.suptitle("Sliding surfaces within the boundary layer +-Phi_i (Fig. 25)")
    fig.savefig(out / "fig25_surfaces.png", dpi=120)
    plt.close(fig)
    res.figures.append(("fig25_surfaces.png", "s_i and +-Phi_i under SMC (Fig. 25)"))
    for r, fname, cap in ((rs, "fig27_torques_smc.png", "SMC torques (Fig. 27)"),
                          (rc, "fig31_torques_ct.png", "CT torques (Fig. 31)")):  # fmt: skip
        fig, a = plt.subplots(figsize=(8, 4))
        a.plot(r.t, r.tau, lw=0.8)
        a.set_xlabel("t (s)")
        a.set_ylabel("tau (N m)")
        a.legend([f"tau_{j + 1}" for j in range(r.tau.shape[1])])
        fig.savefig(out / fname, dpi=120)
        plt.close(fig)
        res.figures.append((fname, cap))
    fig, a = plt.subplots(figsize=(8, 4))
    a.plot(rs.t, rs.reference, "k--", lw=0.6)
    a.plot(rs.t, rs.reference + rs.error, lw=0.8)
    a.set_xlabel("t (s)")
    a.set_ylabel("outputs (rad)")
    fig.savefig(out / "fig26_angles_smc.png", dpi=120)
    plt.close(fig)
    res.figures.append(("fig26_angles_smc.png", "tracked outputs and references under SMC (Fig. 26)"))



# -- tzafestas-uncertainty-sweep -------------------------------------------------------------------
LEVELS = (0.1, 0.2, 0.45, 0.7, 1.0, 1.5, 2.0)
LEVELS_QUICK = (0.1, 0.45, 2.0)


def random_plant(estimate, box, seed):
    """A seeded random draw within ``box`` (:func:`perturb`, pattern "random") with two equal legs.

    The draw's leg 0 is used for both legs: independent legs of unequal length would put the
    gait's initial swing foot below the ground or change its touchdown posture, a different
    experiment from a robot whose (identical) legs have unknown parameters.
    """
    draw = perturb(estimate, **box, pattern="random", seed=seed)
    return dataclasses.replace(draw, legs=(draw.legs[0], draw.legs[0]))


def sweep(levels, seeds, steps, model_name="tzafestas-small", progress=None):
    """Rows {level, controller, pattern, seed, metrics...} of the Fig. 34 sweep.

    At level e the plant is perturbed with e_m = e_I = e, e_l = 0.10, e_d = 0.20 (Table III's
    distance levels) by each deterministic pattern and by ``seeds`` random draws
    (:func:`random_plant`); the SMC bounds assume the same levels.
    """
    est = models.get(model_name)
    plan = gait_plan(model_name)
    out = []
    for level in levels:
        box = dict(e_m=level, e_I=level, e_l=TABLE_III["e_l"], e_d=TABLE_III["e_d"])
        plants = [(p, None, perturb(est, **box, pattern=p)) for p in PATTERNS]
        plants += [("random", s, random_plant(est, box, s)) for s in seeds]
        _say(progress, f"level {level}")
        for label, kind in FIG34.items():
            for pattern, seed, plant in plants:
                r = walk(plant, controller(kind, est, plan, box), plan, steps)
                row = dict(level=level, controller=label, pattern=pattern, seed=seed)
                out.append(row | _metrics(r, plan))
    return out


def _plants(rows, level, random: bool):
    """Keys (pattern, seed) of the plants of one level, deterministic or random."""
    return sorted({(r["pattern"], r["seed"] if r["seed"] is not None else -1) for r in rows
                   if r["level"] == level and (r["pattern"] == "random") == random})  # fmt: skip


def _run_of(rows, level, label, plant):
    pattern, seed = plant
    for r in rows:
        if (r["level"], r["controller"], r["pattern"]) == (level, label, pattern) and (
            (r["seed"] if r["seed"] is not None else -1) == seed
        ):
            return r
    raise KeyError((level, label, plant))


def compare(rows, level, random: bool, labels, key="blended"):
    """Per-level summary: errors over the plants on which every controller walks (a fair average:
    max for the worst-case patterns, mean for random draws), walking counts, and the pairwise
    check against CT on every plant where CT walks (SMC must walk and track better)."""
    plants = _plants(rows, level, random)
    runs = {lab: [_run_of(rows, level, lab, p) for p in plants] for lab in labels}
    common = [k for k in range(len(plants)) if all(runs[lab][k]["walks"] for lab in labels)]
    agg = np.mean if random else np.max
    out = {"plants": len(plants), "common": len(common)}
    for lab in labels:
        vals = [runs[lab][k][key] for k in common]
        out[lab] = float(agg(vals)) if vals else float("nan")
        out[lab, "raw"] = float(agg([runs[lab][k]["error"] for k in common])) if common else float("nan")
        out[lab, "walks"] = sum(r["walks"] for r in runs[lab])
    ct_walks = [k for k in range(len(plants)) if runs["CT"][k]["walks"]]
    for lab in labels[1:]:
        out[lab, "fails where CT walks"] = sum(not runs[lab][k]["walks"] for k in ct_walks)
        out[lab, "not better"] = sum(
            runs[lab][k]["walks"] and not runs[lab][k][key] < runs["CT"][k][key] for k in ct_walks
        )
    return out


@register("tzafestas-uncertainty-sweep", "CT and SMC from 10 % to 200 % uncertainty (Fig. 32-34)",
          "Tzafestas et al. 1996, §4.5, Fig. 34")  # fmt: skip
def uncertainty_sweep(quick: bool, out, progress=None) -> StudyResult:
    res = StudyResult("tzafestas-uncertainty-sweep", "CT and SMC from 10 % to 200 % uncertainty (Fig. 34)")
    levels = LEVELS_QUICK if quick else LEVELS
    seeds = range(2) if quick else range(6)
    steps = 6 if quick else 20
    rows = sweep(levels, seeds, steps, progress=progress)
    labels = list(FIG34)
    better_all, survive_all = True, True
    table = {}
    for level in levels:
        for random in (False, True):
            what = "random draws, mean" if random else "worst-case patterns, max"
            c = compare(rows, level, random, labels)
            for label in labels:
                table[level, random, label] = c[label]
                res.add(f"e={level:g} {what}: {label}, blended-ref. error", None, c[label], "rad",
                        f"over the {c['common']}/{c['plants']} plants all four walk on; raw "
                        f"{c[label, 'raw']:.5f} rad; walks {c[label, 'walks']}/{c['plants']} ({steps} steps)")
            # Fig. 34's order from top to bottom: CT, SMC all, SMC 50 %, SMC 20 %.
            ranked = sorted((lab for lab in labels if np.isfinite(c[lab])), key=lambda lab: -c[lab])
            res.add(f"e={level:g} {what}: order of the errors", "CT > all > 50% > 20%",
                    " > ".join(_short(lab) for lab in ranked), "", "largest first (blended-reference error)")
            fails = {_short(lab): c[lab, "fails where CT walks"] for lab in labels[1:]}
            worse = {_short(lab): c[lab, "not better"] for lab in labels[1:]}
            res.add(f"e={level:g} {what}: plants where CT walks and SMC does not", 0, sum(fails.values()),
                    "plants", f"per variant {fails}")
            res.add(f"e={level:g} {what}: plants where both walk and SMC is not better", 0,
                    sum(worse.values()), "plants", f"per variant {worse}")
            better_all &= sum(worse.values()) == 0
            survive_all &= sum(fails.values()) == 0
    res.add("SMC error below CT's on every plant where both walk (all levels, all variants)", True,
            bool(better_all))
    res.add("SMC walks on every plant where CT walks (all levels, all variants)", True, bool(survive_all))
    res.passed = bool(better_all and survive_all)
    res.settings.update(dict(model="tzafestas-small", levels=list(levels), seeds=list(seeds), steps=steps,
                             lam=LAMBDA, eta=ETA, e_l=TABLE_III["e_l"], e_d=TABLE_III["e_d"], mu=0.66,
                             gait="posture (gait_plan)"))  # fmt: skip
    import json

    (out / "runs.json").write_text(json.dumps(rows, indent=1, default=float))
    _figure_sweep(res, out, levels, labels, table)
    return res


def _short(label):
    return {"CT": "CT", "SMC, integral over all s": "all", "SMC, integral in 50 % of the layer": "50%",
            "SMC, integral in 20 % of the layer": "20%"}[label]  # fmt: skip


def _figure_sweep(res, out, levels, labels, table):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    for a, random in zip(axs, (False, True), strict=True):
        for label in labels:
            y = [table[lv, random, label] for lv in levels]
            a.semilogy(levels, y, "o-", label=label)
        a.set_xlabel("e_m = e_I")
        a.set_title("random draws (mean)" if random else "worst-case patterns (max)")
    axs[0].set_ylabel("average tracking error, blended reference (rad)")
    axs[0].legend(fontsize=8)
    fig.suptitle("Average tracking error vs uncertainty (Fig. 34)")
    fig.savefig(out / "fig34_uncertainty_sweep.png", dpi=120)
    plt.close(fig)
    res.figures.append(("fig34_uncertainty_sweep.png", "error vs uncertainty per controller (Fig. 34)"))
