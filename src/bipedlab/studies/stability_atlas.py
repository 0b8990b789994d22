"""``stability-atlas``: the dominant Floquet multiplier and the basin size of the papers' gaits.

For each gait, the Poincaré analysis (:mod:`bipedlab.analysis.poincare`) gives the spectral
radius of the step-to-step map at its cycle and a basin estimate (the fraction of perturbed
starts, along the eigenvectors and seeded random directions, that return within N steps):

* the Tzafestas gait (§4.1) under PD, CT and SMC, against the gain lambda and against the plant
  uncertainty (Tzafestas §4.4: masses and inertias by 1 + e, 10-200 %);
* RABBIT on the designed path under Chevallereau's time-scaling law (its analytic contraction
  (f(0+)/f(1-))^2 beside the computed multiplier);
* the passive compass gait (Goswami, Thuilot & Espiau 1998, 3 deg);
* Yang's gait (timed exchange, §III) under adaptive inverse dynamics with the adaptation off
  (full form; with it on, no isolated cycle: see the study's notes);
* the in-motion stair designs of Tzafestas §4.3 (:mod:`bipedlab.gaits.stair_designs`) under
  computed torque, one row per tabulated rise (quick form: 0.10 m). A uniform flight is
  invariant under the shift (tread, rise), so the section holds the stance foot's place on its
  tread; the gait runs on time, so that place is carried without feedback (multiplier exactly 1)
  and drifts by L* - d a stair: each row also gives the drift, the window of offsets from which
  a step climbs, and how many stairs the drift takes the foot to the window's edge;
* the step planner's walk down a 5 % ramp (:func:`bipedlab.planning.walk.plan_slope_walk`, the
  ``planned`` gait on the ``slope`` terrain; a ramp is invariant under shifts along it).

The papers give none of these numbers: they report tracking errors and torques (Tzafestas),
or prove stability for one law (Chevallereau).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .base import StudyResult, register

PAPER = "Tzafestas et al. 1996; Chevallereau et al. 2004; Goswami et al. 1998 (Poincaré analysis)"


def _basin_options(quick: bool) -> dict:
    if quick:
        return dict(amplitudes=(0.03, 0.1, 0.3), random=1, steps=15)
    return dict(amplitudes=(0.01, 0.03, 0.1, 0.3), random=4, steps=30)


def _entry(res, basin_opts, *, basin: bool = True) -> dict:
    from ..analysis.robustness import basin as basin_of

    out = {"verdict": res.verdict, "rho": res.spectral_radius, "error": res.error,
           "evaluations": res.evaluations, "basin": None}  # fmt: skip
    if basin and res.verdict == "stable":
        b = basin_of(res.return_map, res, **basin_opts)
        out["basin"] = b.fraction
        out["evaluations"] = res.return_map.evaluations
    return out


def _tzafestas(quick: bool, basin_opts: dict, progress=None) -> dict:
    from ..analysis.poincare import analyze
    from ..scenario import Scenario

    steps = (1e-4, 1e-5)
    rows = {}
    controllers = ("ct", "smc") if quick else ("pd", "ct", "smc")
    lambdas = (150.0,) if quick else (50.0, 100.0, 150.0, 200.0)
    levels = (0.0, 0.45) if quick else (0.0, 0.1, 0.45, 1.0, 2.0)
    for ctl in controllers:
        period = 2e-5 if ctl == "pd" else 0.002  # local PD's literal gains need ~2e-5 s (Scenario docs)
        # local PD (2e-5 s sampling, ~100 times the samples) at the paper's lambda and exact model only
        for lam in lambdas if ctl != "pd" else (150.0,):
            for e in (levels if lam == 150.0 else (0.0,)) if ctl != "pd" else (0.0,):
                sc = Scenario(controller=ctl, bandwidth=lam, uncertainty=e, control_period=period)
                try:
                    res = analyze(sc, steps=steps)
                    rows[(ctl, lam, e)] = _entry(res, basin_opts)
                except ValueError as err:  # the walk's first step failed: no cycle to analyse
                    rows[(ctl, lam, e)] = {"verdict": f"no walk ({err})", "rho": float("nan"), "basin": None,
                                           "error": float("nan"), "evaluations": 0}  # fmt: skip
                if progress:
                    progress()
    return rows


def _rabbit(basin_opts: dict) -> dict:
    from .. import models
    from ..analysis import CyclicAnalysis
    from ..analysis.poincare import analyze
    from ..control.time_scaling import TimeScaling
    from ..paths import reference_path
    from .chevallereau import CONTROL_PERIOD

    m, path = models.get("rabbit"), reference_path()
    cyc = CyclicAnalysis(m, path, n=401)
    res = analyze(plant=m, controller=TimeScaling(m, path), initial=(path.theta(0.0), path.dtheta(0.0) * 2.9),
                  control_period=CONTROL_PERIOD, substep=CONTROL_PERIOD, steps=(1e-4, 1e-5))  # fmt: skip
    out = _entry(res, dict(basin_opts, random=1, steps=min(basin_opts["steps"], 20)))
    out["analytic"] = cyc.ratio
    return out


def _yang() -> dict:
    """Yang's gait under adaptive inverse dynamics with the adaptation off (the estimates
    frozen: the torso's mass 25 % low in the controller's model, the study's case)."""
    from .. import models
    from ..analysis.poincare import analyze
    from ..control.adaptive import AdaptiveInverseDynamics
    from ..gaits import yang as gait
    from ..sim.simulate import TimedExchange
    from .yang import BOUNDS

    m = models.get("yang-kneeless")
    ctl = AdaptiveInverseDynamics(m.perturbed(mass={"torso": 0.75}), gait.reference(), kv=6.325, kp=10.0,
                                  Q=1e4, bounds=BOUNDS, adapt=False)  # fmt: skip
    res = analyze(plant=m, controller=ctl, initial=gait.initial_state(), exchange=TimedExchange(gait.PERIOD),
                  mu=None, contact="record", steps=(1e-4, 1e-5))  # fmt: skip
    return _entry(res, {}, basin=False)


