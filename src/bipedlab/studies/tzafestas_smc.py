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
is Tzafestas's (§4.1, :func:`gait_plan`): each step's reference starts at the posture the impact
leaves, so no blend is used and the headline number is the plain
:meth:`Result.average_tracking_error` (the time average of sum_i |e_i|, Fig. 24).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .. import _validation as check
from .. import models, papers
from ..control import ComputedTorque, SlidingMode
from ..models.uncertainty import perturb
from ..sim import simulate
from .base import StudyResult, register

__all__ = ["gait_plan", "controller", "walk", "late_step_error", "random_plant", "sweep", "compare"]

LAMBDA = 150.0
TABLE_III = dict(e_m=0.45, e_I=0.45, e_l=0.10, e_d=0.20)
ETA = 30.0
PATTERNS = ("heavy", "light", "torso-heavy", "torso-light")
#: The controllers of Fig. 34, top to bottom: name -> integral fraction (None: CT; "all": always).
FIG34 = {"CT": None, "SMC, integral over all s": "all", "SMC, integral in 50 % of the layer": 0.5,
         "SMC, integral in 20 % of the layer": 0.2}  # fmt: skip
#: The other readings of the integral term (issue 20 item 2; ``SlidingMode``'s integral_reset and
#: integral_outside): tag -> (what it is, SlidingMode options). Fig. 34's default is "step" /
#: "freeze" (the constant set at every step's first sample, the integral held outside the window).
READINGS = {
    "a": ("constant once at t = 0", dict(integral_reset="never")),
    "b-reset": ("reset to 0 outside the window", dict(integral_outside="reset")),
    "b-drop": ("left out of s outside the window", dict(integral_outside="drop")),
    "a+b-reset": ("once at t = 0, reset outside", dict(integral_reset="never", integral_outside="reset")),
    "a+b-drop": ("once at t = 0, left out outside", dict(integral_reset="never", integral_outside="drop")),
}


#: The default reading ("step" / "freeze"), for the rows that compare it with the others.
DEFAULT_READING = ("constant at every step, frozen outside the window", {})


def reading_labels(tag: str) -> dict:
    """Fig. 34's four controllers under reading ``tag``: label -> the label of the run that gives it.

    The window's reading changes nothing without a window (the integral over all of s), so under
    "b-*" that controller is the default's run and under "a+b-*" reading a's. ``tag="default"``:
    Fig. 34's four themselves.
    """
    if tag == "default":
        return {label: label for label in FIG34}
    out = {}
    for label, kind in FIG34.items():
        if kind is None:
            out[label] = label
        elif kind == "all" and tag.startswith("b"):
            out[f"{label} [{tag}]"] = label
        elif kind == "all" and tag.startswith("a+b"):
            out[f"{label} [{tag}]"] = f"{label} [a]"
        else:
            out[f"{label} [{tag}]"] = f"{label} [{tag}]"
    return out


def variants() -> dict:
    """Every distinct run label of the sweep -> (integral fraction kind, SlidingMode reading options)."""
    out = {label: (kind, {}) for label, kind in FIG34.items()}
    for tag, (_, opts) in READINGS.items():
        for label, run in reading_labels(tag).items():
            if run == label and run not in out:
                out[run] = (FIG34[label.split(" [")[0]], opts)
    return out


def gait_plan(model_name: str):
    """The reference gait of the studies: Tzafestas's walking gait (§4.1, Fig. 6-8).

    ``Scenario(model=..., gait="tzafestas")``: held touchdown posture (eq. (60)-(61)), torso
    vertical (eq. (59)), a distinct starting step, and every step starting at the posture the
    impact leaves, so ``plan.blend`` is 0 and the laws track the raw reference.
    """
    from ..scenario import Scenario

    return Scenario(model=model_name, gait="tzafestas").gait_plan()


def controller(kind, estimate, plan, levels=TABLE_III, **reading):
    """CT (``kind=None``) or SMC with integral fraction ``kind`` ("all", 0.5, 0.2) for ``plan``;
    ``reading``: SlidingMode's integral_reset / integral_outside (default "step" / "freeze")."""
    if kind is None:
        return ComputedTorque(estimate, plan.reference, bandwidth=LAMBDA, outputs=plan.outputs,
                              blend=plan.blend)  # fmt: skip
    frac = None if kind == "all" else kind
    return SlidingMode(estimate, plan.reference, bandwidth=LAMBDA, eta=ETA, integral_fraction=frac,
                       outputs=plan.outputs, blend=plan.blend, **levels, **reading)  # fmt: skip


