"""Analysis of a reference path's cyclic gait (Chevallereau et al. 2004 §IV-V).

Plots live in :mod:`bipedlab.analysis.plots` (matplotlib is imported only there).
"""

from .cyclic import CyclicAnalysis, ReactionBounds

__all__ = ["CyclicAnalysis", "ReactionBounds"]
