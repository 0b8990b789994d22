"""Figures of the ``yang-adaptive`` study, numbered after the paper's (Fig. 3-15)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..gaits import yang as gait  # noqa: E402
from .yang_walk import to_yang_labels  # noqa: E402

LABELS = ("e1 (right leg)", "e2 (trunk)", "e3 (left leg)")


def _save(fig, out, name):
    fig.savefig(out / name, dpi=110)
    plt.close(fig)
    return name


def _errors(out, key, label, runs):
    fig, axes = plt.subplots(len(runs), 1, figsize=(8, 2.3 * len(runs)), sharex=True, sharey=True,
                             constrained_layout=True)  # fmt: skip
    for ax, (title, w) in zip(axes, runs, strict=True):
        for j in range(3):
            ax.plot(w.t, w.error_yang[:, j], lw=0.6, label=LABELS[j])
        ax.set(ylabel="error (rad)", title=f"{label}: {title}")
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=3, fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time (s)")
    return _save(fig, out, f"yang-errors-{key}.png")


def _generalized_torques(w, plant):
    """T_theta = E tau of eq. (1) in Yang's labels: (M1 - M2, M2 + M4, -M4) in right support."""
    T = w.tau @ plant.input_matrix.T
    return to_yang_labels(T, w.stance)


def draw(out, walks, diag, ref, quick):
    """Write the figures into ``out``; return (file, caption) pairs."""
    figs = []
    # Fig. 3: the desired gait, three cycles, in Yang's labels.
    t = np.linspace(0, 6 * gait.PERIOD, 1200, endpoint=False)
    step = np.floor(t / gait.PERIOD).astype(int)
    q, _, _ = gait.desired(t - step * gait.PERIOD)
    qy = to_yang_labels(q, step % 2)
    fig, ax = plt.subplots(figsize=(8, 3), constrained_layout=True)
    for j, name in enumerate(("theta1d", "theta2d", "theta3d")):
        ax.plot(t, qy[:, j], label=name)
    ax.set(xlabel="time (s)", ylabel="angle (rad)", title="Desired gait (23)-(24), three cycles (Fig. 3a)")
    ax.legend(ncol=3, fontsize=8, loc="lower left")  # where "best" put it (D118: a walk's time series)
    figs.append((_save(fig, out, "yang-desired.png"), "Desired joint trajectories (23)-(24) (Fig. 3a)."))

    from .yang import CASES

    for key, label, _, gi, paper_figs, _ in CASES:
        frozen, adapt, floor, _, _, nodz = walks[key]
        runs = (("without adaptation", frozen), (f"with adaptation, Gamma^-1 = {gi}, dead zone 0.2 s", adapt),
                ("with adaptation, no dead zone", nodz), ("true parameters (floor)", floor))  # fmt: skip
        figs.append((_errors(out, key, label, runs), f"Position errors, {label} ({paper_figs})."))

    for key, paper in (("m2-25", "Fig. 5"), ("m2+25", "Fig. 7")):
        _, adapt, _, _, plant, _ = walks[key]
        T = _generalized_torques(adapt, plant)
        fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), constrained_layout=True)
        first = adapt.t < 3 * 2 * gait.PERIOD
        for j in range(3):
            axes[0].plot(adapt.t[first], T[first, j], lw=0.9, label=f"tau{j + 1}")
            axes[1].plot(adapt.t, T[:, j], lw=0.4, label=f"tau{j + 1}")
        axes[0].set(title=f"{key}, with adaptation: torques of eq. (1), three cycles", ylabel="N m")
        axes[1].set(title="all cycles", xlabel="time (s)", ylabel="N m")
        axes[0].legend(ncol=3, fontsize=8, loc="upper right")
        caption = f"Torques tau1-3 with adaptation, {key} ({paper})."
        figs.append((_save(fig, out, f"yang-torques-{key}.png"), caption))

    _, adapt, _, ctrl, plant, _ = walks["m2-25"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True, constrained_layout=True)
    for s, (ax, side) in enumerate(zip(axes, ("right", "left"), strict=True)):
        nominal = ctrl._nominal[s]
        true = plant.engine.parameters("rowwise", s)
        p = adapt.internal[:, 10 * s : 10 * s + 10] / nominal
        for k in range(10):
            line = ax.plot(adapt.t, p[:, k], lw=0.8, label=f"p{side[0]}{k}")[0]
            ax.axhline(true[k] / nominal[k], color=line.get_color(), ls=":", lw=0.8)
        ax.set(title=f"{side} support: estimate / initial estimate (dotted: true)", xlabel="time (s)")
    axes[0].set_ylabel("estimate / initial estimate")
    axes[1].legend(ncol=2, fontsize=7, loc="lower left")
    figs.append((_save(fig, out, "yang-estimates-m2-25.png"),
                 "The 20 estimates, m2 -25 %, right and left support (Fig. 8, 9)."))  # fmt: skip

    from .yang import _rms_per_cycle

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), sharey=True, constrained_layout=True)
    frozen, adapt, floor, _, _, nodz = walks["m2-25"]
    groups = {
        "impact (paper)": {"frozen": frozen, "adaptive": adapt, "adaptive, no dead zone": nodz,
                           "floor": floor},  # fmt: skip
        "continuous (no impact)": diag["continuous"],
        "reset (no transient)": diag["reset"],
    }
    for ax, (title, group) in zip(axes, groups.items(), strict=True):
        for name, w in group.items():
            if name.startswith("Slotine") or "0.4" in name or "filtered" in name:
                continue
            ax.semilogy(np.arange(len(_rms_per_cycle(w))) + 1, _rms_per_cycle(w), label=name)
        ax.set(title=f"m2 -25 %, exchange: {title}", xlabel="cycle")
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("RMS error per cycle (rad)")
    axes[0].legend(fontsize=7, loc="upper right")
    figs.append((_save(fig, out, "yang-exchange-models.png"),
                 "RMS error per cycle, m2 -25 %, under the three exchange models."))  # fmt: skip
    return figs


def exchange_energy(out, energy):
    """The exchange's energy balance and the floor / frozen ratio over the geometry family."""
    e, rows = energy["energy"], energy["floors"]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.4), constrained_layout=True)
    values = [e.before, e.desired_after, e.impact_after]
    names = ["before (T-)", "desired after (0+)", "after the impact"]
    a.bar(names, values, color=["0.5", "tab:red", "tab:blue"])
    a.set(ylabel="kinetic energy (J)", title="The desired gait gains energy through the exchange")
    a.grid(alpha=0.3, axis="y")
    ratios = [r["ratio"] for r in rows]
    b.bar(np.arange(len(ratios)), ratios, color=["tab:orange"] + ["tab:gray"] * (len(ratios) - 1))
    b.axhline(0.1, color="k", ls="--", lw=1, label="0.1: what a 10x reduction needs")
    b.set(xlabel="geometry (0: ours)", ylabel="floor / frozen RMS", ylim=(0, max(0.6, max(ratios) * 1.1)),
          title="Exact inverse dynamics vs frozen m2 -25 % estimates")  # fmt: skip
    b.legend(fontsize=8, loc="upper right")
    return (_save(fig, out, "yang-exchange-energy.png"),
            "Kinetic energy at the exchange of the desired gait (left) and the floor / frozen ratio "
            "over geometries around our reading of the missing Fig. 2 (right).")
