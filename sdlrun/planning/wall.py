"""The virtual wall's bounds along a planned path (:class:`sdlrun.core.dynamics.virtual_wall.DirectionalWall`):
how far the TCP may yield along each direction before the arm meets what the planning scene knows,
or a singularity.

At each sample q_i of the path (every ``dt_s``), along each direction u_k, the TCP is moved from
p(q_i) along the line p(q_i) + d u_k with the orientation R(q_i) held, the way the controller moves
it (resolved rate): each step of ``step_m`` is reached by two Newton steps on the TCP pose,

    e = [p(q_i) + d u_k − p(q);  e_O(R(q_i), R(q))],   q ← q + J(q)⁻¹ e    (J: 6 × 6, base frame)

(e_O = vee(E − Eᵀ)/2, E = R(q_i) R(q)ᵀ: the controller's orientation error, zero where log(E) is)

and d grows while q stays valid in the scene (its collision margin included), within the joint
limits and clear of a singularity, up to ``range_m``: the bound is the last good d (0 when the first
step fails). Clear of a singularity means σ_min(J(q)) ≥ min(σ_floor, σ_min(J(q_i))) (a start that is
already nearer may not get nearer) and no step swings a joint by more than step_m / σ_floor. Near
a singularity a small TCP motion swings a joint by radians (the UR5e's shoulder, when the wrist
passes the base axis at the shoulder offset): yielding into one takes the arm through
configurations the plan never checked and can leave it on another IK branch.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg.lapack import dgesv

from sdlrun.core.dynamics.virtual_wall import DirectionalWall, wall_directions
from sdlrun.core.geometry.frames import orientation_error_fast
from sdlrun.planning.scene import CollisionScene
from sdlrun.planning.singularity import SingularFloor, sigma_min, smallest_singular_value
from sdlrun.robot.model import ArmModel

__all__ = ["compliance_bounds", "wall_along"]

NEWTON_STEPS = 2  # per step_m: the line is followed within 0.02 mm at 1 cm steps (measured from the observation pose)


def _yield_bound(scene: CollisionScene, arm: ArmModel, q0: np.ndarray, u: np.ndarray, steps: int, step_m: float,
                 floor: float) -> float:
    """The bound along one direction u (m) from q0 (module docstring), ``floor`` the σ_min floor here
    (0: none). A :class:`SingularFloor` guard on the scene (a plan's, ``planner.singular_floor``) is
    applied here on the Jacobian already at hand, not recomputed by ``scene.valid``."""
    own_guard = isinstance(scene.guard, SingularFloor)
    least = max(floor, scene.guard.floor) if own_guard else floor  # both floors hold
    p, R, J = arm.tcp_pose_jacobian(q0)  # always those of q
    p0, R0 = p, R
    lo, hi = arm.lower, arm.upper
    max_swing = step_m / floor if floor > 0.0 else np.inf
    q, d = q0, 0.0
    e = np.empty(6)
    for s in range(1, steps + 1):
        target = p0 + u * (s * step_m)
        q_prev = q
        for _ in range(NEWTON_STEPS):
            e[:3] = target - p
            e[3:] = orientation_error_fast(R0, R)  # sin θ · axis: the same Newton fixed point
            dq, info = dgesv(J, e)[2:]
            if info != 0:  # exactly singular
                return d
            q = q + dq
            p, R, J = arm.tcp_pose_jacobian(q)
        if np.max(np.abs(q - q_prev)) > max_swing or np.any(q < lo) or np.any(q > hi):
            break
        if least > 0.0 and sigma_min(J) < least:
            break
        if not scene.valid(q, guarded=not own_guard):
            break
        d = s * step_m
    return d


def compliance_bounds(scene: CollisionScene, arm: ArmModel, q_path: np.ndarray, directions: np.ndarray,
                      range_m: float, step_m: float, singular_floor: float = 0.0) -> np.ndarray:
    """Bounds (n, K) in m for the path samples ``q_path`` (n, 6) along ``directions`` (K, 3);
    ``singular_floor`` σ_floor of the module docstring (0: singularities not bounded)."""
    steps = int(np.floor(range_m / step_m + 1e-9))  # ≥ 1: validation keeps step_m ≤ range_m
    out = np.zeros((len(q_path), len(directions)))
    for i, q in enumerate(np.asarray(q_path, float)):
        floor = min(singular_floor, smallest_singular_value(arm, q)) if singular_floor > 0.0 else 0.0
        for k, u in enumerate(directions):
            out[i, k] = _yield_bound(scene, arm, q, np.asarray(u, float), steps, step_m, floor)
    return out


def wall_along(scene: CollisionScene, arm: ArmModel, q_ref: np.ndarray, *, rate_hz: float, dt_s: float,
               range_m: float, step_m: float, stiffness_N_m: float, damping_Ns_m: float,
               singular_floor: float = 0.0) -> DirectionalWall:
    """The wall of a reference sampled at ``rate_hz`` (``q_ref`` (n, 6)), its bounds every ``dt_s``
    (the last row: the path's end, held after it)."""
    every = max(1, int(round(dt_s * rate_hz)))
    idx = np.unique(np.r_[np.arange(0, len(q_ref), every), len(q_ref) - 1])
    u = wall_directions()
    return DirectionalWall(u, compliance_bounds(scene, arm, q_ref[idx], u, range_m, step_m, singular_floor),
                           every / rate_hz, stiffness_N_m, damping_Ns_m)