def walk(plant, ctrl, plan, steps):
    """The walk of the studies: flat ground, T_s = 2 ms, contact monitor 'stop' with mu = 0.66."""
    return simulate(plant, ctrl, initial=(plan.theta0, plan.dtheta0), steps=steps, mu=0.66, contact="stop")


def first_two_steps(result) -> float | None:
    """End time of the second step (the span of Tzafestas's average, §4.4-4.5), or None."""
    return result.impacts[1].time if len(result.impacts) >= 2 else None


#: Seconds after each step start past which the error counts as "steady state" (Fig. 24 vs 29):
#: the impact's rate jump has decayed (the exact-model error de0 t exp(-lam t) is at 1 % of its
#: peak 7.5/lam = 0.05 s after the impact, lam = 150).
SETTLE = 0.05


def late_step_error(result, after: float = SETTLE, t_max: float | None = None) -> float:
    """Mean of sum |e_j| over the samples at least ``after`` s into their step: the "steady-state"
    error of Fig. 24 (SMC, "zero final value") against Fig. 29 (CT, "nonzero")."""
    check.nonnegative("after", after)
    start = {0: result.t[0]} | {imp.step + 1: imp.time for imp in result.impacts}
    ts = result.t - np.array([start.get(int(k), np.nan) for k in result.step])
    err = np.abs(result.error).sum(axis=1)
    keep = np.isfinite(err) & (ts >= after)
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
        late=late_step_error(result, t_max=t2) if t2 else float("nan"),
        peak=result.peak_torque(),
        stride_spread=float(np.ptp(strides) / strides.mean()) if strides.size else float("nan"),
    )


def paper_plan(model_name: str):
    """The paper-like construction's gait (issue 20 item 1): 0.52 / 0.52 posture, references
    from the touchdown posture at rest (``studies.tzafestas.PAPER_CONSTRUCTION``)."""
    from ..gaits.tzafestas import walking_gait
    from .tzafestas import PAPER_CONSTRUCTION

    return walking_gait(models.get(model_name), **PAPER_CONSTRUCTION[model_name])


def _paper_construction_rows(res, est, steps, progress):
    """SMC and CT on the heavy corner, paper-like construction, infinite friction, contact recorded."""
    from .tzafestas import contact_events, friction_ratio

    plan = paper_plan("tzafestas-small")
    plant = perturb(est, **TABLE_III, pattern="heavy")
    tag = "(paper's construction)"
    m = {}
    for label, kind in (("CT", None), ("SMC", "all")):
        _say(progress, f"{label} heavy, paper's construction")
        r = simulate(plant, controller(kind, est, plan), initial=(plan.theta0, plan.dtheta0), steps=steps,
                     mu=None, contact="record")  # fmt: skip
        m[label] = _metrics(r, plan)
        res.add(f"{label} steps / contact violations recorded, heavy plant {tag}", None,
                f"{r.n_steps} / {contact_events(r)}", "",
                f"{r.status.name}; largest |Fx|/Fy {friction_ratio(r):.3f} (0.66 not enforced); peak torque "
                f"{r.peak_torque():.0f} N m")  # fmt: skip
    note = "first two steps; q_h = q_k = 0.52, references from the touchdown posture at rest, mu = inf"
    res.add(f"average tracking error, SMC (heavy plant) {tag}", 0.0025, m["SMC"]["error"], "rad", note)
    res.add(f"average tracking error, CT (heavy plant) {tag}", 0.0048, m["CT"]["error"], "rad", note)
    res.add(f"CT / SMC error ratio (heavy plant) {tag}", 0.0048 / 0.0025,
            m["CT"]["error"] / m["SMC"]["error"], "1", note)  # fmt: skip
    res.add(f"peak torque SMC / CT {tag}", "comparable (Fig. 28, 31)", m["SMC"]["peak"] / m["CT"]["peak"],
            "1")  # fmt: skip


