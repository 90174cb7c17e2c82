"""Settings of IK and the planner (``sdlrun.planning``)."""

from __future__ import annotations

from sdlrun.experiment.schema import Experiment
from sdlrun.planning.ik import IKSettings
from sdlrun.planning.rrt import PlannerSettings

__all__ = ["ik_settings", "planner_settings"]


def ik_settings(exp: Experiment) -> IKSettings:
    k = exp.ik
    return IKSettings(damping=k.damping, tolerance_m=k.tolerance_m, tolerance_rad=k.tolerance_rad,
                      max_iterations=k.max_iterations, restarts=k.restarts, max_step_rad=k.max_step_rad)


def planner_settings(exp: Experiment) -> PlannerSettings:
    p = exp.planner
    return PlannerSettings(algorithm=p.algorithm, time_limit_s=p.time_limit_s, range_rad=p.range_rad,
                           goal_bias=p.goal_bias, check_resolution_rad=p.check_resolution_rad, simplify=p.simplify,
                           max_iterations=p.max_iterations, refine_iterations=p.refine_iterations,
                           joint_window_rad=p.joint_window_rad, recheck_resolution_rad=p.recheck_resolution_rad,
                           straight_line_first=p.straight_line_first)
