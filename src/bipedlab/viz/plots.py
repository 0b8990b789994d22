"""Time plots with labelled axes, units and legends."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _axes(ax):
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.5), constrained_layout=True)
    return ax


def _impact_lines(ax, result):
    for imp in result.impacts:
        ax.axvline(imp.time, color="0.85", lw=0.8, zorder=0)


def plot_angles(result, ax=None, reference=True):
    """Joint coordinates q (actuated joints) and their references against time."""
    ax = _axes(ax)
    q = result.theta @ result.joint_map.T
    for k, j in enumerate(result.actuated):
        line = ax.plot(result.t, q[:, j], lw=1.2, label=f"q{j}")[0]
        if reference:
            ax.plot(result.t, result.reference[:, k], "--", lw=0.9, color=line.get_color())
    _impact_lines(ax, result)
    ax.set(
        xlabel="time (s)",
        ylabel="joint angle (rad)",
        title=f"{result.model_name}: joints (dashed: reference)",
    )
    ax.legend(ncol=4, fontsize=8)
    return ax


def plot_errors(result, ax=None):
    """|e_1| + ... + |e_m| against time (Tzafestas Fig. 9, 24)."""
    ax = _axes(ax)
    ax.plot(result.t, np.abs(result.error).sum(axis=1), lw=1.0, color="C3")
    _impact_lines(ax, result)
    ax.set(
        xlabel="time (s)",
        ylabel="tracking error (rad)",
        title=f"sum of |e_j|; average {result.average_tracking_error():.4g} rad",
    )
    return ax


def plot_torques(result, ax=None):
    """Joint torques against time (Tzafestas Fig. 10)."""
    ax = _axes(ax)
    for k, j in enumerate(result.actuated):
        ax.plot(result.t, result.tau[:, k], lw=1.0, label=f"tau{k + 1} (joint q{j})")
    _impact_lines(ax, result)
    ax.set(xlabel="time (s)", ylabel="torque (N m)", title="joint torques")
    ax.legend(ncol=2, fontsize=8)
    return ax