def _compass(basin_opts: dict) -> dict:
    from .. import models
    from ..analysis.poincare import analyze
    from ..analysis.section import ReturnMap
    from ..control import Passive
    from ..terrain import HeightFunction

    m = models.get("compass-gait")
    gamma = np.deg2rad(3.0)
    terrain = HeightFunction(lambda x: -np.tan(gamma) * np.asarray(x), x_min=-3.0, x_max=60.0)
    opts = dict(terrain=terrain, mu=None, arm_distance=0.05)
    x0 = ReturnMap(m, Passive(m), **opts).project(np.array([-0.2187, 0.0, 0.3234, 1.0918, 0.0, 0.3772]))
    res = analyze(plant=m, controller=Passive(m), initial=(x0[:3], x0[3:]), start=x0, steps=(1e-4, 1e-5),
                  **opts)  # fmt: skip
    return _entry(res, basin_opts)


#: The stair rows: the small biped's designs at the stair study's tread (gaits/stair_designs.py).
STAIR_MODEL, STAIR_TREAD = "tzafestas-small", 0.362
#: The quick form's rise (the 10 cm design of Tzafestas §4.3).
QUICK_RISE = 0.10
#: The planner's ramp (rise over run: 5 % down).
RAMP = -0.05
#: The Jacobian's step study on stairs (scaled coordinates).
STAIR_STEPS = (1e-4, 1e-5, 1e-6)


def stair_rises(quick: bool) -> list:
    """The rises of the stair rows: every tabulated one at the tread (full), or 0.10 m (quick)."""
    from ..gaits.stair_designs import tabulated

    return [QUICK_RISE] if quick else tabulated(STAIR_MODEL, STAIR_TREAD)


def _stairs(quick: bool, basin_opts: dict, progress=None) -> dict:
    """Each stair design: its analysis on the uniform flight, the basin, the tread offset's drift."""
    from ..analysis.poincare import analyze
    from ..scenario import Scenario

    rows = {}
    for rise in stair_rises(quick):
        sc = Scenario(model=STAIR_MODEL, terrain="stairs", stair_height=rise, stair_tread=STAIR_TREAD)
        try:
            # Three steps: a cycle within 1e-4 of a slip (the 6 cm design's) keeps a plateau pair.
            res = analyze(sc, steps=STAIR_STEPS)
        except ValueError as err:  # the design's first step failed: no cycle to analyse
            rows[rise] = {"verdict": f"no walk ({err})", "rho": float("nan"), "basin": None,
                          "error": float("nan"), "evaluations": 0}  # fmt: skip
            continue
        analysis = (res.evaluations, res.wall_time)
        v = _entry(res, basin_opts)
        v["analysis_evaluations"], v["analysis_seconds"] = analysis
        v["multipliers"] = [abs(z) for z in res.multipliers[:2]]
        v["tread_offset"] = t = res.extras.get("tread_offset")
        # tread_offset's runs: x*, u +- delta and the window's grid (per period)
        v["tread_evaluations"] = 0 if t is None else (t["grid"] + 3) * res.fixed_point.period
        st = res.study
        # The steps of the study whose perturbed steps did not all complete (a slip, a lift-off):
        # the cycle is that close to a contact limit.
        v["failed_steps"] = [] if st is None else [
            float(h) for h, m in zip(st.steps, st.multipliers, strict=True) if not np.isfinite(m).all()
        ]  # fmt: skip
        rows[rise] = v
        if progress:
            progress()
    return rows


