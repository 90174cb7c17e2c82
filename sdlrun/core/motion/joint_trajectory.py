"""Time parameterisation of a joint-space path (straight segments between waypoints). numpy only.

Each segment i from q_i to q_{i+1} (Δ = q_{i+1} − q_i) is followed as q(t) = q_i + s(t) Δ with a
scalar trapezoidal profile s: [0, T_i] → [0, 1] that starts and ends at rest, so the arm stays *on*
the straight segment the planner collision-checked. The profile's limits are the tightest over the
joints: ṡ_max = min_j v_j / |Δ_j|, s̈_max = min_j a_j / |Δ_j|; then

    T_i = 1/ṡ_max + ṡ_max/s̈_max          if 1 ≥ ṡ_max²/s̈_max  (cruise phase exists)
    T_i = 2 √(1/s̈_max)                    otherwise (triangle),

so |q̇_j| ≤ v_j and |q̈_j| ≤ a_j on every joint, exactly. Stopping at each waypoint is slower than a
blended profile but never cuts a corner through an obstacle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class _Segment:
    q0: np.ndarray
    delta: np.ndarray
    t0: float
    T: float
    v: float  # peak ṡ (1/s)
    a: float  # s̈ (1/s²)
    t_acc: float


def _segment(q0: np.ndarray, q1: np.ndarray, t0: float, vmax: np.ndarray, amax: np.ndarray) -> _Segment:
    delta = q1 - q0
    d = np.abs(delta)
    moving = d > 1e-12
    if not moving.any():
        return _Segment(q0, delta, t0, 0.0, 0.0, 0.0, 0.0)
    v = float(np.min(vmax[moving] / d[moving]))
    a = float(np.min(amax[moving] / d[moving]))
    if v * v / a <= 1.0:
        t_acc = v / a
        T = 1.0 / v + t_acc
    else:
        t_acc = float(np.sqrt(1.0 / a))
        v = a * t_acc
        T = 2.0 * t_acc
    return _Segment(q0, delta, t0, T, v, a, t_acc)


class JointTrajectory:
    """q(t), q̇(t) through ``waypoints`` (n, 6) rad under joint limits ``vmax`` (rad/s), ``amax`` (rad/s²)."""

    def __init__(self, waypoints: np.ndarray, vmax: np.ndarray, amax: np.ndarray):
        wp = np.asarray(waypoints, float)
        if wp.ndim != 2 or len(wp) < 1:
            raise ValueError("waypoints must be an (n, dof) array with n >= 1")
        self.waypoints = wp
        self.segments: list[_Segment] = []
        t = 0.0
        for q0, q1 in zip(wp[:-1], wp[1:], strict=True):
            seg = _segment(q0, q1, t, np.asarray(vmax, float), np.asarray(amax, float))
            self.segments.append(seg)
            t += seg.T
        self.duration_s = t
        self._starts = np.array([s.t0 for s in self.segments])

    def sample(self, t_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q̇, q̈) at time t (held at the ends)."""
        zero = np.zeros(self.waypoints.shape[1])
        if not self.segments or t_s <= 0.0:
            return self.waypoints[0].copy(), zero, zero
        if t_s >= self.duration_s:
            return self.waypoints[-1].copy(), zero, zero
        i = int(np.searchsorted(self._starts, t_s, side="right")) - 1
        seg = self.segments[i]
        tau = t_s - seg.t0
        if tau < seg.t_acc:
            s, sd, sdd = 0.5 * seg.a * tau**2, seg.a * tau, seg.a
        elif tau <= seg.T - seg.t_acc:
            s, sd, sdd = 0.5 * seg.a * seg.t_acc**2 + seg.v * (tau - seg.t_acc), seg.v, 0.0
        else:
            r = seg.T - tau
            s, sd, sdd = 1.0 - 0.5 * seg.a * r**2, seg.a * r, -seg.a
        return seg.q0 + s * seg.delta, sd * seg.delta, sdd * seg.delta

    def path_length_rad(self) -> float:
        return float(np.sum(np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1)))
