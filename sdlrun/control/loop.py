"""Admittance control embedded in trajectory execution (the paper's Fig. "control_scheme").

Each control period T = 1/rate_hz (base frame B, TCP point x, orientation R):

1. F_meas: wrist F/T reading → :class:`~sdlrun.core.wrench.WristForceEstimator` (frame, weight and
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

Outcomes: ``ok``; ``protective_stop`` when ‖F_meas‖ exceeds the limit or a torque/velocity limit is
saturated longer than ``limit_violation_s``; ``error`` on a non-finite value.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sdlrun.control.log import COLUMNS, N_COLUMNS
from sdlrun.core.admittance import AdmittanceFilter, AdmittanceGains
from sdlrun.core.forces import ForceProfile
from sdlrun.core.frames import orientation_error
from sdlrun.core.wrench import WristForceEstimator
from sdlrun.sim.kinematics import ArmModel
from sdlrun.sim.world import World

LAMBDA_MAX = 0.1


@dataclass(frozen=True)
class ControlSettings:
    rate_hz: float
    substeps: int
    gains: AdmittanceGains
    discretisation: str = "zoh"
    admittance_enabled: bool = True
    mode: str = "pid"
    task_gain_1_s: float = 30.0
    dls_damping: float = 0.01
    manipulability_threshold: float = 0.01
    kp: float = 300.0
    ki: float = 22500.0
    kd: float = 0.0
    velocity_limits_rad_s: np.ndarray = field(default_factory=lambda: np.full(6, np.pi))
    torque_limits_Nm: np.ndarray = field(default_factory=lambda: np.array([150.0] * 3 + [28.0] * 3))
    protective_stop_N: float = 60.0
    limit_violation_s: float = 0.1
    force_filter_hz: float = 40.0
    force_deadband_N: float = 0.0
    force_noise_std_N: float = 0.0
    settle_s: float = 0.3
    tare_s: float = 0.1


@dataclass
class ExecutionResult:
    outcome: str  # ok | protective_stop | error
    reason: str
    log: np.ndarray  # (n, N_COLUMNS) at the control rate, columns COLUMNS
    steps: int

    @property
    def columns(self) -> tuple[str, ...]:
        return COLUMNS


class AdmittanceExecutor:
    """Runs the loop above on a :class:`World` with an :class:`ArmModel` of the same URDF."""

    def __init__(self, world: World, arm: ArmModel, settings: ControlSettings, seed: int = 0):
        self.world, self.arm, self.s = world, arm, settings
        self.T = 1.0 / settings.rate_hz
        self.g_B = world.R_W_B.T @ np.array([0.0, 0.0, -9.81])
        self.rng = np.random.default_rng(seed)
        self.sensor = WristForceEstimator(arm.distal_mass_kg, self.g_B, self.T, settings.force_filter_hz,
                                          settings.force_deadband_N, settings.force_noise_std_N, self.rng)
        self.adm = AdmittanceFilter(settings.gains, self.T, settings.discretisation)
        self._eye6 = np.eye(6)
        self._integral = np.zeros(6)
        self._e_prev = np.zeros(6)
        self._vc_prev: np.ndarray | None = None

    # ------------------------------------------------------------------------------------------
    def _dls(self, J: np.ndarray, twist: np.ndarray) -> np.ndarray:
        JJt = J @ J.T
        lam2 = self.s.dls_damping**2
        w0 = self.s.manipulability_threshold
        if w0 > 0.0:
            w = float(np.sqrt(max(np.linalg.det(JJt), 0.0)))
            if w < w0:
                lam2 += LAMBDA_MAX**2 * (1.0 - w / w0) ** 2
        qd = J.T @ np.linalg.solve(JJt + lam2 * self._eye6, twist)
        scale = float(np.max(np.abs(qd) / self.s.velocity_limits_rad_s))
        return qd / scale if scale > 1.0 else qd

    def _distal_acc(self, kin, qd: np.ndarray, R_B_S: np.ndarray) -> np.ndarray:
        """a_c ≈ Δv_c / T of the distal COM, v_c = v_tcp + ω × (c − p_tcp)."""
        tw = kin.J_tcp @ qd
        r = R_B_S @ self.arm.p_flange_com + self._p_sensor - kin.p_base_tcp
        w = tw[3:]
        vc = tw[:3] + (w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0])
        prev = self._vc_prev if self._vc_prev is not None else vc
        self._vc_prev = vc
        return (vc - prev) / self.T

    def _torques(self, kin, qd: np.ndarray, qd_ref: np.ndarray) -> np.ndarray:
        e = qd_ref - qd
        self._integral += e * self.T
        de = (e - self._e_prev) / self.T
        self._e_prev = e
        return kin.M @ (self.s.kp * e + self.s.ki * self._integral + self.s.kd * de) + kin.nle

    def _sensor_frame(self, q: np.ndarray) -> np.ndarray:
        import pinocchio as pin

        pin.updateFramePlacement(self.arm.model, self.arm.data, self.arm.sensor_id)
        oMs = self.arm.data.oMf[self.arm.sensor_id]
        self._p_sensor = oMs.translation
        return oMs.rotation

    # ------------------------------------------------------------------------------------------
    def run(self, reference, forces: ForceProfile, duration_s: float) -> ExecutionResult:
        s, w = self.s, self.world
        n_settle = int(round(s.settle_s * s.rate_hz))
        n_tare = max(1, int(round(s.tare_s * s.rate_hz)))
        n = int(round(duration_s * s.rate_hz)) + 1
        log = np.zeros((n, N_COLUMNS))
        tare_buf = np.zeros((n_tare, 3))
        tau_lim = s.torque_limits_Nm
        zero3 = np.zeros(3)
        over_limit = 0
        max_over = int(round(s.limit_violation_s * s.rate_hz))
        outcome, reason, k_done = "ok", "completed", n
        for k in range(-n_settle, n):
            t = k * self.T
            r = w.read_arm()
            kin = self.arm.state(r.q, r.qd)
            R_B_S = self._sensor_frame(r.q)
            a_c = self._distal_acc(kin, r.qd, R_B_S)
            if k < 0:  # settle with the admittance off, then tare at rest
                f_meas = zero3
                if k >= -n_tare:
                    tare_buf[k + n_tare] = self.sensor.compensated(r.ft_raw[:3], R_B_S, a_c)
                if k == -1:
                    self.sensor.tare(tare_buf)
            else:
                f_meas = self.sensor.update(r.ft_raw[:3], R_B_S, a_c)
            if s.admittance_enabled and k >= 0:
                st = self.adm.step(f_meas)
                dx, dxd = st[:3], st[3:]
            else:
                dx = dxd = zero3
            p_d, v_d, R_d, w_d = reference.sample(max(t, 0.0))
            x_cmd = p_d + dx
            twist = np.concatenate((v_d + dxd + s.task_gain_1_s * (x_cmd - kin.p_base_tcp),
                                    w_d + s.task_gain_1_s * orientation_error(R_d, kin.R_base_tcp)))
            qd_ref = self._dls(kin.J_tcp, twist)
            f_ext = forces.at(t) if k >= 0 else zero3
            if s.mode == "pid":
                tau = self._torques(kin, r.qd, qd_ref)
                sat = bool(np.any(np.abs(tau) > tau_lim))
                tau = np.clip(tau, -tau_lim, tau_lim)
            else:
                tau = kin.nle
                sat = False
                w.command_velocities(qd_ref, tau_lim)
            if k >= 0:
                log[k, :] = (t, *kin.p_base_tcp, *p_d, *x_cmd, *f_ext, *f_meas, *r.q, *r.qd, *tau, *dx)
            if not (np.all(np.isfinite(tau)) and np.all(np.isfinite(r.q))):
                outcome, reason, k_done = "error", f"non-finite state or torque at t = {t:.3f} s", max(k, 0)
                break
            if k >= 0 and float(np.sqrt(f_meas @ f_meas)) > s.protective_stop_N:
                outcome = "protective_stop"
                reason = f"measured force {np.linalg.norm(f_meas):.1f} N > {s.protective_stop_N:g} N at t = {t:.3f} s"
                k_done = k + 1
                break
            over_limit = over_limit + 1 if sat else 0
            if over_limit > max_over:
                outcome = "protective_stop"
                reason = f"torque limit saturated for more than {s.limit_violation_s:g} s at t = {t:.3f} s"
                k_done = max(k + 1, 0)
                break
            for _ in range(s.substeps):
                if s.mode == "pid":
                    w.command_torques(tau)
                if k >= 0 and f_ext is not zero3:
                    w.apply_tcp_force_base(f_ext)
                w.step()
        return ExecutionResult(outcome, reason, log[:k_done], k_done)
