"""bipedlab: simulation and control of planar biped walking robots.

The public API is curated here; importing bipedlab does not import matplotlib.

>>> import bipedlab
>>> bipedlab.models.get("rabbit").total_mass
40.0
"""

from __future__ import annotations

from . import control, gaits, models, terrain
from ._version import __version__
from .sim import InitialState, Result, Status, TimedExchange, simulate
from .terrain import Flat, HeightFunction, Stairs

__all__ = [
    "__version__",
    "models",
    "control",
    "gaits",
    "terrain",
    "simulate",
    "Result",
    "Status",
    "InitialState",
    "TimedExchange",
    "Flat",
    "Stairs",
    "HeightFunction",
]
