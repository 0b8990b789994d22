"""The dynamics engine: every equation derived from a model description.

See :mod:`bipedlab.dynamics.layout` for the derivation, :mod:`.kernels` for the compiled
code and :mod:`.engine` for the validated Python entry points.
"""

from .engine import Engine, ImpactResult, friction_margin

__all__ = ["Engine", "ImpactResult", "friction_margin"]
