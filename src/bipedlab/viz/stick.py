"""Stick diagrams of a walk (Tzafestas Fig. 12, 20)."""

from __future__ import annotations

import numpy as np

from .plots import _axes


def stick_points(result, model, index: int) -> np.ndarray:
    """World coordinates of the stick figure at sample ``index``: (k, 2) polyline vertices.

    Order: stance foot, (stance knee), hip, torso top, hip, (swing knee), swing foot.
    """
    eng = model._engine
    pts = eng.points(result.theta[index], int(result.stance[index]))
    names = [p for p in eng.point_names if not p.startswith("com")]
    hip = names.index("hip")
    chain = names[: hip + 1] + ["torso_top", "hip"] + names[hip + 2 :]
    foot = result.foot[index]
    return np.array([pts[name] + foot for name in chain])


def plot_stick(result, model=None, ax=None, every: float = 0.05, terrain=None):
    """Superimposed stick figures every ``every`` seconds, world frame, equal axes."""
    model = model if model is not None else result.model
    ax = _axes(ax)
    times = np.arange(result.t[0], result.t[-1] + 1e-12, every)
    idx = np.unique(np.searchsorted(result.t, times).clip(0, result.t.size - 1))
    cmap = __import__("matplotlib").colormaps["viridis"]
    for k, i in enumerate(idx):
        xy = stick_points(result, model, i)
        ax.plot(xy[:, 0], xy[:, 1], "-", lw=0.8, color=cmap(k / max(len(idx) - 1, 1)))
    x = np.linspace(result.foot[:, 0].min() - 0.5, result.foot[:, 0].max() + 1.0, 400)
    ground = np.zeros_like(x) if terrain is None else terrain.height(x)
    ax.plot(x, ground, color="0.3", lw=1.0)
    ax.set_aspect("equal")
    ax.set(xlabel="x (m)", ylabel="y (m)", title=f"{result.model_name}: stick diagram every {every} s")
    return ax