# -- tzafestas-smc-vs-ct ---------------------------------------------------------------------------
@register("tzafestas-smc-vs-ct", "Sliding mode vs computed torque at 45 % uncertainty (Fig. 24-31)",
          f"{papers.TZAFESTAS}, §4.4-4.5, Table III")  # fmt: skip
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
    note = "Result.average_tracking_error (time average of sum |e_i|) over the first two steps"
    res.add("average tracking error, SMC (heavy plant)", 0.0025, smc["error"], "rad", note)
    res.add("average tracking error, CT (heavy plant)", 0.0048, ct["error"], "rad", note)
    res.add("CT / SMC error ratio (heavy plant)", 0.0048 / 0.0025, ct["error"] / smc["error"], "1", note)
    late = f"mean sum |e_i| over t_step >= {SETTLE:g} s, first two steps"
    res.add("error after the impact transient, CT", "nonzero steady-state error (Fig. 29)", ct["late"],
            "rad", late)  # fmt: skip
    res.add("error after the impact transient, SMC", "zero final value of error (Fig. 24)", smc["late"],
            "rad", late)  # fmt: skip
    for pattern in PATTERNS[1:] if not quick else ():
        c, s = runs["CT", pattern][2], runs["SMC", pattern][2]
        note = (f"CT {c['error']:.5f} rad ({c['steps']} steps, {c['status']}), "
                f"SMC {s['error']:.5f} rad ({s['steps']} steps, {s['status']})")  # fmt: skip
        ratio = c["error"] / s["error"] if c["walks"] and s["walks"] else None
        res.add(f"CT / SMC error ratio, {pattern} plant", None, ratio, "1", note)
        res.add(f"{pattern} plant walks {steps} steps: CT, SMC", None,
                f"{_yes(c, steps)}, {_yes(s, steps)}", "",
                "within the contact constraints (mu = 0.66)")  # fmt: skip
    sctrl, sres, _ = runs["SMC", "heavy"]
    rows = np.isfinite(sres.tau).all(axis=1)
    s_val, phi = sctrl.internal(sres, "surface")[rows], sctrl.internal(sres, "boundary_layer")[rows]
    inside = float((np.abs(s_val) <= phi).mean())
    ratio_s = np.abs(s_val) / phi
    start = {0: sres.t[0]} | {imp.step + 1: imp.time for imp in sres.impacts}
    ts = sres.t[rows] - np.array([start.get(int(k), np.nan) for k in sres.step[rows]])
    res.add("fraction of samples with |s_i| <= Phi_i", 1.0, inside, "1", "Fig. 25: s_i inside the layer")
    res.add("largest |s_i| / Phi_i", "<= 1", float(ratio_s.max()), "1")
    res.add(f"largest |s_i| / Phi_i later than {SETTLE:g} s into a step", "<= 1",
            float(ratio_s[ts >= SETTLE].max()), "1", "after the impact's rate jump has decayed")  # fmt: skip
    res.add("peak torque SMC / CT", "comparable (Fig. 28, 31)", smc["peak"] / ct["peak"], "1")
    _paper_construction_rows(res, est, steps, progress)
    # Acceptance: both bipeds under SMC on plants of Table III's box (corners and seeded draws),
    # beside CT on the same plants. The paper claims SMC at least as good everywhere.
    passed = smc["error"] < ct["error"]
    for model_name in ("tzafestas-small", "tzafestas-human"):
        e = models.get(model_name)
        p = gait_plan(model_name)
        smc_ok, ct_ok, lost = [], [], []
        for pattern, seed in ACCEPT_QUICK if quick else ACCEPT:
            what = pattern if seed is None else f"random draw {seed}"
            _say(progress, f"{accept_steps} steps, {model_name}, {what}")
            if seed is None:
                plant = perturb(e, **TABLE_III, pattern=pattern)
            else:
                plant = random_plant(e, TABLE_III, seed)
            m = _metrics(walk(plant, controller("all", e, p), p, accept_steps), p)
            m_ct = _metrics(walk(plant, controller(None, e, p), p, accept_steps), p)
            walks = _yes(m, accept_steps) == "yes" and m["stride_spread"] <= 0.01
            walks_ct = _yes(m_ct, accept_steps) == "yes" and m_ct["stride_spread"] <= 0.01
            smc_ok += [what] if walks else []
            ct_ok += [what] if walks_ct else []
            lost += [what] if walks_ct and not walks else []
            res.add(f"{model_name}, {what}: steps under SMC (Table III plant)", accept_steps, m["steps"],
                    "steps", f"{_yes(m, accept_steps)}; stride spread {m['stride_spread']:.2e}; "
                    f"CT: {_yes(m_ct, accept_steps)}")  # fmt: skip
            if m["walks"] and m_ct["walks"]:
                res.add(f"{model_name}, {what}: CT / SMC error",
                        "larger for the human-sized biped (abstract, §5)", m_ct["error"] / m["error"], "1",
                        f"first two steps: CT {m_ct['error']:.5f}, SMC {m['error']:.5f} rad")  # fmt: skip
        n = len(ACCEPT_QUICK if quick else ACCEPT)
        res.add(f"{model_name}: plants walked {accept_steps} steps, SMC / CT", "SMC on every plant",
                f"{len(smc_ok)} / {len(ct_ok)} of {n}", "",
                f"SMC: {', '.join(smc_ok) or 'none'}; CT: {', '.join(ct_ok) or 'none'}")  # fmt: skip
        res.add(f"{model_name}: plants CT walks and SMC does not", 0, len(lost), "plants",
                ", ".join(lost) or "none")  # fmt: skip
        passed &= not lost
    res.passed = bool(passed)
    res.settings.update(dict(model=name, lam=LAMBDA, eta=ETA, levels=TABLE_III, steps=steps, mu=0.66,
                             control_period=0.002, contact="stop", gait="tzafestas (gait_plan)",
                             accept_steps=accept_steps))  # fmt: skip
    _figures_smc_vs_ct(res, out, runs["CT", "heavy"], runs["SMC", "heavy"])
    return res