def _ramp(basin_opts: dict) -> dict:
    from ..analysis.poincare import analyze
    from ..scenario import Scenario

    sc = Scenario(model=STAIR_MODEL, terrain="slope", gait="planned", terrain_options={"slope": RAMP})
    res = analyze(sc, steps=(1e-4, 1e-5))
    out = _entry(res, basin_opts)
    out["multipliers"] = [abs(z) for z in res.multipliers[:2]]
    return out


def _stair_figure(stairs: dict, out: Path) -> list:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    pts = sorted((r, v) for r, v in stairs.items() if np.isfinite(v["rho"]))
    if len(pts) < 2:
        return []
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), constrained_layout=True)
    h = [100 * r for r, _ in pts]
    axes[0].plot(h, [v["multipliers"][0] for _, v in pts], "o-", label="|lambda_1|")
    axes[0].plot(h, [v["multipliers"][1] for _, v in pts], "s--", label="|lambda_2|")
    axes[0].set(ylabel="multiplier modulus", title="stair designs, CT: multipliers")
    axes[0].legend()
    axes[1].plot(h, [np.nan if v["basin"] is None else v["basin"] for _, v in pts], "o-", color="C3")
    axes[1].set(ylabel="basin fraction", title="basin of attraction")
    axes[2].plot(h, [1e3 * v["tread_offset"]["drift"] for _, v in pts], "o-", color="C2")
    axes[2].axhline(0.0, color="0.6", ls=":")
    axes[2].set(ylabel="drift of the foot on the tread (mm per stair)", title="tread offset (multiplier 1)")
    for ax in axes:
        ax.set(xlabel="rise (cm)")
    name = "stability-atlas-stairs.png"
    fig.savefig(out / name, dpi=100)
    plt.close(fig)
    return [(name, "Stair designs of Tzafestas §4.3 under CT: the two leading multipliers, the basin "
                   "fraction and the tread offset's drift per stair, against the rise")]  # fmt: skip


def _figure(rows: dict, out: Path, quick: bool) -> list:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    figs = []
    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), constrained_layout=True, sharex="col")
    for row, key, label in ((0, "rho", "spectral radius of DP(x*)"), (1, "basin", "basin fraction")):
        for ctl, color in (("pd", "C2"), ("ct", "C0"), ("smc", "C3")):
            pts = sorted((e, v[key]) for (c, lam, e), v in rows.items() if c == ctl and lam == 150.0)
            pts = [p for p in pts if p[1] is not None]
            if pts:
                axes[row, 0].plot([100 * p[0] for p in pts], [p[1] for p in pts], "o-", color=color,
                                  label=ctl.upper())  # fmt: skip
            pts = sorted((lam, v[key]) for (c, lam, e), v in rows.items() if c == ctl and e == 0.0)
            pts = [p for p in pts if p[1] is not None]
            if len(pts) > 1:
                axes[row, 1].plot([p[0] for p in pts], [p[1] for p in pts], "o-", color=color,
                                  label=ctl.upper())  # fmt: skip
        axes[row, 0].set(ylabel=label)
    axes[0, 0].set(title="Tzafestas gait, lambda = 150, heavy corner")
    axes[0, 1].set(title="Tzafestas gait, exact model")
    axes[1, 0].set(xlabel="plant uncertainty e (%)")
    axes[1, 1].set(xlabel="lambda (1/s)")
    for ax in axes.ravel():
        if ax in axes[0]:
            ax.axhline(1.0, color="0.6", ls=":")
        if ax.get_legend_handles_labels()[0]:
            ax.legend()
    name = "stability-atlas-multipliers.png"
    fig.savefig(out / name, dpi=100)
    figs.append((name, "Dominant Floquet multiplier (top) and basin fraction (bottom) of the Tzafestas gait "
                       "(§4.1) against uncertainty (§4.4) and lambda"))  # fmt: skip
    plt.close("all")
    return figs


