"""Experiment schema: the :class:`Experiment` model, composed of one section model per module of
:mod:`sdlrun.experiment.sections` (mirroring :mod:`sdlrun.experiment.settings`), and the checks across
sections (the physics ones in :mod:`sdlrun.experiment.sections.physics`).

Units are in the field names (``_m``, ``_s``, ``_N``, ``_deg``, ``_rad``, ``_hz``).
All models are frozen and forbid unknown keys. Loading YAML (with line numbers in
errors and ``--set`` overrides) lives in :mod:`sdlrun.experiment.loader`.
"""

from __future__ import annotations

from pydantic import Field, field_validator, model_validator

import sdlrun.sim.engines as engines
from sdlrun.choices import (
    ForcePhase,
    Task,
)
from sdlrun.experiment.sections.base import LocatedError, _Model
from sdlrun.experiment.sections.control import ControllerConfig, SensorConfig
from sdlrun.experiment.sections.dynamics import ContactConfig, EffortConfig, ForcePulse, HoldConfig, MetricsConfig
from sdlrun.experiment.sections.physics import physics_checks
from sdlrun.experiment.sections.planning import GraspConfig, IKConfig, PlannerConfig
from sdlrun.experiment.sections.run import OutputConfig, SweepConfig, TrialsConfig
from sdlrun.experiment.sections.sim import CameraConfig, GripperConfig, ObjectConfig, RobotConfig, SimConfig
from sdlrun.experiment.sections.vision import MIN_FEATURE_IMAGE_PX, VisionConfig


class Experiment(_Model):
    """One sdlrun experiment. ``task: hold`` holds the start pose (admittance check against theory);
    ``task: grasp`` runs vision, IK, RRT*, admittance execution and the grasp."""

    name: str = Field(..., min_length=1, max_length=100, pattern=r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$",
                      description="run name (results/<name>/...): letters, digits, _ . -, not starting with a dot")
    seed: int = Field(0, ge=0, le=2**32 - 1, description="run seed; trial seeds derive from (seed, trial id)")
    task: Task = Field(Task.GRASP, description="hold: admittance check; grasp: full pipeline; contact: press a "
                     "compliant surface (contact stability)")
    trials: TrialsConfig = TrialsConfig()
    robot: RobotConfig = RobotConfig()
    gripper: GripperConfig = GripperConfig()
    object: ObjectConfig = ObjectConfig()
    camera: CameraConfig = CameraConfig()
    vision: VisionConfig = VisionConfig()
    planner: PlannerConfig = PlannerConfig()
    ik: IKConfig = IKConfig()
    grasp: GraspConfig = GraspConfig()
    controller: ControllerConfig = ControllerConfig()
    sensor: SensorConfig = SensorConfig()
    forces: list[ForcePulse] = []
    sim: SimConfig = SimConfig()
    hold: HoldConfig = HoldConfig()
    contact: ContactConfig = ContactConfig()
    metrics: MetricsConfig = MetricsConfig()
    effort: EffortConfig = EffortConfig()
    sweep: SweepConfig | None = None
    output: OutputConfig = OutputConfig()

    @field_validator("forces")
    @classmethod
    def _pulses_sorted(cls, v: list[ForcePulse]) -> list[ForcePulse]:
        """Absolute pulses by start time, then phase-relative ones by phase order and start time."""
        order = {ph: i for i, ph in enumerate(ForcePhase, start=1)}
        return sorted(v, key=lambda p: (order.get(p.phase, 0), p.start_s if not isinstance(p.start_s, tuple)
                                        else p.start_s[0]))

    @model_validator(mode="after")
    def _cross_checks(self) -> Experiment:
        for i, p in enumerate(self.forces):
            if p.phase is not None and p.phase.task != self.task:
                raise LocatedError(("forces", i, "phase"), f"phase {p.phase} belongs to task: {p.phase.task}, not "
                                   f"task: {self.task}")
            if p.phase is None and p.end_s > self.sim.max_duration_s + 1e-9:
                raise LocatedError(
                    ("forces", i, "duration_s"),
                    f"pulse ends at {p.end_s:g} s, after sim.max_duration_s = {self.sim.max_duration_s:g} s",
                )
        if self.sim.gui and not engines.entry(self.sim.engine).gui:
            raise LocatedError(("sim", "gui"), f"sim.engine: {self.sim.engine} has no viewer here (run without "
                               "sim.gui)")
        if self.task is Task.CONTACT and self.contact.duration_s > self.sim.max_duration_s + 1e-9:
            raise LocatedError(("contact", "press_s"), f"approach_s + press_s + retract_s = {self.contact.duration_s:g}"
                               f" s exceeds sim.max_duration_s = {self.sim.max_duration_s:g} s")
        if self.hold.move_start_s + self.hold.move_duration_s > self.sim.max_duration_s + 1e-9:
            raise LocatedError(("hold", "move_duration_s"), "the nominal move ends after sim.max_duration_s")
        for key in ("image_scale", "fallback_scale"):
            scale = getattr(self.vision, key)
            if scale is not None and min(self.camera.width, self.camera.height) * scale < MIN_FEATURE_IMAGE_PX:
                raise LocatedError(("vision", key), f"{scale:g} of the {self.camera.width}x{self.camera.height} image "
                                   f"is under {MIN_FEATURE_IMAGE_PX} px on its short side")
        physics_checks(self)
        return self

    @property
    def physics_substeps(self) -> int:
        return int(round(1.0 / (self.sim.dt_s * self.controller.rate_hz)))
