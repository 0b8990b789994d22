"""Figures: time plots, stick diagrams and animations of a :class:`~bipedlab.sim.Result`.

matplotlib is imported here, never by ``import bipedlab``.
"""

from __future__ import annotations

from .animate import animate, frame_indices
from .plots import com_positions, output_labels, plot_angles, plot_com, plot_errors, plot_torques
from .stick import plot_stick, stick_parts, stick_points

_KINDS = {
    "angles": plot_angles,
    "errors": plot_errors,
    "torques": plot_torques,
    "stick": plot_stick,
    "com": plot_com,
}

__all__ = [
    "plot",
    "animate",
    "frame_indices",
    "com_positions",
    "output_labels",
    "plot_angles",
    "plot_errors",
    "plot_torques",
    "plot_com",
    "plot_stick",
    "stick_parts",
    "stick_points",
]


def plot(result, kind: str = "angles", **kwargs):
    """Draw ``kind`` (one of angles, errors, torques, stick, com); returns the matplotlib Axes
    (a pair for com)."""
    try:
        fn = _KINDS[kind]
    except KeyError:
        raise ValueError(f"unknown plot kind {kind!r}; known: {', '.join(_KINDS)}") from None
    from ..sim import Result

    if not isinstance(result, Result):  # else an AttributeError from inside the drawing
        raise ValueError(f"plot draws a Result (bipedlab.simulate's, Scenario.run's), "
                         f"got {type(result).__name__}")
    return fn(result, **kwargs)
