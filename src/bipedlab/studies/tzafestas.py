"""Reproductions of Tzafestas, Raibert & Tzafestas (1996) §4.1-4.3.

* ``tzafestas-ct-bandwidth``: computed torque at lambda = 100, 150, 200, small biped (Fig. 9-12).
* ``tzafestas-pd-vs-ct``: local PD against computed torque, both bipeds (Fig. 13-19).
* ``tzafestas-stairs``: stair climbing under computed torque, exact parameters (Fig. 20-23).

Average tracking error (the paper's, Fig. 24 caption and §4.2): the time average of
|e_1| + |e_2| + |e_3| + |e_4| over the window the paper plots (0-4 s for Fig. 9a, 3 s for
Fig. 14 and 18), ``Result.average_tracking_error``. With eq. (59) the stance hip's error is
e_2 = q2 - q_r2 = -theta3, and the logged output error is theta3 - 0: the same |e_2|.
"""

from __future__ import annotations

import numpy as np

from .. import models, papers
from ..control import ComputedTorque, JointPD
from ..control.pd import inertia_scaled_gains
from ..gaits.tzafestas import STAIR_DESIGN, plot_reference, stair_gait, stair_touchdown, walking_gait
from ..scenario import DEFAULT_STAIR_TREAD, TZAFESTAS_STAIRS, TZAFESTAS_WALK
from ..sim import simulate
from ..terrain import Stairs
from .base import StudyResult, register

PAPER = papers.TZAFESTAS
_CONTACT = ("SLIP", "LIFTOFF", "SCUFF", "PENETRATION", "INADMISSIBLE_IMPACT", "TRIP")


def _max_abs(x) -> float:
    """Largest finite |x| (the logs hold NaN where no control sample was taken)."""
    x = np.abs(np.asarray(x, dtype=float))
    return float(x[np.isfinite(x)].max())


def walk(name, controller="ct", bandwidth=150.0, *, duration=4.0, control_period=0.002, gait=None, mu=0.66,
         **sim):  # fmt: skip
    """One walk of a Tzafestas biped with its registered gait (contact monitored, not stopping).

    ``controller``: "ct" (eq. (60a)-(60b)), "pd" (local PD, K_P = lambda^2, K_D = 2 lambda,
    eq. (26) read literally) or "pd-scaled" (:func:`inertia_scaled_gains`).
    """
    M = models.get(name)
    plan = walking_gait(M, **(TZAFESTAS_WALK[name] if gait is None else gait))
    if controller == "ct":
        ctrl = ComputedTorque(M, plan.reference, bandwidth=bandwidth, outputs=plan.outputs, blend=plan.blend)
    elif controller == "pd":
        ctrl = JointPD(M, plan.reference, bandwidth=bandwidth, outputs=plan.outputs)
    elif controller == "pd-scaled":
        kp, kd = inertia_scaled_gains(M, bandwidth, outputs=plan.outputs)
        ctrl = JointPD(M, plan.reference, kp=kp, kd=kd, outputs=plan.outputs)
    else:
        raise ValueError(f"controller must be 'ct', 'pd' or 'pd-scaled', got {controller!r}")
    step = min(control_period, 0.0005)
    return simulate(
        M, ctrl, initial=(plan.theta0, plan.dtheta0), duration=duration, control_period=control_period,
        substep=step, mu=mu, contact="record", **sim,
    )  # fmt: skip


#: The paper-like construction (issue 20 item 1): the paper's posture q_h = q_k = 0.52 (§4.1),
#: references that start each step at the touchdown posture at rest (not at the post-impact
#: state: the paper describes none), its default timing, and infinite friction (§2.2:
#: "sufficiently large") with the violations recorded (run with ``mu=None``; the friction
#: ratio is read off the log against 0.66).
PAPER_CONSTRUCTION = {name: dict(q_h=0.52, q_k=0.52, step_time=0.4, post_impact_rates=False)
                      for name in ("tzafestas-small", "tzafestas-human")}  # fmt: skip