#: Plants of the acceptance walks, (pattern, seed): the four corners of Table III's box and six
#: seeded draws (:func:`random_plant`); the quick form keeps a corner and a draw that SMC walks
#: on each biped and one that it does not.
ACCEPT = tuple((p, None) for p in PATTERNS) + tuple(("random", s) for s in range(6))
ACCEPT_QUICK = (("heavy", None), ("torso-light", None), ("random", 0), ("random", 2))


def _yes(m, steps) -> str:
    """"yes" when a run completed ``steps`` steps, every impact admissible, no scuff."""
    return "yes" if m["walks"] and m["steps"] == steps else f"no ({m['status']} in step {m['steps']})"


def _figures_smc_vs_ct(res, out, ct_run, smc_run):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    (_, rc, _), (sctrl, rs, _) = ct_run, smc_run
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for r, label in ((rs, "SMC"), (rc, "CT")):
        ax[0].plot(r.t, np.abs(r.error).sum(axis=1), label=label, lw=0.8)
        ax[1].semilogy(r.t, np.abs(r.error).sum(axis=1), label=label, lw=0.8)
    ax[0].set_ylabel("sum |e_i| (rad)")
    ax[1].set_ylabel("sum |e_i| (rad, log)")
    ax[1].set_xlabel("t (s)")
    ax[0].legend(loc="upper right")  # a walk's time series: a fixed place, where "best" put it (D118)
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
        a.legend([f"tau_{j + 1}" for j in range(r.tau.shape[1])], loc="upper right")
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


def sweep(levels, seeds, steps, model_name="tzafestas-small", progress=None, controllers=None):
    """Rows {level, controller, pattern, seed, metrics...} of the Fig. 34 sweep.

    At level e the plant is perturbed with e_m = e_I = e, e_l = 0.10, e_d = 0.20 (Table III's
    distance levels) by each deterministic pattern and by ``seeds`` random draws
    (:func:`random_plant`); the SMC bounds assume the same levels. ``controllers``: label ->
    (kind, reading options), default Fig. 34's four (:data:`FIG34`) in the default reading.
    """
    controllers = {label: (kind, {}) for label, kind in FIG34.items()} if controllers is None else controllers
    est = models.get(model_name)
    plan = gait_plan(model_name)
    out = []
    for level in levels:
        box = dict(e_m=level, e_I=level, e_l=TABLE_III["e_l"], e_d=TABLE_III["e_d"])
        plants = [(p, None, perturb(est, **box, pattern=p)) for p in PATTERNS]
        plants += [("random", s, random_plant(est, box, s)) for s in seeds]
        _say(progress, f"level {level}")
        for label, (kind, reading) in controllers.items():
            for pattern, seed, plant in plants:
                r = walk(plant, controller(kind, est, plan, box, **reading), plan, steps)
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


