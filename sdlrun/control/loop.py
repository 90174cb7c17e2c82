"""Admittance control embedded in trajectory execution (the paper's Fig. "control_scheme").

Each control period T = 1/rate_hz (base frame B, TCP point x, orientation R):

1. F_meas: wrist F/T reading → :class:`~sdlrun.core.dynamics.wrench.WristForceEstimator` (frame, weight and
   inertia of the distal mass, tare, noise, low-pass). The pulse list is never read here except to
   *apply* the ground-truth force to the simulated body.
2. Admittance (eq10), exact ZOH: Δx, Δẋ ← AdmittanceFilter.step(F_meas).
3. x_cmd = x_d + Δx (eq13). Cartesian reference twist
       v_ref = ẋ_d + Δẋ + K_task (x_cmd − x),   ω_ref = ω_d + K_task log(R_d Rᵀ).
   *Deviation from eq11:* the paper sets ẋ_ref from the admittance alone; integrated open loop
   that drifts, so the feedback term K_task (x_cmd − x) keeps the real tool on x_cmd.
4. Damped least squares (eq12/eq_12 with J, not J†): θ̇_ref = Jᵀ (J Jᵀ + λ² I)⁻¹ [v_ref; ω_ref], with
   λ² = λ₀² + λ_max² (1 − w/w₀)² when the manipulability w = √det(J Jᵀ) < w₀; then θ̇_ref is
   scaled down uniformly to respect the joint velocity limits.
5. Joint-velocity PID (eq_1, eq_2), scaled by the joint-space inertia, with feed-forward:
       e = θ̇_ref − θ̇,   τ = M(q) (K_P e + K_I ∫e dt + K_D ė) + h(q, θ̇),
   h = Coriolis + gravity (pinocchio RNEA); τ clipped to the torque limits. Mode ``ideal`` sends
   θ̇_ref to PyBullet's velocity motors instead (for comparison only).

Execution is split in *segments* that share the clock, the filter and the PID state: :meth:`settle`
(admittance off, then the sensor is tared at rest; not logged), then one :meth:`run_segment` per reference
(planned transit, approach, close, lift, ...), each optionally watched by a ``monitor`` that may end
it early (e.g. on release of a push, to replan). With ``admittance=False`` the admittance state is
frozen (Δx held, Δẋ = 0): the arm holds x_d + Δx stiffly.

Outcomes (:class:`SegmentOutcome`): ``ok``; ``stopped`` (the monitor ended the segment);
``protective_stop`` when ‖F_meas‖ exceeds the limit or a torque limit is saturated longer than
``limit_violation_s``; ``error`` on a non-finite value.
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from sdlrun.choices import ControlMode, Discretisation
from sdlrun.control.log import ControlLog, Phase
from sdlrun.control.period import PeriodGains, PidState, ReferenceSample, control_period
from sdlrun.control.protocols import ForceSource, Monitor, Reference
from sdlrun.core.analysis.oscillation import OscillationGuard
from sdlrun.core.constants import GRAVITY_WORLD_M_S2
from sdlrun.core.dynamics.admittance import AdmittanceFilter, AdmittanceGains
from sdlrun.core.dynamics.wrench import WristForceEstimator
from sdlrun.core.sensors.ft_sensor import FTSensorModel, FTSensorSpec
from sdlrun.robot.model import ArmModel
from sdlrun.sim.protocol import WorldLike

#: the wrist sensor's errors are drawn from SeedSequence([trial seed, FT_SENSOR_STREAM])
FT_SENSOR_STREAM = 0xF7


@dataclass(frozen=True)
class ControlSettings:
    """The loop's parameters (from ``controller`` and ``robot`` by
    :func:`sdlrun.experiment.settings.control.control_settings`)."""

    rate_hz: float  # control rate
    substeps: int  # physics steps per control period
    gains: AdmittanceGains
    discretisation: Discretisation
    admittance_enabled: bool  # False: the stiff baseline
    mode: ControlMode
    task_gain_1_s: float  # K_task
    dls_damping: float  # λ₀
    dls_damping_max: float  # λ_max
    manipulability_threshold: float  # w₀
    kp: float  # 1/s
    ki: float  # 1/s²
    kd: float
    velocity_limits_rad_s: np.ndarray  # (6,)
    torque_limits_Nm: np.ndarray  # (6,)
    protective_stop_N: float
    limit_violation_s: float
    force_filter_hz: float
    force_deadband_N: float
    ft_sensor: FTSensorSpec  # the wrist sensor's errors (profile)
    latency_s: float  # actuation latency
    settle_s: float
    tare_s: float
    stability_amplitude_N: float | None  # the stability guard's threshold (None: no guard)
    stability_min_frequency_hz: float


class SegmentOutcome(StrEnum):
    """How one executed segment ended."""

    OK = "ok"  #: ran its full duration
    STOPPED = "stopped"  #: its monitor ended it (the reason says why)
    PROTECTIVE_STOP = "protective_stop"  #: force, torque or velocity limit
    UNSTABLE = "unstable"  #: the stability guard saw a growing or sustained oscillation
    ERROR = "error"  #: a non-finite state or torque


@dataclass
class ExecutionResult:
    outcome: SegmentOutcome
    reason: str
    log: ControlLog  # one row per control period of the segment
    steps: int
    t_end_s: float = 0.0  # clock after the segment (s)


#: control periods between two looks at the wall clock (the trial's timeout guard)
WALL_CHECK_STEPS = 250


class _SegmentChecks:
    """What ends a segment after a period's command, in this order: a non-finite τ (``error``), the
    measured force past ``stop_N`` and the torque limit saturated for longer than
    ``limit_violation_s`` (``protective_stop``, naming what the arm touches), the stability guard
    (``unstable``), the trial's wall-clock guard (``error``, looked at every WALL_CHECK_STEPS)."""

    __slots__ = ("ex", "stop_N", "stop2", "where", "guard", "over_limit", "max_over")

    def __init__(self, ex: AdmittanceExecutor, stop_N: float, phase: Phase, guard: OscillationGuard | None):
        self.ex, self.stop_N, self.stop2, self.guard = ex, stop_N, stop_N**2, guard
        self.where = phase.name.lower()  # the segment's phase, in the reasons
        self.over_limit, self.max_over = 0, int(round(ex.s.limit_violation_s * ex.s.rate_hz))

    def after(self, k: int, t_abs: float, tau: np.ndarray, f_meas: np.ndarray, sat: bool
              ) -> tuple[SegmentOutcome, str, int] | None:
        """(outcome, reason, periods done) when period k ends the segment, else None."""
        if not math.isfinite(tau.sum()):  # NaN in q or q̇ reaches τ through M(q) and h
            return SegmentOutcome.ERROR, f"non-finite state or torque at t = {t_abs:.3f} s", k
        where = self.where
        if f_meas @ f_meas > self.stop2:
            return (SegmentOutcome.PROTECTIVE_STOP, f"measured force {np.linalg.norm(f_meas):.1f} N > "
                    f"{self.stop_N:g} N at t = {t_abs:.3f} s ({where}){self.ex._touching()}", k + 1)
        self.over_limit = self.over_limit + 1 if sat else 0
        if self.over_limit > self.max_over:
            return (SegmentOutcome.PROTECTIVE_STOP, f"torque limit saturated for more than "
                    f"{self.ex.s.limit_violation_s:g} s at t = {t_abs:.3f} s ({where}){self.ex._touching()}", k + 1)
        if self.guard is not None:
            why = self.guard.update(t_abs, f_meas)
            if why:
                return SegmentOutcome.UNSTABLE, f"{why} ({where})", k + 1
        if k % WALL_CHECK_STEPS == 0 and self.ex._past_deadline():
            return SegmentOutcome.ERROR, self.ex._timeout_reason(t_abs), k + 1
        return None