def paper_walk(name, controller="ct", bandwidth=150.0, **kw):
    """:func:`walk` on the paper-like construction (:data:`PAPER_CONSTRUCTION`, mu = infinity)."""
    return walk(name, controller, bandwidth, gait=PAPER_CONSTRUCTION[name], mu=None, **kw)


def friction_ratio(result) -> float:
    """Largest |F_x| / F_y of the stance foot over the logged samples (nan if F_y <= 0 somewhere)."""
    F = result.reaction[np.isfinite(result.reaction).all(axis=1)]
    if not F.size or (F[:, 1] <= 0).any():
        return float("nan")
    return float(np.max(np.abs(F[:, 0]) / F[:, 1]))


def error_measures(result, t_max) -> dict:
    """Time averages over [0, t_max] of sum|e_j| (ours), ||e||_2, max_j |e_j| and sum e_j^2."""
    sel = (result.t <= t_max) & np.isfinite(result.error).all(axis=1)
    e, t = result.error[sel], result.t[sel]
    span = t[-1] - t[0]

    def avg(y):
        return float(np.trapezoid(y, t) / span)

    return {"sum |e_j|": avg(np.abs(e).sum(axis=1)), "||e||_2": avg(np.linalg.norm(e, axis=1)),
            "max_j |e_j|": avg(np.abs(e).max(axis=1)), "sum e_j^2": avg((e**2).sum(axis=1))}  # fmt: skip


def contact_events(result) -> int:
    """Number of contact-constraint violations recorded (slip, lift-off, scuff, ...)."""
    return sum(len(result.events_of(k)) for k in _CONTACT)


def settling_times(result, fraction=0.05, t_max=None):
    """Per impact: time until |e_1| + ... + |e_4| stays below ``fraction`` of its post-impact peak.

    The paper reads "the tracking error is returned to zero after a time period" off Fig. 9b
    and 11; we make that the 5 % settling time of the summed error within each step (a
    fixed, classical threshold; the sampled loop leaves a floor of ~0.5 mrad mid-swing).
    """
    err = np.abs(result.error).sum(axis=1)
    out = []
    times = [i.time for i in result.impacts] + [result.t[-1]]
    for a, b in zip(times[:-1], times[1:], strict=True):
        if t_max is not None and a > t_max:
            break
        sel = (result.t > a) & (result.t < b) & np.isfinite(err)
        if sel.sum() < 3:
            continue
        t, e = result.t[sel], err[sel]
        peak = e.max()
        above = np.flatnonzero(e > fraction * peak)
        out.append(float(t[above[-1]] - a) if above.size else 0.0)
    return np.array(out)


def _strides(result):
    return np.array([i.step_length for i in result.impacts])


def _save(fig, out, name, caption, res):
    fig.savefig(out / name, dpi=90)
    res.figures.append((name, caption))
    import matplotlib.pyplot as plt

    plt.close(fig)


@register("tzafestas-ct-bandwidth", "Computed torque at lambda = 100, 150, 200 (small biped)", PAPER)
def ct_bandwidth(quick=False, out=None, progress=None):
    """§4.2, Fig. 9-12: average tracking error and error-vanishing time after each impact."""
    res = StudyResult("tzafestas-ct-bandwidth", "Tzafestas §4.2: CT bandwidth, small biped (Fig. 9-12)")
    duration = 1.5 if quick else 4.0
    paper_ate = {100.0: 0.0123, 150.0: 0.0070, 200.0: 0.0014}
    paper_settle = {100.0: 0.1, 150.0: 0.05, 200.0: 0.04}
    runs = {}
    for lam in paper_ate:
        r = walk("tzafestas-small", "ct", lam, duration=duration)
        runs[lam] = r
        ts = settling_times(r)
        st = _strides(r)
        res.add(f"average tracking error, lambda={lam:g} (0-{duration:g} s)", paper_ate[lam],
                r.average_tracking_error(t_max=duration), "rad", "time average of sum |e_j|")  # fmt: skip
        res.add(f"error back to zero after impact, lambda={lam:g}", paper_settle[lam],
                float(np.median(ts)) if ts.size else float("nan"), "s", "median 5 % settling")  # fmt: skip
        res.add(f"steps completed, lambda={lam:g}", None, r.n_steps, "", r.status.name)
        res.add(f"contact violations, lambda={lam:g}", None, contact_events(r), "",
                "slip, lift-off, scuff, penetration, inadmissible impact (mu = 0.66)")  # fmt: skip
        res.add(f"stride, lambda={lam:g}", None, float(st[1:].mean()) if st.size > 1 else float("nan"), "m",
                "eq. (61) gives 0.3287 m for q_h = 0.40, q_k = 0.30")  # fmt: skip
        res.add(f"peak torque, lambda={lam:g}", None, r.peak_torque(), "N m", "right after each impact")
    res.notes.append(
        "Gait: tzafestas-small preset (q_h = 0.40, q_k = 0.30; the paper's 0.52/0.52 leaves the trailing "
        "foot on the ground at each impact). CT with the nominal model, T_s = 2 ms, no blend."
    )
    _ct_paper_construction(res, runs, duration, paper_ate, paper_settle)
    res.passed = all(r.success and contact_events(r) == 0 for r in runs.values())
    res.settings.update(duration=duration, control_period=0.002, model="tzafestas-small")
    if out is not None:
        _ct_figures(runs, out, res)
    return res


