"""The planning stage of a grasp trial (:class:`sdlrun.tasks.grasp.trial.GraspTrial` mixes it in): one plan
from a configuration to another through a planning scene, timed, as the admittance loop's reference.

The straight joint segment when it is free (``planner.straight_line_first``), else RRT* (or the
configured planner), forked and seeded (the k-th plan of a trial with trial seed + k ·
``PLAN_SEED_STRIDE``), up to ``planner.attempts`` searches; with ``planner.singular_floor`` the
scene's states below the floor are invalid (:mod:`sdlrun.planning.singularity`); the path timed by
``planner.timing``; ``planner.compare`` runs the other planners on the same problem; with
``controller.virtual_wall`` the reference carries its wall (:mod:`sdlrun.planning.wall`). A plan
that fails ends the trial as ``plan_failed``.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from sdlrun.choices import Outcome
from sdlrun.control.reference import JointPathReference
from sdlrun.experiment.settings.planning import planner_settings
from sdlrun.planning.restarts import plan_isolated, plan_with_restarts
from sdlrun.planning.scene import CollisionScene
from sdlrun.planning.singularity import plan_floor
from sdlrun.planning.timing import parameterise, peak_jerk_rad_s3
from sdlrun.planning.wall import wall_along
from sdlrun.tasks.common import TrialFailed

__all__ = ["PLAN_SEED_STRIDE", "PlanStage"]

#: the k-th plan of a trial is seeded trial seed + k · PLAN_SEED_STRIDE (a prime: plans never share a seed)
PLAN_SEED_STRIDE = 7919


class PlanStage:
    """Planning for a trial that has ``exp``, ``seed``, ``arm``, ``settings`` (the control rate),
    ``lo``/``hi`` (joint limits), ``files.plans``, ``timing`` and ``walls``."""

    def plan(self, scene: CollisionScene, q_from: np.ndarray, q_to: np.ndarray) -> JointPathReference:
        floor = self.exp.planner.singular_floor
        if floor <= 0.0:
            return self._plan(scene, q_from, q_to)
        scene.guard = plan_floor(self.arm, floor, q_from, q_to)  # the plan keeps off singularities
        try:
            return self._plan(scene, q_from, q_to)
        finally:
            scene.guard = None

    def _plan(self, scene: CollisionScene, q_from: np.ndarray, q_to: np.ndarray) -> JointPathReference:
        t0 = time.perf_counter()
        seed = self.seed + PLAN_SEED_STRIDE * len(self.files.plans)
        res = plan_with_restarts(scene, q_from, q_to, lower=self.lo, upper=self.hi,
                                 settings=planner_settings(self.exp), seed=seed,
                                 attempts=self.exp.planner.attempts)
        self.timing["plan_wall_s"] = self.timing.get("plan_wall_s", 0.0) + time.perf_counter() - t0
        self._compare(scene, q_from, q_to, seed, len(self.files.plans))
        self.files.plans.append(res)
        if not res.solved:
            raise TrialFailed(Outcome.PLAN_FAILED, res.reason)
        p = self.exp.planner
        vmax = np.asarray(self.exp.robot.joint_velocity_limits_rad_s) * p.velocity_scale
        timed = parameterise(res.waypoints, vmax, np.full(6, p.acceleration_rad_s2), p.timing, scene,
                             p.recheck_resolution_rad)
        ref = JointPathReference(timed.trajectory, self.arm, self.settings.rate_hz)
        vw = self.exp.controller.virtual_wall
        if vw.enabled:
            t0 = time.perf_counter()
            ref.wall = wall_along(scene, self.arm, ref.q, rate_hz=self.settings.rate_hz, dt_s=vw.sample_s,
                                  range_m=vw.range_m, step_m=vw.step_m,
                                  stiffness_N_m=vw.stiffness_N_m, damping_Ns_m=vw.damping_Ns_m,
                                  singular_floor=vw.singular_floor)
            self.walls.append(ref.wall)
            self.timing["wall_build_s"] = self.timing.get("wall_build_s", 0.0) + time.perf_counter() - t0
        self.files.timings.append({"method": str(timed.method), "note": timed.note,
                                   "duration_s": timed.trajectory.duration_s,
                                   "jerk_rad_s3": peak_jerk_rad_s3(ref.qdd, ref.T)})
        return ref

    def _compare(self, scene: CollisionScene, q_from: np.ndarray, q_to: np.ndarray, seed: int, problem: int) -> None:
        """``planner.compare``: each listed planner on this problem (one search each, the same seed and
        budget, no straight line first), recorded in ``timing["compare"]`` (planner.log, planners.csv)."""
        base = replace(planner_settings(self.exp), straight_line_first=False)
        for alg in self.exp.planner.compare:
            r = plan_isolated(scene, q_from, q_to, self.lo, self.hi, replace(base, algorithm=alg), seed)
            self.timing.setdefault("compare", []).append({"problem": problem, **r.row()})

