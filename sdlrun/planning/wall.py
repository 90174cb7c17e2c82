"""The virtual wall's bounds along a planned path (:class:`sdlrun.core.virtual_wall.DirectionalWall`):
how far the TCP may yield along each direction before the arm meets what the planning scene knows.

At each sample q_i of the path (every ``dt_s``), along each direction u_k, the TCP displacement d u_k
with the orientation held is mapped to the joints by the Jacobian, q(d) = q_i + J⁺(q_i) [d u_k; 0]
(J the TCP's 6 × 6 Jacobian, base frame), and d grows in steps of ``step_m`` while q(d) is valid
in the scene (its collision margin included) and within the joint limits, up to ``range_m``: the
bound is the last valid d (0 when the first step already collides). The first-order map
misplaces the arm by O(d²); the scene's margin and the step's rounding down absorb it at the
centimetre scale.
"""

from __future__ import annotations

import numpy as np

from sdlrun.core.virtual_wall import DirectionalWall, wall_directions
from sdlrun.planning.scene import CollisionScene
from sdlrun.robot.model import ArmModel

__all__ = ["compliance_bounds", "wall_along"]


def compliance_bounds(scene: CollisionScene, arm: ArmModel, q_path: np.ndarray, directions: np.ndarray,
                      range_m: float, step_m: float) -> np.ndarray:
    """Bounds (n, K) in m for the path samples ``q_path`` (n, 6) along ``directions`` (K, 3)."""
    lo, hi = arm.lower, arm.upper
    steps = int(np.floor(range_m / step_m + 1e-9))  # ≥ 1: validation keeps step_m ≤ range_m
    out = np.zeros((len(q_path), len(directions)))
    twist = np.zeros(6)
    for i, q in enumerate(np.asarray(q_path, float)):
        J_pinv = np.linalg.pinv(arm.jacobian(q))
        for k, u in enumerate(directions):
            twist[:3] = u
            dq = J_pinv @ twist  # rad per m of TCP displacement along u
            d = 0.0
            for s in range(1, steps + 1):
                qs = q + dq * (s * step_m)
                if np.any(qs < lo) or np.any(qs > hi) or not scene.valid(qs):
                    break
                d = s * step_m
            out[i, k] = d
    return out


def wall_along(scene: CollisionScene, arm: ArmModel, q_ref: np.ndarray, rate_hz: float, dt_s: float,
               range_m: float, step_m: float, stiffness_N_m: float, damping_Ns_m: float) -> DirectionalWall:
    """The wall of a reference sampled at ``rate_hz`` (``q_ref`` (n, 6)), its bounds every ``dt_s``
    (the last row: the path's end, held after it)."""
    every = max(1, int(round(dt_s * rate_hz)))
    idx = np.unique(np.r_[np.arange(0, len(q_ref), every), len(q_ref) - 1])
    u = wall_directions()
    return DirectionalWall(u, compliance_bounds(scene, arm, q_ref[idx], u, range_m, step_m), every / rate_hz,
                           stiffness_N_m, damping_Ns_m)