def _ct_paper_construction(res, runs, duration, paper_ate, paper_settle):
    """The same study on the paper-like construction, and the error's fall with lambda by measure."""
    tag = "(paper's construction)"
    paper_runs = {}
    for lam in paper_ate:
        r = paper_walk("tzafestas-small", "ct", lam, duration=duration)
        paper_runs[lam] = r
        ts = settling_times(r)
        res.add(f"average tracking error, lambda={lam:g} {tag}", paper_ate[lam],
                r.average_tracking_error(t_max=duration), "rad",
                "q_h = q_k = 0.52, references from the touchdown posture at rest, mu = inf")  # fmt: skip
        res.add(f"error back to zero after impact, lambda={lam:g} {tag}", paper_settle[lam],
                float(np.median(ts)) if ts.size else float("nan"), "s", "median 5 % settling")  # fmt: skip
        res.add(f"peak torque, lambda={lam:g} {tag}", None, r.peak_torque(), "N m")
        res.add(f"steps / contact violations recorded, lambda={lam:g} {tag}", None,
                f"{r.n_steps} / {contact_events(r)}", "",
                f"{len(r.events_of('INADMISSIBLE_IMPACT'))} inadmissible impacts; largest |Fx|/Fy "
                f"{friction_ratio(r):.3f} (limit 0.66 not enforced)")  # fmt: skip
    paper_ratio = paper_ate[100.0] / paper_ate[200.0]
    for label, rr in (("ours", runs), ("paper's construction", paper_runs)):
        m = {lam: error_measures(r, duration) for lam, r in rr.items()}
        for key in m[100.0]:
            res.add(f"error falls from lambda 100 to 150; to 200, measure {key}, {label}",
                    f"{paper_ate[100.0] / paper_ate[150.0]:.3g}; {paper_ratio:.3g}",
                    f"{m[100.0][key] / m[150.0][key]:.3g}; {m[100.0][key] / m[200.0][key]:.3g}", "",
                    "time average over the window; a rate step at each impact gives lambda^-2 for "
                    "|e| (4x), lambda^-3 for e^2 (8x)")  # fmt: skip