class AdmittanceExecutor:
    """Runs the loop above on any engine's world (:class:`~sdlrun.sim.protocol.WorldLike`) with an
    :class:`ArmModel` of the same URDF.

    One control period is three steps, shared by :meth:`settle` and :meth:`run_segment`:
    :meth:`_sense` (state, kinematics, distal COM acceleration), :meth:`_command` (steps 3-5:
    twist, DLS, joint PID → τ) and :meth:`_actuate` (τ and the applied force for each physics step).
    """

    def __init__(self, world: WorldLike, arm: ArmModel, settings: ControlSettings, seed: int):
        self.world, self.arm, self.s = world, arm, settings
        self.T = 1.0 / settings.rate_hz
        self.g_B = world.R_W_B.T @ np.asarray(GRAVITY_WORLD_M_S2)
        self.sensor = WristForceEstimator(arm.distal_mass_kg, self.g_B, self.T, settings.force_filter_hz,
                                          settings.force_deadband_N)
        #: the wrist sensor's errors (None: ideal), on a random stream of its own
        self.ft = None if settings.ft_sensor.passes_through(self.T) else FTSensorModel(
            settings.ft_sensor, self.T, np.random.default_rng([seed, FT_SENSOR_STREAM]))
        self._delay = int(round(settings.latency_s * settings.rate_hz))
        self._tau_queue: deque[np.ndarray] = deque(maxlen=self._delay + 1)
        self.adm = AdmittanceFilter(settings.gains, self.T, settings.discretisation)
        self._pid = settings.mode is ControlMode.PID
        self._zero3 = np.zeros(3)
        s = settings
        self._period = PeriodGains(s.task_gain_1_s, s.dls_damping, s.dls_damping_max, s.manipulability_threshold,
                                   s.kp, s.ki, s.kd, self.T, s.velocity_limits_rad_s, s.torque_limits_Nm,
                                   self._pid).packed()
        self._pid_state = PidState()
        self._vc_prev: np.ndarray | None = None
        #: the stability guard (None: off), fed where the admittance is live
        self.guard = None if settings.stability_amplitude_N is None else OscillationGuard(
            self.T, settings.stability_amplitude_N, settings.stability_min_frequency_hz)
        self._k = 0  # control steps logged so far (the clock is k T)
        #: time.monotonic() past which a segment ends as ERROR ("timeout: ..."); None: no guard
        self.deadline_monotonic: float | None = None
        self.timeout_s = 0.0  # the guard's length, for the reason

    def _touching(self) -> str:
        """'; touching <names>' for a protective stop's reason (what the arm ran into), '' when nothing."""
        names = self.world.touching()
        return f"; touching {', '.join(names)}" if names else ""

    @property
    def t_s(self) -> float:
        """The execution clock (s): 0 at the end of the settle phase."""
        return self._k * self.T

    # --- segments ------------------------------------------------------------------------------
    def run(self, reference: Reference, forces: ForceSource, duration_s: float) -> ExecutionResult:
        """Settle, tare, then one segment logged at t = 0, T, ..., ``duration_s`` (``task: hold``)."""
        pre = self.settle(reference)
        if pre.outcome is not SegmentOutcome.OK:
            return pre
        n = int(round(duration_s * self.s.rate_hz)) + 1
        return self._track(reference, forces, n, self.s.admittance_enabled, None, Phase.HOLD, None)

    def run_segment(self, reference: Reference, forces: ForceSource | None, duration_s: float,
                    admittance: bool = True, monitor: Monitor | None = None, phase: Phase = Phase.HOLD,
                    stop_N: float | None = None) -> ExecutionResult:
        """Track ``reference`` (sampled at the clock's *segment-relative* time) for ``duration_s``;
        ``stop_N`` replaces ``protective_stop_N`` for this segment (e.g. where contact is expected)."""
        n = int(round(duration_s * self.s.rate_hz))
        return self._track(reference, forces, n, admittance and self.s.admittance_enabled, monitor, phase, stop_N)

    def settle(self, reference: Reference) -> ExecutionResult:
        """Hold the reference's start with the admittance off for ``settle_s`` (no push, nothing
        logged), and tare the sensor on the mean compensated reading of the last ``tare_s``."""
        s, T = self.s, self.T
        n = int(round(s.settle_s * s.rate_hz))
        n_tare = min(max(1, int(round(s.tare_s * s.rate_hz))), n)
        tare = np.zeros((max(n_tare, 1), 3))
        frozen, zero3 = self.adm.dx_m.copy(), self._zero3
        over_limit, max_over = 0, int(round(s.limit_violation_s * s.rate_hz))
        outcome, reason = SegmentOutcome.OK, "completed"
        for k in range(n):
            r, kin, a_c, f_S = self._sense()
            if k >= n - n_tare:
                tare[k - (n - n_tare)] = self.sensor.tare_sample(f_S, kin.R_base_sensor, a_c)
            if k == n - 1:
                self.sensor.tare(tare)
            tau, sat, _ = self._command(kin, r.qd, reference.sample(k * T), frozen, zero3)
            if not math.isfinite(tau.sum()):
                outcome, reason = SegmentOutcome.ERROR, f"non-finite state or torque {k * T:.3f} s into settling"
                break
            over_limit = over_limit + 1 if sat else 0
            if over_limit > max_over:
                outcome = SegmentOutcome.PROTECTIVE_STOP
                reason = (f"torque limit saturated for more than {s.limit_violation_s:g} s, {k * T:.3f} s into "
                          "settling")
                break
            self._actuate(tau, None)
        return ExecutionResult(outcome, reason, ControlLog.zeros(0), 0, self.t_s)

    def _track(self, reference: Reference, forces: ForceSource | None, n: int, admittance: bool,
               monitor: Monitor | None, phase: Phase, stop_N: float | None) -> ExecutionResult:
        """n logged control periods of one segment (steps 1-5 of the module docstring, then the checks)."""
        log = ControlLog.zeros(n, phase)
        zero3 = self._zero3
        checks = _SegmentChecks(self, self.s.protective_stop_N if stop_N is None else stop_N, phase,
                                self.guard if admittance else None)
        frozen = self.adm.dx_m.copy()
        wall = getattr(reference, "wall", None)
        if self.guard is not None and not admittance:
            self.guard.reset()  # a frozen segment's contact forces never count as an oscillation
        k0 = self._k
        outcome, reason, k_done = SegmentOutcome.OK, "completed", n
        for k in range(n):
            t_abs = (k0 + k) * self.T
            r, kin, a_c, f_S = self._sense()
            f_meas = self.sensor.update(f_S, kin.R_base_sensor, a_c)
            f_ext = zero3 if forces is None else forces.at(t_abs, kin.p_base_tcp, kin.J_tcp[:3] @ r.qd)
            if admittance:  # the reference's virtual wall pushes on the admittance (sdlrun.core.dynamics.virtual_wall)
                st = self.adm.step(f_meas if wall is None else f_meas + wall.force(k * self.T, self.adm.state))
                dx, dxd = st[:3], st[3:]
            else:
                dx, dxd = frozen, zero3
            sample = reference.sample(k * self.T)
            tau, sat, x_cmd = self._command(kin, r.qd, sample, dx, dxd)
            log.record(k, t_s=t_abs, x=kin.p_base_tcp, x_d=sample[0], x_cmd=x_cmd, f_ext=f_ext, f_meas=f_meas,
                       q=r.q, qd=r.qd, tau=tau, dx_adm=dx)
            stop = checks.after(k, t_abs, tau, f_meas, sat)
            if stop is not None:
                outcome, reason, k_done = stop
                break
            push = f_ext is not zero3 and f_ext.any()
            self._actuate(tau, kin.R_base_tcp.T @ f_ext if push else None)  # applied in the TCP link frame
            if monitor is not None:
                why = monitor(t_abs, kin.p_base_tcp, sample[0], f_meas)
                if why:
                    outcome, reason, k_done = SegmentOutcome.STOPPED, why, k + 1
                    break
        self._k += k_done
        return ExecutionResult(outcome, reason, log[:k_done], k_done, self.t_s)

    def _past_deadline(self) -> bool:
        return self.deadline_monotonic is not None and time.monotonic() > self.deadline_monotonic

    def _timeout_reason(self, t_abs: float) -> str:
        return (f"timeout: the trial's wall clock passed sim.trial_timeout_s = {self.timeout_s:g} s at t = "
                f"{t_abs:.3f} s")

    def start_deadline(self, timeout_s: float) -> None:
        """Guard every later segment: past ``timeout_s`` of wall clock from now it ends as ERROR."""
        self.timeout_s = float(timeout_s)
        self.deadline_monotonic = time.monotonic() + timeout_s

    # --- one control period ----------------------------------------------------------------------
    def _sense(self):
        """(reading, kinematic state, a_c, f_S): the distal COM acceleration a_c (m/s², base frame) by
        backward difference of its velocity J_com q̇ (the F/T reading lags one step), and the force
        f_S (N, sensor frame) the wrist sensor reports (its error model applied to the simulator's)."""
        r = self.world.read_arm()
        kin = self.arm.state(r.q, r.qd)
        vc = kin.Jv_com @ r.qd
        a_c = (vc - self._vc_prev) / self.T if self._vc_prev is not None else self._zero3
        self._vc_prev = vc
        f_S = r.ft_raw[:3] if self.ft is None else self.ft.read(r.ft_raw[:3])
        return r, kin, a_c, f_S

    def _command(self, kin, qd: np.ndarray, sample, dx: np.ndarray, dxd: np.ndarray):
        """Steps 3-5 for one period (:func:`sdlrun.control.period.control_period`, the compiled kernel
        behind named inputs): (τ (6,) N m after clipping, saturated?, x_cmd (3,) m)."""
        c = control_period(kin, qd, ReferenceSample(*sample), dx, dxd, pid=self._pid_state, packed=self._period,
                           use_pid=self._pid)
        if not self._pid:
            self.world.command_velocities(c.qd_ref_rad_s, self.s.torque_limits_Nm)
        return c.tau_Nm, c.saturated, c.x_cmd_m

    def _actuate(self, tau: np.ndarray, f_tcp_N: np.ndarray | None) -> None:
        """Send τ (PID mode) and the applied force (TCP link axes) before each physics step: PyBullet
        clears both after every step. With an actuation latency of m periods the τ sent is the one
        computed m periods earlier (the first one until then)."""
        w = self.world
        if self._delay:
            queue = self._tau_queue
            if not queue:
                queue.extend([tau] * self._delay)
            queue.append(tau)
            tau = queue[0]
        for _ in range(self.s.substeps):
            if self._pid:
                w.command_torques(tau)
            if f_tcp_N is not None:
                w.apply_tcp_force_local(f_tcp_N)
            w.step()
