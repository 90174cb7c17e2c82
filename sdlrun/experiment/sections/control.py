"""The controller's sections (mirrors :mod:`sdlrun.experiment.settings.control`): ``controller``
(admittance gains, PID, stability guard, virtual wall) and the wrist ``sensor``.
"""

from __future__ import annotations

from pydantic import Field, field_validator, model_validator

from sdlrun.choices import (
    ControlMode,
    Discretisation,
    OnRelease,
    SensorProfile,
)
from sdlrun.core.dynamics.admittance import AdmittanceGains, eq14_violation
from sdlrun.experiment.profiles import FT_PROFILES
from sdlrun.experiment.sections.base import (
    Gain,
    LocatedError,
    NonNeg3,
    NonNegFloat,
    Pos3,
    PosFloat,
    _from_profile,
    _Model,
    _schema_numbers,
)


class AdmittanceConfig(_Model):
    """Diagonal target dynamics of eq10: M_d Δẍ + B_d Δẋ + K_d Δx = F_ext (per translational axis)."""

    M_d: Gain = Field(5.0, description="kg (eq14: > 0)", json_schema_extra=_schema_numbers(exclusiveMinimum=0))
    B_d: Gain = Field(50.0, description="N s/m (eq14: > 0)", json_schema_extra=_schema_numbers(exclusiveMinimum=0))
    K_d: Gain = Field(100.0, description="N/m (eq14: >= 0)", json_schema_extra=_schema_numbers(minimum=0))
    discretisation: Discretisation = Field(
        Discretisation.ZOH, description="zoh (exact zero-order hold) or semi_implicit (symplectic Euler)")

    @field_validator("M_d", "B_d", "K_d")
    @classmethod
    def _eq14(cls, v: Gain, info) -> Gain:
        why = eq14_violation(info.field_name, v)
        if why:
            raise ValueError(why)
        return v

    def gains(self) -> AdmittanceGains:
        """The one place the target dynamics are built (settings, reports and the stability check call it)."""
        return AdmittanceGains.from_diagonal(self.M_d, self.B_d, self.K_d)


class PIDConfig(_Model):
    """Joint-velocity PID of eq_1/eq_2, scaled by the joint-space inertia M(q) (units 1/s, 1/s^2, 1)."""

    kp: NonNegFloat = Field(300.0, description="proportional gain on the joint-velocity error (1/s; times M(q))")
    ki: NonNegFloat = Field(22500.0, description="integral gain (1/s²; times M(q))")
    kd: NonNegFloat = Field(0.0, description="derivative gain (dimensionless; times M(q))")


class StabilityGuardConfig(_Model):
    """The online stability guard: a growing or sustained oscillation of the measured force ends the
    trial as ``unstable`` before the force limit (sdlrun/core/analysis/oscillation.py)."""

    enabled: bool = Field(True, description="watch the measured force where the admittance is live")
    amplitude_N: PosFloat = Field(
        5.0, le=1000.0, description="an oscillation counts from this half-cycle amplitude (N; above sensor noise)")
    min_frequency_hz: PosFloat = Field(
        5.0, le=1000.0, description="only oscillations faster than this count (a push and the target's own "
        "response are slower; Hz)")


class VirtualWallConfig(_Model):
    """A virtual wall on the admittance displacement along a planned path (task: grasp's transit): a
    push yields the tool up to where the arm would reach what the planning scene knows, not into it
    (sdlrun/core/dynamics/virtual_wall.py; docs/admittance.md)."""

    enabled: bool = Field(False, description="bound the compliance by the known obstacles during the transit")
    range_m: PosFloat = Field(0.2, le=2.0, description="the largest bound looked for along each direction (m)")
    step_m: PosFloat = Field(0.01, le=0.2, description="the bound's resolution (m; rounded down)")
    sample_s: PosFloat = Field(0.1, le=10.0, description="bounds computed every this much of the path (s)")
    stiffness_N_m: PosFloat = Field(3000.0, le=1.0e6, description="the wall's spring on the admittance (N/m)")
    damping_Ns_m: NonNegFloat = Field(200.0, le=1.0e5, description="the wall's damper on the admittance (N s/m)")
    singular_floor: NonNegFloat = Field(0.02, le=1.0, description="a bound also stops where the yielded arm's TCP "
                                        "Jacobian would have its smallest singular value below this (or below the "
                                        "path's own, when that is smaller): the arm does not yield into a "
                                        "singularity (0: off)")


