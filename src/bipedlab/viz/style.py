"""One look for every figure of bipedlab: fonts, grid, colours, line widths.

The style is applied with :func:`styled` around each plotting function (a matplotlib
``rc_context``), so a user's own global matplotlib settings are never changed.
"""

from __future__ import annotations

import functools

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
from cycler import cycler  # noqa: E402

#: Colour-blind-safe cycle (Okabe & Ito) used for joints, in order q1, q2, ...
COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")
#: Stance leg, swing leg, torso and COM in the stick figures and the animation.
STANCE, SWING, TORSO, COM, GROUND = "#0072B2", "#D55E00", "0.2", "#009E73", "0.35"

RC = {
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.labelsize": 9,
    "legend.fontsize": 8,
    "legend.frameon": False,
    "axes.grid": True,
    "grid.color": "0.9",
    "grid.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.prop_cycle": cycler(color=COLORS),
    "lines.linewidth": 1.2,
    "figure.dpi": 100,
    "savefig.dpi": 120,
    "savefig.bbox": "tight",
}


def styled(fn):
    """Run a plotting function under :data:`RC` (artists take the style when created)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with matplotlib.rc_context(RC):
            return fn(*args, **kwargs)

    return wrapper


def new_axes(ax=None, figsize=(7.0, 3.5)):
    """``ax`` itself, or the Axes of a new figure (constrained layout) when it is None."""
    if ax is None:
        _, ax = plt.subplots(figsize=figsize, constrained_layout=True)
    return ax


def save(fig, path) -> None:
    """Write ``fig`` to ``path`` under the house style and release it.

    A figure under constrained layout (:func:`new_axes`) is written as laid out: the tight
    bounding box would lay it out and draw it once more only to trim a few pixels (D103). One
    with equal axes (a stick diagram) is still trimmed: its page has bands of white to lose.
    """
    constrained = fig.get_layout_engine() is not None and all(ax.get_aspect() == "auto" for ax in fig.axes)
    with matplotlib.rc_context({**RC, "savefig.bbox": None} if constrained else RC):
        fig.savefig(path)
    plt.close(fig)
