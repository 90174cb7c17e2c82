"""A virtual wall on the admittance displacement: the compliance stops where the arm would reach
what the robot knows (the planning scene), so a push yields the arm up to an obstacle, not into it.

Directions u_k (K unit vectors, base frame) and, at reference times t_i (s, from the segment's
start), bounds b_ik ≥ 0 (m): how far the TCP may move from x_d(t_i) along u_k with the arm clear of
the known obstacles (:func:`sdlrun.planning.wall.compliance_bounds`). For a displacement Δx with
direction n = Δx/‖Δx‖ the allowed length is

    ρ(n, t) = min { b_ik : u_k · n ≥ cos 60°, i ∈ {⌊t/Δt⌋, ⌈t/Δt⌉} }

(every direction within 60° of n and both neighbouring samples: conservative between samples and
directions; with the 8 horizontal directions 45° apart and ±z, some u_k is within 55° of any n).
Where ‖Δx‖ > ρ the wall pushes back on the admittance, a unilateral spring-damper along n added to
the force that drives eq10 (the F/T reading itself is unchanged):

    e = ‖Δx‖ − ρ,   F_wall = −max(0, K_w e + B_w (Δẋ · n)) n   (e > 0; else 0)
    M_d Δẍ + B_d Δẋ + K_d Δx = F_ext + F_wall

so a steady push F along n rests at ‖Δx‖ = (F + K_w ρ)/(K_d + K_w), a few millimetres past ρ (the
planner's collision margin covers them). A spring, not a projection: clamping the state stopped
the commanded motion within one period and the joint loop's deceleration read as tens of newtons.
Pushes away from the wall, and displacements within ρ, are untouched.
numpy only.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["CONE_COS", "DirectionalWall", "wall_directions"]

#: a bound applies to displacements within 60° of its direction
CONE_COS = math.cos(math.radians(60.0))


def wall_directions() -> np.ndarray:
    """The K = 10 directions (base frame): 8 horizontal, 45° apart from +x, then +z and −z. (10, 3)."""
    a = np.radians(np.arange(8) * 45.0)
    horizontal = np.column_stack([np.cos(a), np.sin(a), np.zeros(8)])
    return np.vstack([horizontal, [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])


class DirectionalWall:
    """Bounds ``bounds_m`` (n, K) at times ``i · dt_s`` along ``directions`` (K, 3), a wall of
    stiffness ``stiffness_N_m`` and damping ``damping_Ns_m``; :meth:`force` gives F_wall for an
    admittance state. ``limited_steps`` counts the periods it pushed."""

    def __init__(self, directions: np.ndarray, bounds_m: np.ndarray, dt_s: float, stiffness_N_m: float,
                 damping_Ns_m: float):
        self.u = np.asarray(directions, float)
        self.b = np.asarray(bounds_m, float)
        if self.b.ndim != 2 or self.b.shape[1] != len(self.u) or len(self.b) == 0:
            raise ValueError(f"bounds (n, {len(self.u)}) expected, got {self.b.shape}")
        self.dt_s = float(dt_s)
        self.k, self.c = float(stiffness_N_m), float(damping_Ns_m)
        self._least = self.b.min(axis=1)  # each sample's least bound: no displacement within it is near a wall
        self.limited_steps = 0
        self._zero = np.zeros(3)

    def _samples(self, t_s: float) -> tuple[int, int]:
        """The bound rows either side of ``t_s`` (the last one past the path's end)."""
        x = max(0.0, t_s / self.dt_s)
        return min(int(math.floor(x)), len(self.b) - 1), min(int(math.ceil(x)), len(self.b) - 1)

    def allowed_m(self, t_s: float, n: np.ndarray) -> float:
        """ρ(n, t) of the module docstring (m)."""
        lo, hi = self._samples(t_s)
        near = self.u @ n >= CONE_COS
        rows = np.minimum(self.b[lo], self.b[hi])
        return float(rows[near].min() if near.any() else rows.min())

    def force(self, t_s: float, state: np.ndarray) -> np.ndarray:
        """F_wall (3,) N for the admittance state [Δx (3) m, Δẋ (3) m/s] at segment time ``t_s``."""
        dx = state[:3]
        r = math.sqrt(float(dx @ dx))
        lo, hi = self._samples(t_s)
        if r <= min(self._least[lo], self._least[hi]):  # within every bound (the common case: no cone test)
            return self._zero
        n = dx / r
        e = r - self.allowed_m(t_s, n)
        if e <= 0.0:
            return self._zero
        push = self.k * e + self.c * float(state[3:] @ n)
        if push <= 0.0:
            return self._zero
        self.limited_steps += 1
        return -push * n
