"""External-force estimate from a wrist force/torque sensor. numpy only.

The sensor S sits between the wrist and a distal assembly (flange, gripper, fingers) of mass m whose
centre of mass accelerates at a_c. It reports r, the force the wrist exerts on the distal assembly,
in its own frame. Newton on the distal assembly, in the base frame B:

    R_B_S r + F_ext + m g_B = m a_c     ⇒     F_ext = −R_B_S r + m (a_c − g_B)

so the felt force −R_B_S r is corrected for the weight (−m g_B) and the inertia (m a_c) of what
hangs below the sensor; otherwise the admittance would feel M_d + m. The tare measures, at rest
(F_ext = 0), the sensor's own offset o_S in *its* frame (a sensor's bias turns with the wrist):

    o_S = mean( r − R_B_Sᵀ m (a_c − g_B) ),    F_ext = −R_B_S (r − o_S) + m (a_c − g_B).

Then a first-order low-pass
y⁺ = y + α (u − y), α = 1 − exp(−2π f_c T), and a deadband that shrinks the force vector by d N
(zero inside the band). The sensor's own errors (noise, drift, latency ...) are modelled before
this, in :mod:`sdlrun.core.sensors.ft_sensor`.
"""

from __future__ import annotations

import numpy as np


def lowpass_alpha(cutoff_hz: float, dt_s: float) -> float:
    """Exact discretisation of a first-order low-pass with time constant 1/(2π f_c)."""
    return float(1.0 - np.exp(-2.0 * np.pi * cutoff_hz * dt_s))


class WristForceEstimator:
    """Turns raw flange readings into the filtered external force in the base frame (N)."""

    def __init__(self, distal_mass_kg: float, g_B_m_s2: np.ndarray, dt_s: float, cutoff_hz: float,
                 deadband_N: float):
        self.m = float(distal_mass_kg)
        self.mg = self.m * np.asarray(g_B_m_s2, dtype=float)
        self.alpha = lowpass_alpha(cutoff_hz, dt_s)
        self.deadband = float(deadband_N)
        self.offset = np.zeros(3)
        self.y = np.zeros(3)

    def compensated(self, r_S_N: np.ndarray, R_B_S: np.ndarray, a_c_B: np.ndarray) -> np.ndarray:
        """Unfiltered F_ext = −R_B_S (r − o_S) + m a_c − m g_B (N, base frame)."""
        return -(R_B_S @ (r_S_N - self.offset)) + self.m * a_c_B - self.mg

    def tare_sample(self, r_S_N: np.ndarray, R_B_S: np.ndarray, a_c_B: np.ndarray) -> np.ndarray:
        """One reading's estimate of the sensor-frame offset at rest: r − R_B_Sᵀ m (a_c − g_B)."""
        return r_S_N - R_B_S.T @ (self.m * a_c_B - self.mg)

    def tare(self, samples_S_N: np.ndarray) -> None:
        """Set the sensor-frame offset o_S to the mean of :meth:`tare_sample` values (shape (n, 3))."""
        self.offset = np.mean(np.asarray(samples_S_N).reshape(-1, 3), axis=0)
        self.y = np.zeros(3)

    def update(self, r_S_N: np.ndarray, R_B_S: np.ndarray, a_c_B: np.ndarray) -> np.ndarray:
        u = self.compensated(r_S_N, R_B_S, a_c_B)
        self.y = self.y + self.alpha * (u - self.y)
        if self.deadband > 0.0:
            n = float(np.sqrt(self.y @ self.y))
            return self.y * max(0.0, 1.0 - self.deadband / n) if n > 0.0 else self.y.copy()
        return self.y.copy()
