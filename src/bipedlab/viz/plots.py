"""Time plots with labelled axes, units and legends (Tzafestas Fig. 8-11, 21-23)."""

from __future__ import annotations

import numpy as np

from .style import new_axes, styled

_axes = new_axes  # kept for the stick diagrams and users' code


#: Samples (``result.t``) up to which a walk's legends are placed by matplotlib's ``loc="best"``; beyond,
#: at a fixed place, the one "best" chose on the default walk (D118): "best" counts every sample of every
#: curve against each candidate place, which took seconds on a 10000-step walk's figures (and warned),
#: ~0.1 s a figure at the default walk's ~5000 samples; a fixed place on a short walk of another model or
#: terrain hid its data (the tzafestas-human stair walk's second impact's error and torque peaks; D119).
BEST_LEGEND_SAMPLES = 10_000


def _legend_place(result, loc, fixed):
    """``loc`` if given, else "best" on a walk of at most :data:`BEST_LEGEND_SAMPLES` samples, else
    ``fixed``."""
    if loc is not None:
        return loc
    return "best" if np.size(result.t) <= BEST_LEGEND_SAMPLES else fixed


#: Impacts beyond which no impact lines are drawn: they would fill the axes grey (and an
#: artist per line made a 100000-step walk's figures take minutes and a GB).
MAX_IMPACT_LINES = 1000


def _impact_lines(ax, result):
    if len(result.impacts) > MAX_IMPACT_LINES:
        return
    for imp in result.impacts:
        ax.axvline(imp.time, color="0.85", lw=0.8, zorder=0)


def output_labels(result, outputs=None) -> list[str]:
    """Names of the tracked outputs: ``q_j`` for a joint coordinate, ``theta_i`` for an absolute
    angle (e.g. the torso's, Tzafestas eq. (59)), ``z_k`` otherwise."""
    if outputs is None:
        return [f"q{j}" for j in result.actuated]
    R = np.asarray(outputs, dtype=float)
    labels = []
    for k, j in enumerate(result.actuated):
        row = R[j]
        if np.allclose(row, result.joint_map[j]):
            labels.append(f"q{j}")
        elif np.count_nonzero(row) == 1 and np.isclose(row.max(), 1.0):
            labels.append(f"theta{int(np.argmax(row)) + 1}")
        else:
            labels.append(f"z{k + 1}")
    return labels


@styled
def plot_angles(result, ax=None, reference=True, labels=None, outputs=None, legend_loc=None):
    """Tracked outputs y = r + e (the actuated joints, or the controller's outputs) and their
    references r against time; solid measured, dashed reference.

    ``outputs``, the controller's output matrix (e.g. the torso-vertical outputs of Tzafestas
    et al. 1996, eq. (59), :func:`bipedlab.control.computed_torque.torso_vertical_outputs`),
    names the curves (:func:`output_labels`: theta3 for the torso angle); ``labels`` overrides.
    ``legend_loc``: the legend's place (matplotlib's ``loc``); by default matplotlib's "best" on a walk of
    at most :data:`BEST_LEGEND_SAMPLES` samples, on a longer one a fixed place, not searched (D118, D119).
    """
    ax = new_axes(ax)
    measured = result.reference + result.error  # error e = y - r, recorded by the simulator
    if not np.isfinite(measured).any():
        measured = (result.theta @ result.joint_map.T)[:, result.actuated]
    labels = labels or output_labels(result, outputs)
    for k in range(measured.shape[1]):
        line = ax.plot(result.t, measured[:, k], label=labels[k])[0]
        if reference:
            ax.plot(result.t, result.reference[:, k], "--", lw=0.9, color=line.get_color())
    _impact_lines(ax, result)
    ax.set(
        xlabel="time (s)",
        ylabel="angle (rad)",
        title=f"{result.model_name}: tracked angles (solid) and references (dashed)",
    )
    ax.legend(ncol=4, loc=_legend_place(result, legend_loc, "center right"))
    return ax


@styled
def plot_errors(result, ax=None, labels=None, legend_loc=None):
    """|e_1| + ... + |e_m| against time (Tzafestas Fig. 9, 24), and each |e_j| thinly (``legend_loc``: as
    :func:`plot_angles`')."""
    ax = new_axes(ax)
    labels = labels or [f"q{j}" for j in result.actuated]
    for k in range(result.error.shape[1]):
        ax.plot(result.t, np.abs(result.error[:, k]), lw=0.7, alpha=0.8, label=f"|e| of {labels[k]}")
    ax.plot(result.t, np.abs(result.error).sum(axis=1), lw=1.2, color="k", label="sum")
    _impact_lines(ax, result)
    ax.set(
        xlabel="time (s)",
        ylabel="tracking error (rad)",
        title=f"sum of |e_j|; average {result.average_tracking_error():.4g} rad",
    )
    ax.legend(ncol=5, loc=_legend_place(result, legend_loc, "upper right"))
    return ax


@styled
def plot_torques(result, ax=None, legend_loc=None):
    """Joint torques against time (Tzafestas Fig. 10; ``legend_loc``: as :func:`plot_angles`')."""
    ax = new_axes(ax)
    for k, j in enumerate(result.actuated):
        ax.plot(result.t, result.tau[:, k], lw=1.0, label=f"tau{k + 1} (joint q{j})")
    _impact_lines(ax, result)
    ax.set(xlabel="time (s)", ylabel="torque (N m)", title="joint torques")
    ax.legend(ncol=2, loc=_legend_place(result, legend_loc, "lower right"))
    return ax


def com_positions(result, model=None) -> np.ndarray:
    """World position (x, y) of the total centre of mass at every sample, (N, 2) in m."""
    model = model if model is not None else result.model
    eng = model.engine
    out = np.empty((result.t.size, 2))
    for i in range(result.t.size):
        out[i] = eng.points(result.theta[i], int(result.stance[i]))["com"] + result.foot[i]
    return out


@styled
def plot_com(result, model=None, axes=None):
    """Centre-of-mass coordinates against time (Tzafestas Fig. 21) and its path y(x).

    Returns the two Axes (time plot, path).
    """
    import matplotlib.pyplot as plt

    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(9.0, 3.2), constrained_layout=True)
    ax_t, ax_p = axes
    com = com_positions(result, model)
    ax_t.plot(result.t, com[:, 0], label="x_G")
    ax_t.plot(result.t, com[:, 1], label="y_G")
    _impact_lines(ax_t, result)
    ax_t.set(xlabel="time (s)", ylabel="COM position (m)", title="centre of mass against time")
    ax_t.legend(loc=_legend_place(result, None, "upper left"))
    ax_p.plot(com[:, 0], com[:, 1], color="C2", label="COM path")
    ax_p.plot(result.foot[:, 0], result.foot[:, 1], ".", ms=3, color="0.4", label="stance foot")
    ax_p.set(xlabel="x (m)", ylabel="y (m)", title="COM path")
    ax_p.legend(loc=_legend_place(result, None, "center right"))
    return axes
