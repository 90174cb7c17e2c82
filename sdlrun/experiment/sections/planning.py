"""The planning sections (mirrors :mod:`sdlrun.experiment.settings.planning`): ``planner``,
``grasp`` and ``ik``.
"""

from __future__ import annotations

from pydantic import Field, field_validator

from sdlrun.choices import (
    PlannerAlgorithm,
    TimingMethod,
)
from sdlrun.experiment.sections.base import NonNegFloat, PosFloat, _Model


class PlannerConfig(_Model):
    """OMPL planner in the UR5e joint space (URDF limits), observation pose → pre-grasp."""

    algorithm: PlannerAlgorithm = Field(PlannerAlgorithm.RRT_STAR, description="rrt_star (the paper's), rrt_connect, "
                                        "bit_star or informed_rrt_star (OMPL)")
    max_iterations: int = Field(
        5000, ge=1, le=10_000_000, description="planner iterations to find a solution (deterministic budget)")
    refine_iterations: int = Field(
        0, ge=0, le=10_000_000, description="rrt_star: iterations spent improving the first solution (0: "
                                   "measured without effect on these scenes, benchmarks/bench_plan.py)")
    time_limit_s: PosFloat = Field(5.0, le=3600.0, description="wall-clock cap on one plan")
    range_rad: PosFloat = Field(1.0, description="maximum extension of one tree step (rad, joint space)")
    goal_bias: float = Field(0.2, ge=0.0, le=1.0, description="probability of sampling the goal")
    check_resolution_rad: PosFloat = Field(0.01, description="motion-check step (L2, rad)")
    recheck_resolution_rad: PosFloat = Field(0.005, description="final re-check of a returned path against the "
                                             "true-size obstacles (max-norm step, rad)")
    joint_window_rad: PosFloat = Field(1.0, description="bounds: start/goal box widened by this, within the URDF "
                                       "limits")
    collision_margin_m: NonNegFloat = Field(0.01, description="robot-obstacle clearance required by the planner")
    singular_floor: NonNegFloat = Field(0.0, le=1.0, description="states whose TCP Jacobian has its smallest "
                                        "singular value below this are invalid, as if in collision (capped by the "
                                        "plan's start and goal; sdlrun/planning/singularity.py; 0: off)")
    simplify: bool = Field(True, description="shorten the path (OMPL simplifyMax) before time parameterisation")
    straight_line_first: bool = Field(True, description="try the straight joint-space segment (checked like a "
                                      "planner motion, then re-checked) before any search; RRT* runs only when "
                                      "it is blocked")
    velocity_scale: float = Field(0.25, gt=0.0, le=1.0, description="of robot.joint_velocity_limits_rad_s")
    acceleration_rad_s2: PosFloat = Field(1.5, description="joint acceleration limit of the time parameterisation")
    timing: TimingMethod = Field(TimingMethod.TOPPRA, description="toppra: time-optimal along a spline through the "
                                 "waypoints (re-checked; the trapezoid when it collides); trapezoid: per segment, at "
                                 "rest at every waypoint (sdlrun/planning/timing.py)")
    max_replans: int = Field(2, ge=0, le=100, description="controller.on_release: replan")
    attempts: int = Field(2, ge=1, le=10, description="fresh seeded searches when one fails; time_limit_s is shared")
    compare: list[PlannerAlgorithm] = Field([], max_length=8, description="also run each of these OMPL planners on "
                                            "every planning problem of a trial (same scene, start, goal, seed, "
                                            "budget; no straight line first): planner.log and planners.csv hold "
                                            "them all, the configured planner is executed")

    @field_validator("compare")
    @classmethod
    def _unique(cls, v):
        seen = [a for i, a in enumerate(v) if a in v[:i]]
        if seen:
            raise ValueError(f"{seen[0]} is listed twice")
        return v


class GraspConfig(_Model):
    """``task: grasp``: vertical top grasp across the book's thickness (see docs/grasp.md)."""

    pregrasp_offset_m: PosFloat = Field(0.08, description="pre-grasp TCP above the grasp, along the cover's up axis")
    depth_m: PosFloat = Field(0.02, description="grasp TCP below the detected top edge")
    approach_speed_m_s: PosFloat = Field(0.05, description="descent speed from the pre-grasp (m/s)")
    close_s: PosFloat = Field(0.6, description="time given to close the fingers (s)")
    lift_m: PosFloat = Field(0.10, description="lift height after the close (m)")
    lift_s: PosFloat = Field(1.5, description="duration of the lift (s)")
    hold_s: PosFloat = Field(1.0, description="the lifted book is held this long before the judgement (s)")
    success_lift_m: PosFloat = Field(0.05, description="grasp_success: book raised at least this much")
    recovery_tolerance_m: PosFloat = Field(0.005, description="approach starts when |x - x_d| is below this")
    recovery_timeout_s: PosFloat = Field(
        8.0, le=600.0, description="recover phase: give up (grasp_failed) after this (s)")
    release_threshold_N: PosFloat = Field(1.0, description="|F_meas| below this for release_hold_s: released")
    push_threshold_N: PosFloat = Field(3.0, description="|F_meas| above this: a push has started")
    release_hold_s: PosFloat = Field(0.2, description="the release/recovery condition must hold this long (s)")
    contact_stop_N: PosFloat = Field(150.0, description="protective-stop force during the descent, close, lift and "
                                     "hold, where contact is expected (controller.protective_stop_N elsewhere)")
    contact_force_N: PosFloat = Field(6.0, description="descent: a force this large against the motion, within "
                                      "contact_window_m of the grasp, is contact: the descent stops and the grasp "
                                      "closes there")
    contact_window_m: PosFloat = Field(0.03, description="contact further than this above the grasp is an "
                                       "unexpected collision (protective_stop)")
    refine_from_depth: bool = Field(True, description="correct the grasp height from the cover's top edge found in "
                                    "the depth image (docs/grasp.md)")
    monitor_filter_hz: PosFloat = Field(5.0, description="push/release/recovery decisions use the measured force "
                                        "low-passed once more at this cutoff (sensor noise is no push)")


class IKConfig(_Model):
    """Damped-least-squares IK (several seeds, nearest solution)."""

    damping: PosFloat = Field(0.05, description="DLS damping lambda")
    tolerance_m: PosFloat = Field(1e-4, description="position tolerance of a solution (m)")
    tolerance_rad: PosFloat = Field(1e-3, description="orientation tolerance of a solution (rad)")
    max_iterations: int = Field(200, ge=1, le=100_000, description="DLS iterations per seed")
    restarts: int = Field(
        8, ge=0, le=1000, description="DLS seeds after the current configuration (uniform within the limits)")
    max_step_rad: PosFloat = Field(0.5, description="an iteration's step is shortened to this norm (rad)")


