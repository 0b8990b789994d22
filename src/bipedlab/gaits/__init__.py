"""Reference signals and paths for the controllers."""

from .reference import PiecewisePolynomial, StepReference, hold

__all__ = ["PiecewisePolynomial", "StepReference", "hold"]
