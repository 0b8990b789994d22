"""Importing this module registers every study of the catalogue."""

from . import tzafestas_smc  # noqa: F401
from . import tzafestas_montecarlo  # noqa: F401
from . import yang  # noqa: F401
from . import chevallereau  # noqa: F401
