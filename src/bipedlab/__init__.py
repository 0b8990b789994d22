"""bipedlab: simulation and control of planar biped walking robots.

The public API is curated here: what a user needs to build a model, simulate it under a
controller, describe a walk as data and run it, and read the result. Everything else lives in
the subpackages (:mod:`bipedlab.gaits`, :mod:`bipedlab.paths`, :mod:`bipedlab.analysis`,
:mod:`bipedlab.studies`, :mod:`bipedlab.sweep`, :mod:`bipedlab.viz`); names that start with an
underscore, and modules whose names do, are internal and may change without notice. Importing
bipedlab does not import matplotlib.

>>> import bipedlab
>>> bipedlab.models.get("rabbit").total_mass
40.0
"""

from __future__ import annotations

from . import _jit, _numba_cache  # noqa: F401  (_jit: numba's decorators, applied when numba is imported)

_numba_cache.ensure_fresh()

from . import control, gaits, models, terrain  # noqa: E402
from ._version import __version__  # noqa: E402
from .scenario import Scenario  # noqa: E402
from .sim import InitialState, Result, Status, TimedExchange, simulate  # noqa: E402
from .sim.batch import simulate_batch  # noqa: E402
from .terrain import AbstractTerrain, Flat, HeightFunction, Slope, Staircase, Stairs  # noqa: E402
from .walk import walk  # noqa: E402  (the function; the module stays importable as bipedlab.walk)

__all__ = [
    "__version__",
    "models",
    "control",
    "gaits",
    "terrain",
    "simulate",
    "simulate_batch",
    "Scenario",
    "walk",
    "Result",
    "Status",
    "InitialState",
    "TimedExchange",
    "AbstractTerrain",
    "Flat",
    "Stairs",
    "Staircase",
    "Slope",
    "HeightFunction",
]
