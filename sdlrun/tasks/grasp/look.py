"""Looking for the book: render, detect, check the detection is plausible, and look again from the
next viewpoint when it is not.

A look renders the eye-in-hand RGB-D frame and runs the detector; a detection is *implausible*
when the book it implies is not upright (its cover normal further than ``vision.max_tilt_deg`` from
horizontal) or stands outside the placement region by more than ``vision.plausible_margin_m``.
After a failed or implausible look the camera moves to the next of ``vision.retry_viewpoints``:
IK for tool0, a plan (straight line first, RRT* otherwise) through what the robot knows before it
has found the book — the static world, the known distractors and a keep-out box over the placement
region — executed under admittance (phase ``look``), then held still for LOOK_SETTLE_S.
The trial ends as ``no_detection`` when every viewpoint has failed, with every look's reason.
A look reads its trial only through :class:`LookContext` and returns what it measured (a
:class:`~sdlrun.tasks.grasp.record.LookRecord`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from sdlrun.control.log import Phase
from sdlrun.control.loop import ExecutionResult
from sdlrun.control.reference import JointPathReference
from sdlrun.core.geometry.frames import geodesic_angle_rad, inverse, transform
from sdlrun.core.geometry.grasp import book_from_cover
from sdlrun.core.motion.trajectory import HoldPose
from sdlrun.experiment.schema import Experiment
from sdlrun.experiment.settings.sim import camera_spec
from sdlrun.metrics import METRIC
from sdlrun.planning.scene import CollisionScene
from sdlrun.robot.model import ArmModel
from sdlrun.sim.cover import T_W_cover
from sdlrun.sim.engines import open_collision_scene
from sdlrun.sim.protocol import WorldLike
from sdlrun.sim.spec import Frame
from sdlrun.tasks.common import TrialFailed
from sdlrun.tasks.grasp import setup as gs
from sdlrun.tasks.grasp.record import LookRecord
from sdlrun.vision.pipeline import Detector

__all__ = ["LOOK_SETTLE_S", "LookContext", "Observation", "implausible", "observe"]

#: the camera is held still this long after a move before the next look (s)
LOOK_SETTLE_S = 0.3


@dataclass(frozen=True)
class Observation:
    """The look that found the book: its detected pose, the frame and the camera pose (base frame)."""

    T_B_book: np.ndarray
    T_B_cover: np.ndarray
    frame: Frame
    T_B_cam: np.ndarray
    looks: int


def implausible(T_B_book: np.ndarray, exp) -> str | None:
    """Why a detected book pose cannot be the book standing in its holder (None: plausible)."""
    x_book = T_B_book[:3, 0]  # the cover normal's line
    tilt = math.degrees(math.asin(min(1.0, abs(float(x_book[2])))))
    if tilt > exp.vision.max_tilt_deg:
        return f"implausible detection: cover normal {tilt:.0f} deg off horizontal (max {exp.vision.max_tilt_deg:g})"
    o, t, m = exp.object, exp.trials, exp.vision.plausible_margin_m
    off = np.abs(T_B_book[:2, 3] - np.asarray(o.position_m[:2])) - np.asarray(t.object_position_range_m[:2])
    if np.any(off > m + 0.05):  # + the book's half footprint
        return f"implausible detection: book {100 * float(off.max()):.0f} cm outside the placement region"
    return None


class LookContext(Protocol):
    """What a look needs of its trial: the experiment and world, the arm and the trial's random
    stream, the cover detector, and the trial's motion stages (each raises
    :class:`~sdlrun.tasks.common.TrialFailed` with its outcome)."""

    exp: Experiment
    world: WorldLike
    arm: ArmModel
    rng: np.random.Generator
    detector: Detector

    @property
    def t_s(self) -> float: ...  # the execution clock (s)

    def joints(self) -> np.ndarray: ...

    def solve_ik(self, T: np.ndarray, q_near: np.ndarray, frame: str, what: str, collision_free=None
                 ) -> np.ndarray: ...

    def plan(self, scene: CollisionScene, q_from: np.ndarray, q_to: np.ndarray) -> JointPathReference: ...

    def execute(self, reference, duration_s: float, phase: Phase) -> ExecutionResult: ...


def _look(ctx: LookContext, scene, record: LookRecord) -> tuple[object, Frame, np.ndarray]:
    exp, w = ctx.exp, ctx.world
    p, R = ctx.arm.fk(ctx.joints(), "tool0")
    T_B_cam = gs.T_base_cam(exp, transform(R, p), w)
    t0 = time.perf_counter()
    frame = w.render(camera_spec(exp), w.T_W_B @ T_B_cam, ctx.rng, scene.light)
    record.render_s += time.perf_counter() - t0
    det = ctx.detector(frame.rgb, frame.depth_m, frame.K, T_B_cam)
    record.frames.append((record.looks, ctx.t_s, frame, T_B_cam))
    record.detection_latency_ms = det.timings_ms.get("total", float("nan"))
    return det, frame, T_B_cam


def _move_camera(ctx: LookContext, scene, eye_m, target_m) -> str | None:
    """Take the camera to a viewpoint; a reason when it cannot go there (the next one is tried)."""
    exp, w = ctx.exp, ctx.world
    boxes = gs.known_boxes(w, scene.distractors, scene.fixtures) + [gs.placement_region(exp, w, 0.03)]
    with open_collision_scene(w.spec.engine, urdf=w.urdf, boxes=boxes, margin_m=exp.planner.collision_margin_m,
                              finger_opening_m=exp.gripper.stroke_m) as ps:
        try:
            q_goal = ctx.solve_ik(gs.observation_tool0(exp, eye_m, target_m), ctx.joints(), "tool0", "viewpoint",
                                  collision_free=ps.valid)
        except TrialFailed as e:
            return f"viewpoint out of reach ({e.reason})"
        try:
            ref = ctx.plan(ps, ctx.joints(), q_goal)
        except TrialFailed as e:
            return f"no path to the viewpoint ({e.reason})"
    ctx.execute(ref, ref.duration_s, Phase.LOOK)
    p, R = ctx.arm.fk(q_goal)
    ctx.execute(HoldPose(p, R), LOOK_SETTLE_S, Phase.LOOK)
    return None


def observe(ctx: LookContext, scene) -> tuple[Observation | None, LookRecord, str]:
    """Look (and look again) until a plausible detection: (the observation or None when every
    viewpoint failed, what the looks measured — ``looks``, the last look's detection record and the
    pose errors against the simulator's truth —, every failed look's reason joined)."""
    exp, w = ctx.exp, ctx.world
    truth = inverse(w.T_W_B) @ T_W_cover(w.T_W_B @ scene.T_B_book0, exp.object.size_m)
    record, reasons = LookRecord(), list(scene.skipped_views)
    for k, (eye, target) in enumerate(gs.viewpoints(exp)):
        if k < scene.first_view:  # out of reach from the start (GraspTrial.setup): reasons above
            continue
        record.looks = k + 1
        if k > scene.first_view:
            why = _move_camera(ctx, scene, eye, target)
            if why:
                reasons.append(f"look {k + 1}: {why}")
                continue
        det, frame, T_B_cam = _look(ctx, scene, record)
        record.vision = {"found": det.found, METRIC.reason.name: det.reason, METRIC.inliers.name: det.inliers,
                         "look": k + 1, "T_base_cam": T_B_cam.tolist(), "T_base_cover_true": truth.tolist(),
                         "timings_ms": det.timings_ms, "failed_looks": list(reasons)}
        record.inliers = det.inliers
        if not det.found:
            reasons.append(f"look {k + 1}: {det.reason}")
            continue
        T_B_book = book_from_cover(det.T_base_obj, exp.object.size_m)
        why = implausible(T_B_book, exp)
        if why:
            reasons.append(f"look {k + 1}: {why}")
            continue
        record.vision.update(T_base_cover=det.T_base_obj.tolist(), euler_zyx_rad=det.euler_zyx_rad.tolist(),
                             euler_eq6_rad=det.euler_eq6_rad.tolist(), quaternion_wxyz=det.quaternion_wxyz.tolist())
        record.pose_error_cm = 100 * float(np.linalg.norm(det.T_base_obj[:3, 3] - truth[:3, 3]))
        record.rot_error_deg = float(np.degrees(geodesic_angle_rad(det.T_base_obj[:3, :3], truth[:3, :3])))
        return Observation(T_B_book, det.T_base_obj, frame, T_B_cam, k + 1), record, ""
    return None, record, "; ".join(reasons)
