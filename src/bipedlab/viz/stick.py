"""Stick diagrams of a walk (Tzafestas Fig. 12 on flat ground, Fig. 20 on stairs)."""

from __future__ import annotations

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.colors import to_rgba

from . import style
from .style import new_axes, styled


def stick_points(result, model, index: int) -> np.ndarray:
    """World coordinates of the stick figure at sample ``index``: (k, 2) polyline vertices.

    Order: stance foot, (stance knee), hip, torso top, hip, (swing knee), swing foot.
    """
    eng = model.engine
    pts = eng.points(result.theta[index], int(result.stance[index]))
    names = [p for p in eng.point_names if not p.startswith("com")]
    hip = names.index("hip")
    chain = names[: hip + 1] + ["torso_top", "hip"] + names[hip + 2 :]
    foot = result.foot[index]
    return np.array([pts[name] + foot for name in chain])


def stick_parts(result, model, index: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(stance leg, torso, swing leg) polylines of :func:`stick_points`, each from or to the hip."""
    xy = stick_points(result, model, index)
    hip = (len(xy) - 3) // 2  # chain = stance ... hip, top, hip ... swing, symmetric legs
    return xy[: hip + 1], xy[hip : hip + 2], xy[hip + 2 :]


def terrain_profile(result, terrain=None, margin=(0.5, 1.0), n=800) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) of the ground under the walk, for drawing."""
    x = np.linspace(result.foot[:, 0].min() - margin[0], result.foot[:, 0].max() + margin[1], n)
    return x, (np.zeros_like(x) if terrain is None else np.asarray(terrain.height(x), dtype=float))


@styled
def plot_stick(result, model=None, ax=None, every: float = 0.05, terrain=None):
    """Stick figures every ``every`` seconds, superimposed in the world frame, equal axes.

    As Tzafestas Fig. 12 (flat ground) and Fig. 20 (stairs): the stance leg blue, the swing
    leg orange, the torso dark; later figures drawn darker, so the direction of time reads.
    """
    if not (isinstance(every, int | float | np.number) and not isinstance(every, bool) and every > 0
            and np.isfinite(every)):  # fmt: skip
        raise ValueError(f"every must be a positive finite number of seconds, got {every!r}")
    if result.t.size == 0:  # a Result sliced to nothing: numpy's "zero-size array to reduction" else
        raise ValueError("plot_stick draws a Result's samples, and this one has none")
    model = model if model is not None else result.model
    width = float(np.ptp(result.foot[:, 0])) + 1.5
    ax = new_axes(ax, figsize=(min(max(4.0, 2.2 * width), 14.0), 3.2))
    times = np.arange(result.t[0], result.t[-1] + 1e-12, every)
    idx = np.unique(np.searchsorted(result.t, times).clip(0, result.t.size - 1))
    # One collection of every figure's three polylines, in the order separate lines would be
    # drawn (each with its own colour and alpha): the same picture as one Line2D per polyline,
    # at a fraction of the cost (hundreds of artists made and laid out, D103).
    paths, colors = [], []
    for k, i in enumerate(idx):
        alpha = 0.35 + 0.65 * k / max(len(idx) - 1, 1)
        parts = stick_parts(result, model, i)
        for part, color in zip(parts, (style.STANCE, style.TORSO, style.SWING), strict=True):
            paths.append(part)
            colors.append(to_rgba(color, alpha))
    sticks = LineCollection(paths, colors=colors, linewidths=0.7, capstyle="projecting", joinstyle="round")
    ax.add_collection(sticks, autolim=True)
    ax.autoscale_view()
    ax.plot(*terrain_profile(result, terrain), color=style.GROUND, lw=1.0)
    ax.plot([], [], color=style.STANCE, label="stance leg")
    ax.plot([], [], color=style.SWING, label="swing leg")
    ax.plot([], [], color=style.TORSO, label="torso")
    ax.set_aspect("equal")
    ax.set(xlabel="x (m)", ylabel="y (m)", title=f"{result.model_name}: stick diagram every {every} s")
    ax.legend(ncol=3, loc="upper left")
    return ax