def _ct_figures(runs, out, res):
    import matplotlib.pyplot as plt

    from ..viz.plots import plot_torques
    from ..viz.stick import plot_stick

    fig, ax = plt.subplots(figsize=(7, 3.2), constrained_layout=True)
    for lam, r in runs.items():
        ax.plot(r.t, np.abs(r.error).sum(axis=1), lw=0.9, label=f"lambda = {lam:g}")
    ax.set(xlabel="time (s)", ylabel="sum |e_j| (rad)", title="CT tracking error (Fig. 9a, 11)")
    ax.legend(loc="upper left")  # each legend of a walk's time series where "best" put it (D118)
    _save(fig, out, "ct_errors.png", "Tracking error for lambda = 100, 150, 200 (Fig. 9a, 11)", res)
    r = runs[100.0]
    t_imp = r.impacts[1].time if len(r.impacts) > 1 else r.t[-1] / 2
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2), constrained_layout=True)
    for lam, rr in runs.items():
        sel = (rr.t > t_imp - 0.1) & (rr.t < t_imp + 0.3)
        axes[0].plot(rr.t[sel], np.abs(rr.error[sel]).sum(axis=1), lw=0.9, label=f"lambda = {lam:g}")
    axes[0].set(xlabel="time (s)", ylabel="sum |e_j| (rad)", title="around an impact (Fig. 9b)")
    axes[0].legend(fontsize=7, loc="upper right")
    plot_torques(r, ax=axes[1])
    axes[1].set_xlim(t_imp - 0.05, t_imp + 0.15)
    axes[1].set_title("torques at the exchange, lambda = 100 (Fig. 10)")
    _save(fig, out, "ct_impact.png", "Error and torques around a support exchange (Fig. 9b, 10)", res)
    fig, ax = plt.subplots(figsize=(9, 3), constrained_layout=True)
    plot_stick(runs[150.0], ax=ax, every=0.08)
    _save(fig, out, "ct_stick.png", "Walking, lambda = 150 (Fig. 12)", res)
    for name in ("tzafestas-small", "tzafestas-human"):
        fig = plot_reference(walking_gait(models.get(name), **TZAFESTAS_WALK[name]))
        _save(fig, out, f"reference_{name}.png", f"Walking references z_d(t), {name} (Fig. 6, 8)", res)


@register("tzafestas-pd-vs-ct", "Local PD against computed torque, both bipeds", PAPER)
def pd_vs_ct(quick=False, out=None, progress=None):
    """§4.2, Fig. 13-19: PD and CT tracking errors, torques, torso posture."""
    res = StudyResult("tzafestas-pd-vs-ct", "Tzafestas §4.2: local PD vs computed torque (Fig. 13-19)")
    T = 1.0 if quick else 3.0
    # Local PD with K_P = lambda^2 (N m/rad) needs a near-continuous loop on these links
    # (K_D T_s / d_j < 2); the paper's 2 ms is for computed torque (§4.2 (ii)).
    fast = {"tzafestas-small": 2e-5, "tzafestas-human": 5e-5}
    cases = (("tzafestas-small", 200.0, 0.0107, 0.0014), ("tzafestas-human", 150.0, 0.0359, 0.0033))
    runs = {}
    for name, lam, p_pd, p_ct in cases:
        ct = walk(name, "ct", lam, duration=T)
        pd = walk(name, "pd", lam, duration=T, control_period=fast[name])
        pd_slow = walk(name, "pd", lam, duration=min(T, 1.0))
        pd_scaled = walk(name, "pd-scaled", lam, duration=T)
        runs[name] = (ct, pd, pd_scaled)
        tag = f"{name.split('-')[1]}, lambda={lam:g}"
        res.add(f"PD average tracking error, {tag}", p_pd, pd.average_tracking_error(t_max=T), "rad",
                f"K_P = lambda^2, K_D = 2 lambda, T_s = {fast[name]:g} s, over {T:g} s")  # fmt: skip
        res.add(f"CT average tracking error, {tag}", p_ct, ct.average_tracking_error(t_max=T), "rad",
                f"T_s = 2 ms, over {T:g} s")  # fmt: skip
        res.add(f"PD / CT error ratio, {tag}", p_pd / p_ct,
                pd.average_tracking_error(t_max=T) / ct.average_tracking_error(t_max=T), "")  # fmt: skip
        # The torso's output error theta3 - theta3_ref (column 1 of the outputs): the reference
        # is not 0 after an impact (it returns the torso to vertical from the impact's rotation).
        res.add(f"PD max |theta3 - theta3_ref| (torso drift), {tag}", None, _max_abs(pd.error[:, 1]), "rad",
                "Fig. 17: the torso cannot be kept vertical under PD")  # fmt: skip
        res.add(f"CT max |theta3 - theta3_ref|, {tag}", None, _max_abs(ct.error[:, 1]), "rad")
        res.add(f"PD steps / contact violations, {tag}", None, f"{pd.n_steps} / {contact_events(pd)}", "",
                pd.status.name)  # fmt: skip
        res.add(f"CT steps / contact violations, {tag}", None, f"{ct.n_steps} / {contact_events(ct)}", "",
                ct.status.name)  # fmt: skip
        res.add(f"PD at T_s = 2 ms (eq. (26) gains), {tag}", None, pd_slow.status.name, "",
                f"{pd_slow.n_steps} steps; the sampled loop is unstable")  # fmt: skip
        res.add(f"PD inertia-scaled gains at 2 ms, average error, {tag}", None,
                pd_scaled.average_tracking_error(t_max=T), "rad",
                f"{pd_scaled.status.name}, {contact_events(pd_scaled)} contact violations")  # fmt: skip
        res.add(f"CT peak torque, {tag}", None, ct.peak_torque(), "N m")
        res.add(f"PD peak torque, {tag}", None, pd.peak_torque(), "N m")
    small, human = runs["tzafestas-small"][0], runs["tzafestas-human"][0]
    ratio = _rms_torque(human) / _rms_torque(small)
    res.add("CT torque human / small (rms)", 10.0, ratio, "", "'about 10 times larger'; lambda 150, 200")
    res.add("CT torque human / small (peak)", 10.0, human.peak_torque() / small.peak_torque(), "")
    _pd_paper_construction(res, cases, fast, T)
    res.passed = all(r[0].success and contact_events(r[0]) == 0 for r in runs.values())
    res.settings.update(duration=T, pd_control_period=fast)
    if out is not None:
        _pd_figures(runs, out, res)
    return res