def compare(rows, level, random: bool, labels, key="error", runs_of=None):
    """Per-level summary: errors over the plants on which every controller walks (a fair average:
    max for the worst-case patterns, mean for random draws), walking counts, and the pairwise
    check against CT on every plant where CT walks (SMC must walk and track better).
    ``runs_of``: label -> the label of the runs that give it (default: itself)."""
    runs_of = runs_of or {}
    plants = _plants(rows, level, random)
    runs = {lab: [_run_of(rows, level, runs_of.get(lab, lab), p) for p in plants] for lab in labels}
    common = [k for k in range(len(plants)) if all(runs[lab][k]["walks"] for lab in labels)]
    agg = np.mean if random else np.max
    out = {"plants": len(plants), "common": len(common)}
    for lab in labels:
        vals = [runs[lab][k][key] for k in common]
        out[lab] = float(agg(vals)) if vals else float("nan")
        out[lab, "walks"] = sum(r["walks"] for r in runs[lab])
    ct_walks = [k for k in range(len(plants)) if runs["CT"][k]["walks"]]
    for lab in labels[1:]:
        out[lab, "fails where CT walks"] = sum(not runs[lab][k]["walks"] for k in ct_walks)
        out[lab, "not better"] = sum(
            runs[lab][k]["walks"] and not runs[lab][k][key] < runs["CT"][k][key] for k in ct_walks
        )
    return out


@register("tzafestas-uncertainty-sweep", "CT and SMC from 10 % to 200 % uncertainty (Fig. 32-34)",
          f"{papers.TZAFESTAS}, §4.5, Fig. 34")  # fmt: skip
def uncertainty_sweep(quick: bool, out, progress=None) -> StudyResult:
    res = StudyResult("tzafestas-uncertainty-sweep", "CT and SMC from 10 % to 200 % uncertainty (Fig. 34)")
    levels = LEVELS_QUICK if quick else LEVELS
    seeds = range(2) if quick else range(6)
    steps = 6 if quick else 20
    rows = sweep(levels, seeds, steps, progress=progress, controllers=variants())
    labels = list(FIG34)
    better_all, survive_all = True, True
    table = {}
    for level in levels:
        for random in (False, True):
            what = "random draws, mean" if random else "worst-case patterns, max"
            c = compare(rows, level, random, labels)
            for label in labels:
                table[level, random, label] = c[label]
                res.add(f"e={level:g} {what}: {label}, average tracking error", None, c[label], "rad",
                        f"first two steps, over the {c['common']}/{c['plants']} plants all four walk on; "
                        f"walks {c[label, 'walks']}/{c['plants']} ({steps} steps)")  # fmt: skip
            # Fig. 34's order from top to bottom: CT, SMC all, SMC 50 %, SMC 20 %.
            res.add(f"e={level:g} {what}: order of the errors", "CT > all > 50% > 20%", _order(c, labels), "",
                    "largest first; '=' where two are equal")  # fmt: skip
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
    _reading_rows(res, rows, levels, steps, table)
    res.settings.update(dict(model="tzafestas-small", levels=list(levels), seeds=list(seeds), steps=steps,
                             lam=LAMBDA, eta=ETA, e_l=TABLE_III["e_l"], e_d=TABLE_III["e_d"], mu=0.66,
                             contact="stop", gait="tzafestas (gait_plan)"))  # fmt: skip
    import json

    (out / "runs.json").write_text(json.dumps(rows, indent=1, default=float))
    _figure_sweep(res, out, levels, labels, table)
    _figure_readings(res, out, levels, table)
    return res


