"""The discrete-time margin of the joint velocity loop (eq_1/eq_2: the PID on the joint-velocity
error, scaled by M(q)). numpy only.

With the inertia cancelled by τ = M(q) u + h, each joint is an integrator of u over a control
period T, and the torque acts d periods late (``controller.latency_s``):

    v_{k+1} = v_k + T u_{k−d},   u_k = K_P e_k + K_I T Σ_{j≤k} e_j,   e_k = r − v_k

so the closed loop's characteristic polynomial is (z − 1)² z^d + T (K_P (z − 1) + K_I T z), and the
loop is stable when all its roots lie inside the unit circle (spectral radius < 1). Without delay
and integral action this is the familiar K_P T < 2 (without K_I the integral state is dropped:
z^d (z − 1) + T K_P). The derivative term (K_D) is not modelled.
"""

from __future__ import annotations

import numpy as np

__all__ = ["joint_loop_radius"]


def joint_loop_radius(kp_1_s: float, ki_1_s2: float, period_s: float, delay_periods: int) -> float:
    """The spectral radius of the joint velocity loop (module docstring): < 1 is stable."""
    T, d = float(period_s), int(delay_periods)
    if ki_1_s2 == 0.0:  # no integral state: z^d (z − 1) + T K_P
        c = np.zeros(d + 2)
        c[0], c[1] = 1.0, -1.0
        c[-1] += T * kp_1_s
        return float(np.max(np.abs(np.roots(c))))
    # (z − 1)² z^d = z^{d+2} − 2 z^{d+1} + z^d ; + T K_P z − T K_P + T² K_I z
    c = np.zeros(d + 3)
    c[0], c[1], c[2] = 1.0, -2.0, 1.0  # highest powers first: z^{d+2}, z^{d+1}, z^d
    c[-2] += T * kp_1_s + T * T * ki_1_s2  # z¹
    c[-1] += -T * kp_1_s  # z⁰
    return float(np.max(np.abs(np.roots(c))))