def _pd_paper_construction(res, cases, fast, T):
    """PD and CT on the paper-like construction, both bipeds; the torque ratio human / small."""
    tag = "(paper's construction)"
    ct_runs = {}
    for name, lam, p_pd, p_ct in cases:
        ct = paper_walk(name, "ct", lam, duration=T)
        pd = paper_walk(name, "pd", lam, duration=T, control_period=fast[name])
        ct_runs[name] = ct
        short = f"{name.split('-')[1]}, lambda={lam:g}"
        e_pd, e_ct = pd.average_tracking_error(t_max=T), ct.average_tracking_error(t_max=T)
        res.add(f"PD average tracking error, {short} {tag}", p_pd, e_pd, "rad", f"T_s = {fast[name]:g} s")
        res.add(f"CT average tracking error, {short} {tag}", p_ct, e_ct, "rad")
        res.add(f"PD / CT error ratio, {short} {tag}", p_pd / p_ct, e_pd / e_ct, "")
        for law, r in (("PD", pd), ("CT", ct)):
            res.add(f"{law} steps / contact violations recorded, {short} {tag}", None,
                    f"{r.n_steps} / {contact_events(r)}", "",
                    f"{r.status.name}; largest |Fx|/Fy {friction_ratio(r):.3f}; peak torque "
                    f"{r.peak_torque():.0f} N m")  # fmt: skip
    small, human = ct_runs["tzafestas-small"], ct_runs["tzafestas-human"]
    res.add(f"CT torque human / small (rms) {tag}", 10.0, _rms_torque(human) / _rms_torque(small), "")
    res.add(f"CT torque human / small (peak) {tag}", 10.0, human.peak_torque() / small.peak_torque(), "")


def _rms_torque(r):
    tau = r.tau[np.isfinite(r.tau).all(axis=1)]
    return float(np.sqrt((tau**2).mean()))


#: The places of the PD-against-CT figures' legends that differ between the bipeds (the error panel's, the
#: PD torques', the CT torques'), where matplotlib's "best" put them in the quick form: fixed (D118), as
#: every legend of a walk's time series ("best" counts every sample against each place).
PD_LEGENDS = {"small": ("center", "upper center", "lower right"),
              "human": ("upper right", "upper right", "upper right")}