def _stair_notes(stairs: dict, ramp: dict) -> list:
    """What the stair and ramp rows show."""
    pts = sorted((r, v) for r, v in stairs.items() if np.isfinite(v["rho"]))
    notes = []
    if pts:
        mult = "; ".join(f"{100 * r:g} cm {v['multipliers'][0]:.3f}/{v['multipliers'][1]:.3f}"
                         for r, v in pts)
        notes.append(f"Stair designs under CT, the two leading multipliers |lambda_1|/|lambda_2| (the others "
                     f"~0: CT's outputs converge within the step): {mult}.")  # fmt: skip
        basins = [(r, v["basin"]) for r, v in pts if v["basin"] is not None]
        if len(basins) > 1:
            b = np.array([b for _, b in basins])
            words = ("shrinks monotonically" if np.all(np.diff(b) <= 0) else
                     "grows monotonically" if np.all(np.diff(b) >= 0) else "has no monotone trend")
            notes.append("Basin fraction per rise: " + ", ".join(f"{100 * r:g} cm {f:.2f}" for r, f in basins)
                         + f": the basin {words} with the rise; it is set by each design's distance to its "
                         "contact limits rather than by the rise (the fractions move by ~0.1 with the "
                         "Jacobian's step: the eigenvectors of the ~0 multipliers, a degenerate cluster, "
                         "are any basis of their space, and the basin walks along them).")  # fmt: skip
        near = [(r, v["failed_steps"]) for r, v in pts if v.get("failed_steps")]
        for r, hs in near:
            notes.append(f"{100 * r:g} cm: a perturbation of {max(hs):g} (scaled) from its cycle already "
                         "fails a step (slip or lift-off): the cycle lies that close to a contact limit; its "
                         "multipliers come from the smaller steps of the study.")  # fmt: skip
        drift = [(r, v["tread_offset"]) for r, v in pts if v.get("tread_offset")]
        if drift:
            worst = min(drift, key=lambda p: p[1]["stairs_to_edge"])
            notes.append(
                "The foot's place on the tread is carried with multiplier 1 (the gait runs on time and "
                "lands wherever the tread meets the foot), so a blind climb is only marginally stable on "
                "stairs: the state returns to its cycle, the foot does not return to its place. Drift per "
                "stair: " + ", ".join(f"{100 * r:g} cm {1e3 * t['drift']:+.2f} mm" for r, t in drift)
                + f"; the shortest flight before the foot leaves the window that climbs: "
                f"{worst[1]['stairs_to_edge']:.0f} stairs ({100 * worst[0]:g} cm)."
            )  # fmt: skip
    if np.isfinite(ramp["rho"]):
        notes.append(f"The planner's ramp walk ({100 * RAMP:g} %): |lambda_1| {ramp['multipliers'][0]:.4f}, "
                     f"|lambda_2| {ramp['multipliers'][1]:.2e}: one multiplier, its held posture's zero "
                     "dynamics (the stance leg's rate), as on level ground.")  # fmt: skip
    return notes


