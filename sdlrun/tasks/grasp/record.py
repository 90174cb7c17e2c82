"""The typed values of one grasp trial: what the stages hand on (:class:`GraspScene` from the setup,
:class:`GraspJudgement` from the grasp), the record of what each stage measured, as fields the
stages fill in turn (look → targets → transit → grasp), and the trial's files' raw material (logs,
plans, vision record, scene boxes). Each record field is a metric of
:mod:`sdlrun.metrics.definitions` under the same name.

A field left ``None`` was never reached (the trial ended before that stage): :meth:`GraspRecord.row`
leaves it out, so ``metrics.csv`` holds it empty, and its order is the order of ``metrics.csv``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING

import numpy as np

from sdlrun.sim.distractors import PlacedDistractor

if TYPE_CHECKING:
    from sdlrun.control.log import ControlLog
    from sdlrun.planning.rrt import PlanResult

__all__ = ["GraspFiles", "GraspJudgement", "GraspRecord", "GraspScene", "LookRecord"]


@dataclass
class LookRecord:
    """What the look stage measured (:func:`sdlrun.tasks.grasp.look.observe`), found or not."""

    looks: int = 0
    inliers: int | None = None
    pose_error_cm: float = float("nan")
    rot_error_deg: float = float("nan")
    vision: dict = field(default_factory=dict)  # vision.json: the last look's detection and the truth
    render_s: float = 0.0  # wall clock
    detection_latency_ms: float | None = None  # wall clock, the last look's
    #: every look's frame: (look number, execution clock t (s), the rendered Frame, T_base_cam, T_base_cover_true)
    frames: list = field(default_factory=list)


@dataclass
class GraspRecord:
    """The metrics row of a grasp trial, filled stage by stage (fields in ``metrics.csv`` order)."""

    grasp_success: bool | None = None
    pose_error_cm: float = float("nan")
    rot_error_deg: float = float("nan")
    pulse_draws: dict = field(default_factory=dict)  # force<i>_magnitude_N, ... (randomised pulses)
    distractors: int | None = None
    looks: int | None = None
    inliers: int | None = None
    top_edge_offset_mm: float | None = None
    grasp_refinement_mm: float | None = None
    grasp_candidates: int | None = None
    grasp_ik_margin_rad: float | None = None
    replans: int | None = None
    transit_duration_s: float | None = None
    recovered_deviation_cm: float | None = None
    virtual_wall_s: float | None = None
    finger_axis_error_deg: float | None = None
    grasp_height_error_mm: float | None = None
    approach_interruptions: int | None = None
    contact_above_grasp_mm: float | None = None
    book_lift_cm: float | None = None
    finger_contacts_left: int | None = None
    finger_contacts_right: int | None = None
    force_warnings: list[str] = field(default_factory=list)

    def take_look(self, look: LookRecord) -> None:
        """The look stage's metrics (the wall-clock ones stay with the trial's timing)."""
        self.looks, self.inliers = look.looks, look.inliers
        self.pose_error_cm, self.rot_error_deg = look.pose_error_cm, look.rot_error_deg

    def row(self) -> dict:
        """{metric: value} in metrics.csv order; fields never reached (None) left out."""
        out: dict = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "pulse_draws":
                out.update(v)
            elif v is not None:
                out[f.name] = v
        return out


@dataclass
class GraspFiles:
    """The raw material of a trial's files: every executed segment's log (one clock), every plan,
    the vision record (vision.json) and the true boxes (scene.json)."""

    logs: list[ControlLog] = field(default_factory=list)
    plans: list[PlanResult] = field(default_factory=list)
    vision: dict = field(default_factory=dict)
    scene: list[dict] = field(default_factory=list)
    camera: list = field(default_factory=list)  #: :attr:`LookRecord.frames`
    timings: list[dict] = field(default_factory=list)  #: per plan: method, note, duration_s, jerk_rad_s3


@dataclass(frozen=True)
class GraspScene:
    """What :meth:`GraspTrial.setup` built: the book's body and its true pose (judging only), the
    distractors and the trial's light."""

    book: object  # sdlrun.sim.grasp_scene.BookScene (the engine's handles)
    T_B_book0: np.ndarray  # (4, 4) the simulator's book pose after settling, base frame
    distractors: tuple[PlacedDistractor, ...]
    light: object  # sdlrun.sim.spec.Light or None
    fixtures: tuple = ()  # planning.scene.Box: the shelf's walls and board (the lab's map), base frame
    first_view: int = 0  # the viewpoint the arm starts at (the first whose pose clears the map)
    skipped_views: tuple = ()  # why each earlier viewpoint was not taken


@dataclass(frozen=True)
class GraspJudgement:
    """The end of a grasp, from the physics: the book's rise (m) and each finger's contact points with
    it; a success when it rose at least ``required_lift_m`` and both fingers touch it."""

    lift_m: float
    contacts_left: int
    contacts_right: int
    required_lift_m: float

    @property
    def success(self) -> bool:
        return self.lift_m >= self.required_lift_m and bool(self.contacts_left and self.contacts_right)

    @property
    def reason(self) -> str:
        return (f"book lifted {self.lift_m * 100:.1f} cm (need {self.required_lift_m * 100:g}), finger contacts "
                f"{self.contacts_left}/{self.contacts_right}")
