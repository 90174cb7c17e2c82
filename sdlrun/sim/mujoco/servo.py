"""The ``controller.mode: ideal`` velocity servo of the MuJoCo world: PyBullet's VELOCITY_CONTROL
motor is a constraint that reaches the target velocity in one step within its force limit; here
that torque is computed each step from this step's state,

    τ = M_aa (q̇* − q̇)/dt + c_a − (Jᵀ F_push)_a,   c = qfrc_bias − qfrc_passive,

(M_aa the arm block of the joint-space mass matrix, F_push the body force on the TCP this step),
clipped to ±τ_max. Units: rad/s, N m, s.
"""

from __future__ import annotations

import numpy as np

__all__ = ["VelocityServo"]


class VelocityServo:
    """The servo of one world: ``arm_v`` the arm's dof indices (a slice or an array), ``tcp`` the TCP body."""

    def __init__(self, mj, arm_v, tcp: int):
        self._mj, self.arm_v, self.tcp = mj, arm_v, tcp
        self._M: np.ndarray | None = None

    def torques(self, m, d, qd_star: np.ndarray, limit: np.ndarray, pushed: bool) -> np.ndarray:
        """τ (6,) N m for this step (after mj_step1, with this step's xfrc_applied set)."""
        v = self.arm_v
        if self._M is None or self._M.shape[0] != m.nv:
            self._M = np.zeros((m.nv, m.nv))
        self._mj.mj_fullM(m, d, self._M)
        M_aa = self._M[v, v] if isinstance(v, slice) else self._M[np.ix_(v, v)]
        tau = M_aa @ (qd_star - d.qvel[v]) / m.opt.timestep + d.qfrc_bias[v] - d.qfrc_passive[v]
        if pushed:  # the push of this step, as the motor constraint would resist it
            q_push = np.zeros(m.nv)
            self._mj.mj_applyFT(m, d, d.xfrc_applied[self.tcp, :3].copy(), d.xfrc_applied[self.tcp, 3:].copy(),
                                d.xipos[self.tcp].copy(), self.tcp, q_push)
            tau -= q_push[v]
        return np.clip(tau, -limit, limit)
