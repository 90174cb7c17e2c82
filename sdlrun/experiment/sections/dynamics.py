"""The interaction's sections (mirrors :mod:`sdlrun.experiment.settings.dynamics`): the force
pulses (``forces``), ``hold``, ``contact``, ``metrics`` and the human-effort study (``effort``).
"""

from __future__ import annotations

from pydantic import Field, field_validator, model_validator

from sdlrun.choices import (
    ContactSurface,
    EffortBaseline,
    ForcePhase,
    PulseShape,
)
from sdlrun.experiment.sections.base import (
    AXIS_PATTERN,
    RANDOM_HORIZONTAL,
    LocatedError,
    NonNegFloat,
    NonNegRange,
    PosFloat,
    PosRange,
    Vec3,
    _Model,
    _schema_strings,
    unit_direction,
)


class ForcePulse(_Model):
    """A force applied to the tool: direction (unit vector or axis string such as '-y')."""

    direction: str | Vec3 = Field(..., description="axis string ('-y'), unit vector, or 'random_horizontal' (drawn "
                                  "per trial)",
                                  json_schema_extra=_schema_strings(r"^\s*([+-]?[xyzXYZ]|random_horizontal)\s*$"))
    magnitude_N: PosRange = Field(..., description="N, or [low, high] drawn per trial")
    start_s: NonNegRange = Field(..., description="s, or [low, high] drawn per trial")
    duration_s: PosFloat = Field(..., description="pulse length (s)")
    shape: PulseShape = Field(PulseShape.RAMP, description="step, ramp (rise and fall over ramp_s) or half_sine")
    ramp_s: NonNegFloat = Field(0.05, description="rise and fall time of a ramp pulse")
    phase: ForcePhase | None = Field(None, description="task: grasp: start_s counts from this phase's first start "
                                     "(null: from the execution start)")

    @field_validator("direction")
    @classmethod
    def _unit(cls, v: str | Vec3) -> str | Vec3:
        if isinstance(v, str) and v.strip().lower() == RANDOM_HORIZONTAL:
            return RANDOM_HORIZONTAL
        return unit_direction(v)

    @model_validator(mode="after")
    def _ramp_fits(self) -> ForcePulse:
        if self.shape is PulseShape.RAMP and 2 * self.ramp_s > self.duration_s:
            raise ValueError(f"ramp_s ({self.ramp_s}) twice must fit in duration_s ({self.duration_s})")
        for name in ("magnitude_N", "start_s"):
            v = getattr(self, name)
            if isinstance(v, tuple) and v[0] > v[1]:
                raise LocatedError((name,), f"low {v[0]} exceeds high {v[1]}")
        return self

    @property
    def randomised(self) -> bool:
        """Drawn per trial (a range or a random direction)."""
        return self.direction == RANDOM_HORIZONTAL or isinstance(self.magnitude_N, tuple) or \
            isinstance(self.start_s, tuple)

    @property
    def end_s(self) -> float:
        """The latest end (with the latest start of a range)."""
        start = self.start_s[1] if isinstance(self.start_s, tuple) else self.start_s
        return start + self.duration_s


class HoldConfig(_Model):
    """``task: hold``: the nominal pose is the start pose, optionally moved along a straight line."""

    move_m: Vec3 = Field((0.0, 0.0, 0.0), description="nominal displacement, base frame (min-jerk)")
    move_start_s: NonNegFloat = Field(0.0, description="start of the optional straight nominal move (s)")
    move_duration_s: PosFloat = Field(1.0, description="its duration (min-jerk; s)")


class ContactConfig(_Model):
    """``task: contact``: from the start pose the tool's ball probe moves (min-jerk, admittance live)
    to a reference ``depth_m`` beyond a compliant surface ``gap_m`` away, presses there, and moves
    back. The surface is a PyBullet soft contact (docs/contact.md)."""

    surface: ContactSurface = Field(ContactSurface.TABLE, description="table: a pad under the tool (normal +z); "
                                    "wall: a wall ahead of it (normal -x)")
    stiffness_N_m: PosFloat = Field(5000.0, le=1.0e8, description="environment stiffness K_e (N/m)")
    damping_Ns_m: NonNegFloat = Field(10.0, le=1.0e6, description="environment damping D_e (N s/m)")
    friction: NonNegFloat = Field(0.5, le=10.0, description="lateral friction coefficient of the surface")
    gap_m: PosFloat = Field(0.04, le=0.3, description="the surface's distance from the probe at the start pose (m)")
    depth_m: PosFloat = Field(0.05, le=0.3, description="the reference lies this far beyond the surface (m)")
    probe_radius_m: PosFloat = Field(0.02, le=0.024, description="the ball probe at the TCP, between the open "
                                     "fingers: the only geometry that touches the surface (m)")
    approach_s: PosFloat = Field(1.5, le=60.0, description="the move to the reference (min-jerk; s)")
    press_s: PosFloat = Field(3.0, le=600.0, description="holding the reference in contact (s)")
    retract_s: PosFloat = Field(1.0, le=60.0, description="the move back to the start (min-jerk; s)")
    steady_window_s: PosFloat = Field(0.5, le=60.0, description="contact_force_N: the mean normal force over "
                                      "this last stretch of the press before its first push (s)")
    stop_N: PosFloat = Field(250.0, description="protective stop during the contact phases (N; the free-motion "
                             "limit controller.protective_stop_N would stop every stiff impact)")

    @model_validator(mode="after")
    def _window_fits(self) -> ContactConfig:
        if self.steady_window_s > self.press_s:
            raise LocatedError(("steady_window_s",), f"steady_window_s ({self.steady_window_s:g} s) must fit in "
                               f"press_s ({self.press_s:g} s)")
        return self

    @property
    def duration_s(self) -> float:
        return self.approach_s + self.press_s + self.retract_s