def _pd_figures(runs, out, res):
    import matplotlib.pyplot as plt

    from ..viz.plots import plot_angles, plot_torques

    for name, (ct, pd, _) in runs.items():
        short = name.split("-")[1]
        fig, axes = plt.subplots(2, 2, figsize=(10, 6), constrained_layout=True)
        for r, label in ((pd, "PD"), (ct, "CT")):
            axes[0, 0].plot(r.t, np.abs(r.error).sum(axis=1), lw=0.9, label=label)
            axes[1, 1].plot(r.t, r.theta[:, 2], lw=0.9, label=label)
        axes[0, 0].set(xlabel="time (s)", ylabel="sum |e_j| (rad)", title="tracking error (Fig. 13, 14, 18)")
        axes[0, 0].legend(loc=PD_LEGENDS[short][0])
        plot_angles(pd, ax=axes[0, 1], legend_loc="center")
        axes[0, 1].set_title("joints under PD (Fig. 15)")
        plot_torques(pd, ax=axes[1, 0], legend_loc=PD_LEGENDS[short][1])
        axes[1, 0].set_title("torques under PD (Fig. 16)")
        axes[1, 1].set(xlabel="time (s)", ylabel="theta3 (rad)", title="torso posture (Fig. 17)")
        axes[1, 1].legend(loc="lower left")
        _save(fig, out, f"pd_vs_ct_{short}.png", f"PD against CT, {name} (Fig. 13-17)", res)
        fig, ax = plt.subplots(figsize=(7, 3.2), constrained_layout=True)
        plot_torques(ct, ax=ax, legend_loc=PD_LEGENDS[short][2])
        ax.set_title(f"CT torques, {name} (Fig. 19)")
        _save(fig, out, f"ct_torques_{short}.png", f"CT torques, {name} (Fig. 19)", res)


def climb(name, rise=0.10, *, stairs=10, tread=None, **gait):
    """Climb ``stairs`` stairs of height ``rise`` under CT at lambda = 150, exact model (§4.3)."""
    M = models.get(name)
    opts = {**TZAFESTAS_STAIRS[name], **gait}
    if tread is not None:
        opts["tread"] = tread
    tread = opts.pop("tread", DEFAULT_STAIR_TREAD)
    plan = stair_gait(M, rise, tread=tread, **opts)
    ct = ComputedTorque(M, plan.reference, bandwidth=150.0, outputs=plan.outputs, blend=plan.blend)
    # The first riser 0.2 m ahead of the stance foot (Stairs' default, as Scenario builds it):
    # the starting step lands near the middle of the first tread.
    terrain = Stairs(rise=rise, tread=tread, start=0.2, count=stairs + 2)
    r = simulate(M, ct, initial=(plan.theta0, plan.dtheta0), terrain=terrain, steps=stairs, mu=0.66,
                 contact="record")  # fmt: skip
    return r, terrain


def stairs_climbed(result, rise) -> int:
    """Consecutive steps, from the first, that each rose one stair with no contact violation.

    A step counts if its touchdown is ``rise`` up, its impact admissible, and no violation was
    recorded during it (the impact's own event is logged under the next step's index).
    """
    bad = {e.step for k in _CONTACT for e in result.events_of(k)}
    count = 0
    for i in result.impacts:
        if i.step in bad or not i.admissible or abs(i.step_height - rise) > 1e-6:
            break
        count += 1
    return count


def best_touchdown_margin(model, rise, tread, lean, torso_lean, bound=4.0, n=33) -> float:
    """Largest worst-case scaled margin of Chevallereau eq. (20) at a stair touchdown posture.

    Over swing hip and knee rates dq3, dq4 in [-bound, bound] (with dtheta1 = 1 rad/s, stance
    knee and torso at rest; every margin is linear in the rates, so the sign holds at any
    speed), among the rates that bring the swing foot down: min(impulse margins / 10 N s,
    trailing-foot velocity / 1 cm/s). Negative: no admissible impact in that range.
    """
    best = -np.inf
    for a in np.linspace(-bound, bound, n):
        for b in np.linspace(-bound, bound, n):
            imp = stair_touchdown(model, rise, tread, lean, torso_lean, (1.0, a, b, 0.0))[2]
            if imp.swing_foot_velocity[1] < 0.0:
                m = imp.margins(0.66)
                best = max(best, min(m[0] / 10.0, m[1] / 10.0, m[2] * 100.0))
    return float(best)