@register("stability-atlas", "Dominant multiplier and basin size of the papers' gaits (Poincaré map)", PAPER)
def run_atlas(quick, out, progress=None):
    out = Path(out)
    res = StudyResult("stability-atlas", "Dominant Floquet multiplier and basin size of the papers' gaits")
    bo = _basin_options(quick)
    res.settings.update(basin=bo, jacobian_steps=[1e-4, 1e-5])
    rows = _tzafestas(quick, bo, progress)
    for (ctl, lam, e), v in rows.items():
        label = f"Tzafestas gait, {ctl.upper()}, lambda = {lam:g}, uncertainty {100 * e:g} %"
        res.add(f"{label}: spectral radius", None, v["rho"], "1", v["verdict"])
        if v["basin"] is not None:
            res.add(f"{label}: basin fraction", None, v["basin"], "1", f"returned within {bo['steps']} steps")
    comp = _compass(bo)
    res.add("compass gait (Goswami et al. 1998, 3 deg): spectral radius", None, comp["rho"], "1",
            comp["verdict"])  # fmt: skip
    res.add("compass gait: basin fraction", None, comp["basin"], "1", f"returned within {bo['steps']} steps")
    ok = comp["verdict"] == "stable"
    if not quick:
        rab = _rabbit(bo)
        res.add("RABBIT, time scaling (Chevallereau 2004): dominant multiplier", rab["analytic"], rab["rho"],
                "1", "paper: (f(0+)/f(1-))^2 of our path (Remark 1)")  # fmt: skip
        res.add("RABBIT: basin fraction", None, rab["basin"], "1")
        yang = _yang()
        res.add("Yang's gait, adaptive inverse dynamics, adaptation off: spectral radius", None, yang["rho"],
                "1", yang["verdict"])  # fmt: skip
        res.notes.append(
            "Yang's gait with the adaptation on and the 40 estimates in the section: Newton found no "
            "isolated cycle in 12 iterations (1989 one-step simulations, measured 2026-12-23): the "
            "estimates drift along directions the gait does not excite, a continuum of cycles "
            "(multipliers at 1) rather than one. The atlas reports the frozen law."
        )  # fmt: skip
        ok = ok and abs(rab["rho"] - rab["analytic"]) < 1e-3
    stairs = _stairs(quick, bo, progress)
    for rise, v in stairs.items():
        label = f"stair design {100 * rise:g} cm (Tzafestas §4.3, CT)"
        res.add(f"{label}: spectral radius", None, v["rho"], "1", v["verdict"])
        if v["basin"] is not None:
            res.add(f"{label}: basin fraction", None, v["basin"], "1", f"returned within {bo['steps']} steps")
        t = v.get("tread_offset")
        if t:
            res.add(f"{label}: drift of the foot on the tread", None, 1e3 * t["drift"], "mm/stair",
                    f"multiplier {t['multiplier']:.6f}; climbs from u in [{t['window'][0]:.3f}, "
                    f"{t['window'][1]:.3f}] m; {t['stairs_to_edge']:.0f} stairs to its edge")  # fmt: skip
            n, k = v["analysis_evaluations"], v["tread_evaluations"]
            res.add(f"{label}: analysis time (fixed point, Jacobian, tread offset)", None,
                    v["analysis_seconds"], "s", f"{n} one-step simulations: {n - k} for the fixed point and "
                    f"the Jacobian, {k} for the tread offset")  # fmt: skip
    ramp = _ramp(bo)
    res.add(f"planner's ramp walk, slope {100 * RAMP:g} % (CT): spectral radius", None, ramp["rho"], "1",
            ramp["verdict"])  # fmt: skip
    res.add("planner's ramp walk: basin fraction", None, ramp["basin"], "1",
            f"returned within {bo['steps']} steps")
    ok = ok and ramp["verdict"] == "stable" and all(v["verdict"] == "stable" for v in stairs.values())
    res.notes += _stair_notes(stairs, ramp)
    # What the atlas shows that the papers do not.
    ct, smc = rows.get(("ct", 150.0, 0.0)), rows.get(("smc", 150.0, 0.0))
    if ct and smc and ct["basin"] is not None and smc["basin"] is not None:
        same = abs(ct["rho"] - smc["rho"]) < 0.01
        bigger = "larger" if smc["basin"] > ct["basin"] else "smaller"
        bigger = "the same" if smc["basin"] == ct["basin"] else bigger
        res.notes.append(
            f"Exact model, lambda = 150: CT spectral radius {ct['rho']:.4f}, basin fraction "
            f"{ct['basin']:.2f}; "
            f"SMC {smc['rho']:.4f}, {smc['basin']:.2f} (SMC's basin {bigger})."
            + (" The two laws impose the same outputs, so near the cycle they share its zero dynamics (the "
               "unactuated stance ankle): the dominant multiplier is the same whatever the tracking law, and "
               "SMC's lower tracking error does not make the cycle more stable." if same else "")
        )  # fmt: skip
    stable = [k for k, v in rows.items() if v["verdict"] == "stable"]
    res.notes.append(f"{len(stable)} of {len(rows)} Tzafestas configurations have a stable period-one cycle.")
    res.figures += _figure(rows, out, quick)
    res.figures += _stair_figure(stairs, out)
    res.passed = bool(ok and stable)
    return res