def _reading_rows(res, rows, levels, steps, table):
    """Issue 20 item 2: Fig. 34's four controllers under each other reading of the integral.

    The same rows as the default's (errors over the plants all four walk on, the order) plus,
    per reading, the levels where the 20 % window is the best SMC variant (the paper's finding).
    """
    for tag, (what_tag, _) in ({"default": DEFAULT_READING} | READINGS).items():
        runs_of = reading_labels(tag)
        labels = list(runs_of)
        best20 = order = n = 0
        fails_total = worse_total = 0
        for level in levels:
            for random in (False, True):
                what = "random draws, mean" if random else "worst-case patterns, max"
                c = compare(rows, level, random, labels, runs_of=runs_of)
                table[level, random, f"CT [{tag}]"] = c["CT"]  # over this reading's common plants
                for label in labels[1:] if tag != "default" else ():
                    table[level, random, label] = c[label]
                    res.add(f"e={level:g} {what}: {label}, average tracking error", None, c[label], "rad",
                            f"reading {tag}: integral {what_tag}; over the {c['common']}/{c['plants']} "
                            f"plants CT and the three SMC variants of this reading walk on; walks "
                            f"{c[label, 'walks']}/{c['plants']} ({steps} steps)")  # fmt: skip
                if tag != "default":  # the default's rows are above
                    res.add(f"e={level:g} {what}: order of the errors, reading {tag}", "CT > all > 50% > 20%",
                            _order(c, labels), "", "largest first; '=' where two are equal")  # fmt: skip
                fails_total += sum(c[lab, "fails where CT walks"] for lab in labels[1:])
                worse_total += sum(c[lab, "not better"] for lab in labels[1:])
                vals = [c[lab] for lab in labels]
                if all(np.isfinite(vals)):
                    n += 1
                    best20 += bool(vals[3] < vals[1] and vals[3] < vals[2])
                    order += bool(vals[0] > vals[1] > vals[2] > vals[3])
        res.add(f"reading {tag} (integral {what_tag}): 20 % window the best SMC variant", "best",
                f"{best20} of {n} level/plant-set cells", "",
                "per level: worst-case max, random-draw mean; cells where all four walk a plant")  # fmt: skip
        res.add(f"reading {tag}: Fig. 34's order CT > all > 50% > 20%", "every level",
                f"{order} of {n} cells")  # fmt: skip
        res.add(f"reading {tag}: plants where CT walks and SMC does not (all levels, variants)", 0,
                fails_total, "plants")  # fmt: skip
        res.add(f"reading {tag}: plants where both walk and SMC is not better (all levels, variants)", 0,
                worse_total, "plants")  # fmt: skip


def _order(c, labels):
    """The labels by decreasing error, e.g. "CT > all = 50% > 20%" ('=' for equal errors)."""
    ranked = sorted((lab for lab in labels if np.isfinite(c[lab])), key=lambda lab: -c[lab])
    out = ""
    for k, lab in enumerate(ranked):
        if k:
            out += " = " if c[lab] == c[ranked[k - 1]] else " > "
        out += _short(lab)
    return out


def _short(label):
    base, _, tag = label.partition(" [")
    short = {"CT": "CT", "SMC, integral over all s": "all", "SMC, integral in 50 % of the layer": "50%",
             "SMC, integral in 20 % of the layer": "20%"}[base]  # fmt: skip
    return short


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
    axs[0].set_ylabel("average tracking error, first two steps (rad)")
    axs[0].legend(fontsize=8)
    fig.suptitle("Average tracking error vs uncertainty (Fig. 34)")
    fig.savefig(out / "fig34_uncertainty_sweep.png", dpi=120)
    plt.close(fig)
    res.figures.append(("fig34_uncertainty_sweep.png", "error vs uncertainty per controller (Fig. 34)"))


def _figure_readings(res, out, levels, table):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tags = ["default", *READINGS]
    fig, axs = plt.subplots(2, 3, figsize=(13, 7), sharex=True, sharey=True)
    for a, tag in zip(axs.ravel(), tags, strict=True):
        labels = list(FIG34) if tag == "default" else [f"CT [{tag}]", *list(reading_labels(tag))[1:]]
        for k, label in enumerate(labels):
            for random, style in ((False, "o-"), (True, "s--")):
                y = [table.get((lv, random, label), float("nan")) for lv in levels]
                a.semilogy(levels, y, style, color=f"C{k}",
                           label=f"{_short(label)} ({'draws' if random else 'corners'})")  # fmt: skip
        a.set_title(tag if tag == "default" else f"{tag}: integral {READINGS[tag][0]}", fontsize=9)
    for a in axs[-1]:
        a.set_xlabel("e_m = e_I")
    for a in axs[:, 0]:
        a.set_ylabel("avg tracking error (rad)")
    axs[0, 0].legend(fontsize=6)
    fig.suptitle("Fig. 34 under each reading of the integral (corners: max, draws: mean)")
    fig.savefig(out / "fig34_readings.png", dpi=110)
    plt.close(fig)
    res.figures.append(("fig34_readings.png", "Fig. 34's controllers under each reading of the integral"))