@register("tzafestas-stairs", "Stair climbing under computed torque (Fig. 20-23)", PAPER)
def stairs(quick=False, out=None, progress=None):
    """§4.3: at least 10 stairs of 10 cm, small biped, CT with exact parameters."""
    res = StudyResult("tzafestas-stairs", "Tzafestas §4.3: stair climbing (Fig. 20-23)")
    n = 3 if quick else 10
    runs = {}
    for name in ("tzafestas-small", "tzafestas-human"):
        r, terrain = climb(name, 0.10, stairs=n)
        runs[name] = (r, terrain)
        k = stairs_climbed(r, 0.10)
        short = name.split("-")[1]
        paper = "a sequence (Fig. 20)" if name.endswith("small") else None
        res.add(f"stairs of 10 cm climbed, {short}", paper, k, "", f"of {n} attempted; {r.status.name}")
        res.add(f"contact violations, {short}", None, contact_events(r), "",
                "slip, lift-off, scuff, penetration, inadmissible impact, trip (mu = 0.66)")  # fmt: skip
        res.add(f"all impacts admissible, {short}", None, r.all_impacts_admissible(), "")
        res.add(f"peak torque, {short}", None, r.peak_torque(), "N m", "at the support exchanges")
    r = runs["tzafestas-small"][0]
    last = r.impacts[-min(3, len(r.impacts)):]
    res.add("stride on the limit cycle, small", None, float(np.mean([i.step_length for i in last])), "m",
            f"tread {DEFAULT_STAIR_TREAD} m; last 3 steps")  # fmt: skip
    res.add("step time on the limit cycle, small", None, float(np.mean([i.step_duration for i in last])), "s")
    res.add("stance leg at touchdown, small", None, float(np.mean([i.theta[0] for i in last])), "rad",
            f"designed lean {STAIR_DESIGN['lean']}")  # fmt: skip
    lift_off = float(min(i.margins[2] for i in r.impacts))
    cone = float(min(min(i.margins[:2]) for i in r.impacts))
    res.add("trailing-foot lift-off velocity (min over impacts), small", None, lift_off, "m/s",
            "Chevallereau eq. (20): must be > 0")  # fmt: skip
    res.add("impulse friction-cone margin (min over impacts), small", None, cone, "N s",
            "min(Ix + mu Iy, -Ix + mu Iy)")  # fmt: skip
    tau = r.tau[np.isfinite(r.tau).all(axis=1)]
    res.add("rms torque, small", None, float(np.sqrt((tau**2).mean())), "N m")
    small = models.get("tzafestas-small")
    lean, torso, d = STAIR_DESIGN["lean"], STAIR_DESIGN["torso_lean"], DEFAULT_STAIR_TREAD
    for label, args in (
        ("earlier design (lean 0.30, tread 0.40), torso vertical", (0.30, 0.40, 0.0)),
        (f"our posture (lean {lean}, tread {d}), torso vertical", (lean, d, 0.0)),
        (f"our posture, torso leaning {torso} rad", (lean, d, torso)),
    ):
        res.add(f"best impact margin, {label}", None, best_touchdown_margin(small, 0.10, args[1], args[0],
                args[2]), "", "over |dq3|, |dq4| <= 4 dtheta1; < 0: no admissible impact")  # fmt: skip
    # The step planner's design beside this one (bipedlab.planning, docs/planner.md): a held
    # touchdown with the torso vertical (Tzafestas §4.3 (ii)), the margins of its Margins().
    from ..planning import StepPlanner

    planner = StepPlanner(small, mu=0.66)
    m, posture = planner.touchdown_margin(0.10, d)
    res.add("planner: best held touchdown margin at 10 cm, torso vertical, small", None, m, "",
            f"(lean, stance knee) = {posture}; >= 0: admissible with the planner's margins")  # fmt: skip
    res.add("planner: largest rise with an admissible held touchdown, small", None,
            planner.rise_limits(d)[1], "m", f"tread {d} m, mu = 0.66, torso vertical")  # fmt: skip
    _design_rows(res, n)
    from .tzafestas_stairs_smc import stairs_rows

    stairs_rows(res, quick, progress)
    res.passed = stairs_climbed(r, 0.10) >= n
    res.settings.update(stairs=n, rise=0.10, tread=DEFAULT_STAIR_TREAD, stairs_start=0.2, bandwidth=150.0,
                        mu=0.66)  # fmt: skip
    res.notes.append(
        "Gait: stair_gait defaults (STAIR_DESIGN, found by a search under contact='stop'); the torso leans "
        "forward 0.58 rad (the paper keeps it vertical, §4.3 (ii)); the human-sized biped runs the same "
        "design unchanged (it is a design for the small one)."
    )
    if out is not None:
        _stair_figures(runs["tzafestas-small"], out, res)
    return res


