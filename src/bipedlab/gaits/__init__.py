"""Reference signals and paths for the controllers."""

from .posture import PostureGait, posture_gait
from .reference import PiecewisePolynomial, StepReference, hold

__all__ = ["PiecewisePolynomial", "StepReference", "hold", "PostureGait", "posture_gait"]
