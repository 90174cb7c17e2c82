"""Nominal Cartesian references x_d(t) for the admittance controller (base frame). numpy only.

Each reference returns (p_d (3,) m, v_d (3,) m/s, R_d (3, 3), ω_d (3,) rad/s) at time t (s).
:class:`MinJerkLine` moves the point along a straight line with the minimum-jerk profile
s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, τ = (t − t0)/T, and keeps the orientation fixed.
"""

from __future__ import annotations

import numpy as np


class HoldPose:
    """x_d(t) = constant pose."""

    def __init__(self, p_d: np.ndarray, R_d: np.ndarray):
        self.p = np.asarray(p_d, float).copy()
        self.R = np.asarray(R_d, float).copy()
        self._zero = np.zeros(3)

    def sample(self, t_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        return self.p, self._zero, self.R, self._zero


class MinJerkLine(HoldPose):
    """From p0 to p0 + delta over [t0, t0 + T] with minimum jerk; holds before and after."""

    def __init__(self, p0: np.ndarray, R_d: np.ndarray, delta_m: np.ndarray, t0_s: float, duration_s: float):
        super().__init__(p0, R_d)
        self.delta = np.asarray(delta_m, float)
        self.t0, self.T = float(t0_s), float(duration_s)

    def sample(self, t_s: float):
        tau = (t_s - self.t0) / self.T
        if tau <= 0.0:
            return self.p, self._zero, self.R, self._zero
        if tau >= 1.0:
            return self.p + self.delta, self._zero, self.R, self._zero
        s = tau**3 * (10 - 15 * tau + 6 * tau**2)
        ds = 30 * tau**2 * (1 - tau) ** 2 / self.T
        return self.p + s * self.delta, ds * self.delta, self.R, self._zero