def _design_rows(res, n):
    """The searched stair designs beside the old one (issue 18, issue 20 item 4b): the table's design
    (gaits/stair_designs.py), the least torso lean that climbs 10 cm and the vertical torso
    (Tzafestas §4.3 (ii); gaits/stair_envelope.py ``LEAN_DESIGNS``), the human-sized biped's own design."""
    from ..gaits import stair_designs as SD
    from ..gaits import stair_envelope as SE

    small = models.get("tzafestas-small")
    d = DEFAULT_STAIR_TREAD
    designs = [("table's design (gaits.stair_designs)", SD.STAIR_TABLE[SD._key(small.name, 0.10, d)][0])]
    designs += [(f"torso lean held at {lean:g} rad", x) for lean, x in sorted(SE.LEAN_DESIGNS.items())]
    for label, x in designs:
        r = SD.simulate_design(small, 0.10, d, SD._options(x), steps=n)
        res.add(f"stairs of 10 cm climbed, small, {label}", "a sequence, torso vertical (§4.3 (ii))",
                stairs_climbed(r, 0.10), "", f"of {n}; walk margin {SD.walk_margin(r, 0.10, d, n):.3f} "
                f"(> 0: every margin met; searched, CT exact, mu = 0.66)")  # fmt: skip
    human = models.get("tzafestas-human")
    rises = SD.tabulated(human.name, 0.533)
    if rises:
        h = rises[len(rises) // 2]
        r = SD.simulate_design(human, h, 0.533, SD.stair_design(human.name, h, 0.533), steps=n)
        res.add(f"stairs of {h:g} m climbed, human, tread 0.533 m (its own design)", None,
                stairs_climbed(r, h), "",
                f"of {n}; tabulated rises {rises[0]:g}-{rises[-1]:g} m (gaits.stair_envelope)")  # fmt: skip


def _stair_figures(run, out, res):
    import matplotlib.pyplot as plt

    from ..viz.plots import plot_angles, plot_torques
    from ..viz.stick import plot_stick

    r, terrain = run
    fig, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
    plot_stick(r, ax=ax, every=0.08, terrain=terrain)
    _save(fig, out, "stairs_stick.png", "Climbing stairs of 10 cm (Fig. 20)", res)
    M = r.model
    com = np.array([M.engine.points(th, int(s))["com"] for th, s in zip(r.theta, r.stance, strict=True)])
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.4), constrained_layout=True)
    axes[0].plot(r.t, com[:, 0], label="cg_x")
    axes[0].plot(r.t, com[:, 1], label="cg_y")
    axes[0].set(xlabel="time (s)", ylabel="m", title="COM relative to the stance foot (Fig. 21)")
    axes[0].legend(loc="center left")
    plot_angles(r, ax=axes[1], legend_loc="center")
    axes[1].set_title("joint angles (Fig. 22)")
    plot_torques(r, ax=axes[2], legend_loc="upper left")
    axes[2].set_title("torques (Fig. 23)")
    _save(fig, out, "stairs_signals.png", "COM path, joint angles and torques on stairs (Fig. 21-23)", res)
    fig = plot_reference(stair_gait(M, 0.10, **TZAFESTAS_STAIRS[M.name]))
    _save(fig, out, "stairs_reference.png", "Stair references z_d(t) (modified Fig. 6, 8)", res)
