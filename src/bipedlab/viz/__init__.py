"""Figures: time plots and stick diagrams of a :class:`~bipedlab.sim.Result`.

matplotlib is imported here, never by ``import bipedlab``.
"""

from __future__ import annotations

from .plots import plot_angles, plot_errors, plot_torques
from .stick import plot_stick, stick_points

_KINDS = {
    "angles": plot_angles,
    "errors": plot_errors,
    "torques": plot_torques,
    "stick": plot_stick,
}

__all__ = ["plot", "plot_angles", "plot_errors", "plot_torques", "plot_stick", "stick_points"]


def plot(result, kind: str = "angles", **kwargs):
    """Draw ``kind`` (one of angles, errors, torques, stick); returns the matplotlib Axes."""
    try:
        fn = _KINDS[kind]
    except KeyError:
        raise ValueError(f"unknown plot kind {kind!r}; known: {', '.join(_KINDS)}") from None
    return fn(result, **kwargs)
