"""bipedlab: simulation and control of planar biped walking robots.

The public API is curated here; importing bipedlab does not import matplotlib.

>>> import bipedlab
>>> bipedlab.models.get("rabbit").total_mass
40.0
"""

from __future__ import annotations

from . import models
from ._version import __version__

__all__ = ["__version__", "models"]