class ControllerConfig(_Model):
    """Admittance + DLS + joint PID loop (see docs/admittance.md)."""

    rate_hz: float = Field(500.0, ge=10.0, le=10_000.0, description="control rate (UR5e: 500 Hz)")
    mode: ControlMode = Field(ControlMode.PID,
                              description="ideal: velocity reference sent to the engine's velocity "
                              "servo (PyBullet VELOCITY_CONTROL; MuJoCo: docs/engines.md)")
    admittance: AdmittanceConfig = AdmittanceConfig()
    enabled: bool = Field(True, description="false: stiff baseline, the joint loop holds the plan")
    task_gain_1_s: PosFloat = Field(30.0, description="K_task of the Cartesian feedback term")
    dls_damping: PosFloat = Field(0.01, description="DLS damping lambda_0 of the velocity mapping")
    dls_damping_max: NonNegFloat = Field(0.1, description="extra damping lambda_max added as the manipulability "
                                         "falls below manipulability_threshold")
    manipulability_threshold: NonNegFloat = Field(
        0.01, description="below this manipulability the DLS damping grows to dls_damping_max")
    pid: PIDConfig = PIDConfig()
    on_release: OnRelease = Field(OnRelease.RESUME, description="task: grasp, after a push")
    force_filter_hz: PosFloat = Field(
        40.0, description="cutoff of the first-order low-pass on the compensated wrist force (Hz)")
    force_deadband_N: NonNegFloat = Field(
        0.0, description="the filtered force vector is shrunk by this (zero inside): N")
    latency_s: NonNegFloat = Field(0.0, le=0.5, description="actuation latency: a torque acts this long after "
                                   "it was computed (rounded to control periods)")
    protective_stop_N: PosFloat = Field(
        60.0, description="measured force above this stops the arm in free motion (look, transit, recover; N)")
    limit_violation_s: PosFloat = Field(0.1, description="a joint limit held this long stops the arm")
    settle_s: PosFloat = Field(
        0.8, le=60.0, description="before execution: hold the start pose with the admittance off")
    tare_s: PosFloat = Field(0.5, description="the force sensor is tared over the last tare_s of the settle phase "
                             "(the offset's error is sigma/sqrt(n) of the sensor's noise)")
    stability_guard: StabilityGuardConfig = StabilityGuardConfig()
    virtual_wall: VirtualWallConfig = VirtualWallConfig()

    @model_validator(mode="after")
    def _tare_in_settle(self) -> ControllerConfig:
        if self.tare_s > self.settle_s:
            raise LocatedError(("tare_s",), f"tare_s ({self.tare_s:g} s) must fit in settle_s ({self.settle_s:g} s)")
        return self


_FT0 = FT_PROFILES[SensorProfile.IDEAL]  # the schema defaults of ``sensor`` are the ideal profile
class SensorConfig(_Model):
    """Wrist force/torque sensor: a profile's published figures (docs/sensors.md); any field given
    here overrides the profile. Errors act on the reading in the sensor frame, before the
    controller's compensation, tare and low-pass."""

    profile: SensorProfile = Field(SensorProfile.IDEAL, description="ideal: the simulator's exact reading")
    noise_std_N: NonNeg3 = Field(_FT0["noise_std_N"], description="white noise sigma per axis and sample")
    bias_N: NonNeg3 = Field(_FT0["bias_N"], description="per-trial constant bias, drawn uniformly within +-this per "
                            "axis (removed by the tare)")
    drift_N_s: NonNegFloat = Field(_FT0["drift_N_s"], description="drift rate along a per-trial random direction "
                                   "(after the tare)")
    rate_hz: PosFloat = Field(
        _FT0["rate_hz"], le=1_000_000.0, description="sample rate; readings are held between samples")
    latency_s: NonNegFloat = Field(_FT0["latency_s"], le=0.5, description="reading delay (rounded to control periods)")
    quantum_N: NonNegFloat = Field(_FT0["quantum_N"], description="resolution: readings rounded to multiples (0: none)")
    range_N: Pos3 = Field(_FT0["range_N"], description="saturation per axis")

    @model_validator(mode="before")
    @classmethod
    def _profile(cls, data):
        return _from_profile(data, FT_PROFILES, SensorProfile)