class MetricsConfig(_Model):
    """Windows and thresholds of the Table II metrics (definitions: docs/metrics.md)."""

    savgol_window_s: PosFloat = Field(0.05, le=10.0, description="Savitzky-Golay differentiator window")
    savgol_polyorder: int = Field(3, ge=3, le=7, description=">= 3 so that jerk is defined")
    recovery_band: float = Field(0.05, gt=0.0, lt=1.0, description="recovery: |x - x_d| within this share of its peak")
    settling_band: float = Field(0.02, gt=0.0, lt=1.0, description="settling: the same with this share")
    band_floor_m: NonNegFloat = Field(0.002, description="absolute floor of both bands")
    force_threshold_N: PosFloat = Field(0.5, description="pulse onset and release: applied force above this")
    noise_band_sigmas: NonNegFloat = Field(
        3.0, le=100.0, description="settling band at least this many σ of the filtered deviation at rest (before "
        "the push and over the final stretch: sensor noise and drift)")
    final_window_s: PosFloat = Field(
        2.0, le=60.0, description="settling's final value: the median deviation over this last stretch of the "
        "interaction window (s; at most the last third after the release), whose spread joins the rest's")



class HandModel(_Model):
    """One operator hand of the effort sweep: a spring-damper gripping the tool."""

    stiffness_N_m: PosFloat = Field(description="hand stiffness (N/m)")
    damping_Ns_m: NonNegFloat = Field(description="hand damping (N s/m)")


class PaperGains(_Model):
    """The paper's stated gains (its Simulation Study; data/paper_reference.yaml ``gains``): the
    effort study's ``paper_gains`` baseline."""

    M_d: PosFloat = Field(5.0, description="kg")
    B_d: PosFloat = Field(50.0, description="N s/m")
    K_d: NonNegFloat = Field(100.0, description="N/m")


class EffortConfig(_Model):
    """Run-level human-effort study (effort_reduction_pct): a simulated operator's spring-damper hand
    makes a minimum-jerk reach of ``pull_distance_m`` along ``direction`` in ``reach_duration_s``
    (Flash & Hogan 1985) and holds for ``hold_s``, with the admittance and with each named baseline:
    free drive (K_d = 0), the paper's gains, a high-damping admittance of a stated B_d, stop-and-guide,
    and the stiff position servo (which a hand cannot move: no baseline). The hand's work ∫F·v dt,
    mean and peak force per pull (effort.csv); the reduction against high-damping admittances over
    ``curve_damping_Ns_m`` (the curve)."""

    enabled: bool = Field(False, description="run the human-effort study after the trials (effort.csv)")
    pull_distance_m: PosFloat = Field(0.05, le=1.0, description="the reach's distance (m)")
    direction: str | Vec3 = Field(
        (0.0, -1.0, 0.0), description="reach direction: axis string ('-y') or unit vector, base frame",
        json_schema_extra=_schema_strings(AXIS_PATTERN))
    reach_duration_s: PosFloat = Field(
        1.0, le=10.0, description="the minimum-jerk reach's duration (s): the hand's target moves "
        "pull_distance_m as 10τ³ − 15τ⁴ + 6τ⁵, τ = t / reach_duration_s")
    hold_s: NonNegFloat = Field(0.5, le=10.0, description="the hand holds its target this long after the reach (s)")
    hand_stiffness_N_m: PosFloat = Field(2000.0, description="operator hand model: grip stiffness (N/m)")
    hand_damping_Ns_m: NonNegFloat = Field(100.0, description="operator hand model: grip damping (N s/m)")
    force_limit_N: PosFloat = Field(30.0, description="the hand's force saturates here (a comfortable push)")
    baseline: EffortBaseline = Field(
        EffortBaseline.HIGH_DAMPING, description="what effort_reduction_pct compares the admittance with: "
        "high_damping (B_d = high_damping_B_Ns_m), free_drive, paper_gains or stop_and_guide; stiff (the position "
        "servo) is refused: a hand cannot move it, so 'without admittance' is undefined")
    high_damping_B_Ns_m: PosFloat = Field(
        200.0, le=1e5, description="the high-damping baseline's B_d (N s/m), M_d and K_d as configured")
    paper_gains: PaperGains = Field(default_factory=PaperGains, description="the paper_gains baseline")
    curve_damping_Ns_m: list[PosFloat] = Field(
        [25.0, 50.0, 75.0, 100.0, 150.0, 200.0, 300.0, 400.0], max_length=40,
        description="baseline dampings of the reduction curve (N s/m): a high-damping admittance at each")
    guide_switch_s: PosFloat = Field(
        0.3, le=10.0, description="the stop-and-guide baseline: the arm holds (stiff) this long after the reach "
        "starts, then switches to hand guiding (free drive) (s)")
    hands: list[HandModel] = Field(
        default_factory=list, max_length=20, description="more hand models to pull with (the sweep over hands; "
        "the first row of effort.csv's each mode is the hand above, the headline's)")

    @field_validator("baseline")
    @classmethod
    def _not_stiff(cls, v: EffortBaseline) -> EffortBaseline:
        if v is EffortBaseline.STIFF:
            raise ValueError("stiff cannot be the baseline: a hand cannot move a position servo, so the effort "
                             "'without admittance' is undefined (its pull is reported beside, as a bound)")
        return v

    @field_validator("direction")
    @classmethod
    def _unit(cls, v: str | Vec3) -> Vec3:
        return unit_direction(v)


