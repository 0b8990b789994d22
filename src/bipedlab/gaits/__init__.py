"""Reference signals and paths for the controllers, and the plan a gait gives a walk."""

from .plan import GaitPlan
from .posture import PostureGait, posture_gait
from .reference import PiecewisePolynomial, StepReference, hold
from .stair_homotopy import continue_design, design_stairs, register_stair_designs
from .tzafestas import stair_gait, stair_posture, touchdown_posture, walking_gait

__all__ = [
    "GaitPlan",
    "PiecewisePolynomial",
    "StepReference",
    "hold",
    "PostureGait",
    "posture_gait",
    "walking_gait",
    "stair_gait",
    "touchdown_posture",
    "stair_posture",
    "continue_design",
    "design_stairs",
    "register_stair_designs",
]
