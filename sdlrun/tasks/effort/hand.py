"""The simulated operator's hand for the effort study: a spring-damper grip whose target makes a
minimum-jerk reach (Flash & Hogan 1985, "The coordination of arm movements", J. Neurosci. 5(7)),
the standard model of a person's point-to-point hand motion. numpy only.

    s(τ) = 10τ³ − 15τ⁴ + 6τ⁵,  τ = clip(t / T_r, 0, 1)
    a(t) = x₀ + d s(τ) u,      ȧ(t) = (d / T_r) s'(τ) u
    F(t) = sat_Fmax( k_h (a − x) − b_h (ẋ − ȧ) )          (N, base frame)

x₀ the tool's rest position, u the unit reach direction, d the reach distance (m), T_r its
duration (s); after T_r the target holds at x₀ + d u.
"""

from __future__ import annotations

import numpy as np

__all__ = ["OperatorHand", "min_jerk"]


def min_jerk(tau: float) -> tuple[float, float]:
    """(s, ds/dτ) of the minimum-jerk profile at τ ∈ [0, 1] (clipped)."""
    t = min(max(tau, 0.0), 1.0)
    return 10 * t**3 - 15 * t**4 + 6 * t**5, 30 * t**2 - 60 * t**3 + 30 * t**4


class OperatorHand:
    """The hand's force on the tool (N, base frame) from time and the TCP state the loop passes in
    (a force source of :meth:`sdlrun.control.loop.AdmittanceExecutor.run_segment`), and how long
    it has pressed at its force limit."""

    def __init__(self, *, x0_m: np.ndarray, direction: np.ndarray, distance_m: float, duration_s: float,
                 t_start_s: float, stiffness_N_m: float, damping_Ns_m: float, force_limit_N: float, period_s: float):
        self.x0, self.u = np.asarray(x0_m, float), np.asarray(direction, float)
        self.d, self.T_r, self.t0 = float(distance_m), float(duration_s), float(t_start_s)
        self.k_h, self.b_h, self.F_max = float(stiffness_N_m), float(damping_Ns_m), float(force_limit_N)
        self.period = float(period_s)
        self.saturated_s = 0.0  # time spent at the force limit (s)

    def target(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """The hand's target a(t) (m) and its velocity ȧ(t) (m/s), base frame."""
        s, ds = min_jerk((t_s - self.t0) / self.T_r)
        return self.x0 + self.d * s * self.u, (self.d / self.T_r) * ds * self.u

    def at(self, t_s: float, p_m: np.ndarray, v_m_s: np.ndarray) -> np.ndarray:
        a, a_dot = self.target(t_s)
        f = self.k_h * (a - p_m) - self.b_h * (v_m_s - a_dot)
        n = float(np.linalg.norm(f))
        if n > self.F_max:
            self.saturated_s += self.period
            return f * (self.F_max / n)
        return f
