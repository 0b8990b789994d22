"""Importing this module registers every study."""

from . import yang  # noqa: F401
