"""One control period behind one named call: the named inputs of the compiled kernel
(:func:`sdlrun.control.kernel.command`, positional because numba wants it so) and its named result.

    x_cmd = p_d + Δx;  ξ = [v_d + Δẋ + K (x_cmd − p); ω_d + K e_O];  θ̇_ref = DLS(J) ξ (limited);
    τ = M(q) (K_P e + K_I ∫e + K_D ė) + h,  e = θ̇_ref − θ̇                 (kernel module docstring)

Units: m, m/s, rad, rad/s, N m, s; frames: the robot base B. The gains are packed once per loop
(:meth:`PeriodGains.packed`), so a period costs one small tuple more than the positional call.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from sdlrun.control.kernel import command

__all__ = ["PeriodCommand", "PeriodGains", "PidState", "ReferenceSample", "control_period"]


class ReferenceSample(NamedTuple):
    """The reference at one instant: p_d (3,) m, v_d (3,) m/s, R_d (3, 3), ω_d (3,) rad/s (base frame)."""

    p_d: np.ndarray
    v_d: np.ndarray
    R_d: np.ndarray
    w_d: np.ndarray


@dataclass(frozen=True)
class PeriodGains:
    """Task-space feedback K (1/s), DLS damping λ₀ and its ceiling λ_max near singularities below the
    manipulability w₀, the joint PID's K_P (1/s), K_I (1/s²), K_D (1) scaled by M(q), the period T (s),
    the joint velocity limits (rad/s) and torque limits (N m), and whether the PID runs (else the
    engine's velocity motors take θ̇_ref)."""

    task_gain_1_s: float
    dls_damping: float
    dls_damping_max: float
    manipulability_threshold: float
    kp: float
    ki: float
    kd: float
    period_s: float
    velocity_limits_rad_s: np.ndarray
    torque_limits_Nm: np.ndarray
    pid: bool

    def packed(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(the kernel's gain vector [K, λ₀², λ_max², w₀, K_P, K_I, K_D, T], 1/q̇_max, τ_max)."""
        g = np.array([self.task_gain_1_s, self.dls_damping**2, self.dls_damping_max**2, self.manipulability_threshold,
                      self.kp, self.ki, self.kd, self.period_s])
        return g, 1.0 / np.asarray(self.velocity_limits_rad_s, float), np.asarray(self.torque_limits_Nm, float)


@dataclass
class PidState:
    """The joint PID's memory: ∫e (6,) rad and the previous error (6,) rad/s (updated in place)."""

    integral: np.ndarray = field(default_factory=lambda: np.zeros(6))
    e_prev: np.ndarray = field(default_factory=lambda: np.zeros(6))

    def reset(self) -> None:
        self.integral[:] = 0.0
        self.e_prev[:] = 0.0


class PeriodCommand(NamedTuple):
    """τ (6,) N m after clipping, θ̇_ref (6,) rad/s, whether τ saturated, x_cmd (3,) m (eq13)."""

    tau_Nm: np.ndarray
    qd_ref_rad_s: np.ndarray
    saturated: bool
    x_cmd_m: np.ndarray


def control_period(kin, qd_rad_s: np.ndarray, ref: ReferenceSample, dx_m: np.ndarray, dxd_m_s: np.ndarray,
                   *, pid: PidState, packed: tuple[np.ndarray, np.ndarray, np.ndarray], use_pid: bool) -> PeriodCommand:
    """One period from the arm's kinematic state ``kin`` (:class:`sdlrun.robot.model.KinState`:
    J_tcp, p_base_tcp, R_base_tcp, M, nle), the measured θ̇, the reference sample and the
    admittance state (Δx, Δẋ); ``packed`` from :meth:`PeriodGains.packed`."""
    gains, inv_vlim, tau_lim = packed
    tau, qd_ref, sat, x_cmd = command(kin.J_tcp, kin.p_base_tcp, kin.R_base_tcp, qd_rad_s, kin.M, kin.nle,
                                      ref.p_d, ref.v_d, ref.R_d, ref.w_d, dx_m, dxd_m_s, pid.integral, pid.e_prev,
                                      gains, inv_vlim, tau_lim, use_pid)
    return PeriodCommand(tau, qd_ref, sat, x_cmd)
