"""Step planning: each step of a walk designed from the model, the post-impact state and the
terrain ahead (Tzafestas et al. 1996 §4.3; Chevallereau et al. 2004 §V.C). See
:mod:`bipedlab.planning.planner` and docs/planner.md."""

from .planner import Design, Foothold, Margins, PlanRefused, StepPlanner, planner_for
from .terrain_walk import TerrainWalkPlan, plan_terrain_walk
from .walk import WalkPlan, plan_walk

__all__ = [
    "StepPlanner", "PlanRefused", "Margins", "Foothold", "Design", "planner_for", "plan_walk", "WalkPlan",
    "plan_terrain_walk", "TerrainWalkPlan",
]
