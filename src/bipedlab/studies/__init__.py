"""Reproductions of the papers' studies, registered by name (``bipedlab study --list``)."""

from .base import Row, Study, StudyResult, get, names, register, run

__all__ = ["Row", "Study", "StudyResult", "get", "names", "register", "run"]
