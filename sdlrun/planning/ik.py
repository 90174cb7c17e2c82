"""Inverse kinematics: the UR5e's closed form first, the paper's damped least squares (DLS) after.

1. Closed form (:mod:`sdlrun.robot.ur5e_ik`, microseconds): the target frame's pose is turned into
   tool0's, all eight branches are solved, each angle is moved by multiples of 2π as near the current
   configuration as the limits allow, and the branch nearest the current configuration (Euclidean in
   joint space) whose pinocchio FK meets the tolerance is returned. A branch that misses it by a
   little (the URDF rounds the DH numbers) is polished by DLS from there.
2. DLS, only when no branch serves (singular or unreachable poses). One iteration (pose error e in
   the base frame, LOCAL_WORLD_ALIGNED Jacobian J of the frame):

    e = [p_d − p(q);  log(R_d R(q)ᵀ)],   Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e,   q ← clip(q + α Δq, q_min, q_max)

with the step α shrunk when ‖Δq‖ exceeds ``max_step_rad``. Several seeds are tried (the current
configuration first, then seeded uniform samples within the limits); every converged solution is
kept and the one nearest the current configuration (Euclidean in joint space) is returned.
Both stages pass over solutions that ``collision_free(q)`` rejects, when it is given.
Failure is a value, ``IKResult(success=False, reason=...)``, never an exception.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.linalg.lapack import dgesv

from sdlrun.core.geometry.frames import inverse, rotation_log, transform
from sdlrun.robot.model import ArmModel
from sdlrun.robot.ur5e_ik import ik_tool0, nearest_equivalent


@dataclass(frozen=True)
class IKResult:
    success: bool
    q: np.ndarray | None  # (6,) rad, the chosen solution
    position_error_m: float  # of the best attempt (chosen solution when success)
    rotation_error_rad: float
    iterations: int  # DLS iterations, total over all seeds (0: closed form)
    seeds_tried: int  # DLS seeds (0: closed form)
    solutions: int  # closed-form branches within the limits, or converged DLS seeds
    reason: str = "ok"
    method: str = "closed_form"  # closed_form | dls


@dataclass(frozen=True)
class IKSettings:
    """From ``ik`` by :func:`sdlrun.experiment.settings.ik_settings`."""

    damping: float  # λ
    tolerance_m: float
    tolerance_rad: float
    max_iterations: int  # per seed
    restarts: int  # seeded random starts after the current configuration
    max_step_rad: float


def _solve_from(arm: ArmModel, frame: str, p_d: np.ndarray, R_d: np.ndarray, q0: np.ndarray, *, s: IKSettings,
                lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, float, float, int]:
    q = np.clip(q0.astype(float), lower, upper)
    lam2 = s.damping**2
    eye = np.eye(6)
    ep = er = np.inf
    for it in range(1, s.max_iterations + 1):
        p, R = arm.fk(q, frame)
        e = np.concatenate((p_d - p, rotation_log(R_d @ R.T)))
        ep, er = float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:]))
        if ep <= s.tolerance_m and er <= s.tolerance_rad:
            return q, ep, er, it
        J = arm.jacobian(q, frame)
        _, _, x, info = dgesv(J @ J.T + lam2 * eye, e)  # LAPACK gesv, as np.linalg.solve, without its overhead
        if info != 0:
            return q, ep, er, it
        dq = J.T @ x
        n = float(np.linalg.norm(dq))
        if n > s.max_step_rad:
            dq *= s.max_step_rad / n
        q = np.clip(q + dq, lower, upper)
    return q, ep, er, s.max_iterations


def solve_ik(arm: ArmModel, p_d: np.ndarray, R_d: np.ndarray, q_current: np.ndarray, *, settings: IKSettings,
             rng: np.random.Generator, frame: str = "tcp", lower: np.ndarray | None = None,
             upper: np.ndarray | None = None, collision_free: Callable[[np.ndarray], bool] | None = None) -> IKResult:
    """Pose (p_d (3,) m, R_d (3, 3)) of ``frame`` in the base frame → joint angles nearest ``q_current``.

    ``lower``/``upper`` narrow the URDF limits (e.g. to keep the planner's bounds);
    ``collision_free(q)``, when given, must admit a solution (others are passed over)."""
    lo = arm.lower if lower is None else np.maximum(arm.lower, lower)
    hi = arm.upper if upper is None else np.minimum(arm.upper, upper)
    q_current = np.asarray(q_current, float)
    p_d, R_d = np.asarray(p_d, float), np.asarray(R_d, float)
    closed, rejected = _closed_form(arm, frame, p_d, R_d, q_current, s=settings, lo=lo, hi=hi,
                                    collision_free=collision_free)
    if closed is not None:
        return closed
    seeds = [q_current] + [rng.uniform(lo, hi) for _ in range(settings.restarts)]
    best: tuple[float, np.ndarray, float, float] | None = None
    closest: tuple[float, float, float] = (np.inf, np.inf, np.inf)
    iters = 0
    n_ok = 0
    for seed in seeds:
        q, ep, er, it = _solve_from(arm, frame, np.asarray(p_d, float), np.asarray(R_d, float), seed, s=settings,
                                    lower=lo, upper=hi)
        iters += it
        if ep <= settings.tolerance_m and er <= settings.tolerance_rad:
            if collision_free is not None and not collision_free(q):
                rejected += 1
                continue
            n_ok += 1
            dist = float(np.linalg.norm(q - q_current))
            if best is None or dist < best[0]:
                best = (dist, q, ep, er)
        elif ep + er < closest[0]:
            closest = (ep + er, ep, er)
    if best is None:
        if rejected:
            return IKResult(False, None, np.nan, np.nan, iters, len(seeds), 0,
                            f"all {rejected} IK solutions in collision", method="dls")
        return IKResult(False, None, closest[1], closest[2], iters, len(seeds), 0,
                        f"no IK solution within {settings.tolerance_m * 1e3:g} mm / "
                        f"{np.degrees(settings.tolerance_rad):.2g} deg from {len(seeds)} seeds "
                        f"(best {closest[1] * 1e3:.1f} mm, {np.degrees(closest[2]):.1f} deg)", method="dls")
    return IKResult(True, best[1], best[2], best[3], iters, len(seeds), n_ok, method="dls")


def _closed_form(arm: ArmModel, frame: str, p_d: np.ndarray, R_d: np.ndarray, q_current: np.ndarray,
                 *, s: IKSettings, lo: np.ndarray, hi: np.ndarray, collision_free: Callable[[np.ndarray], bool] | None
                 ) -> tuple[IKResult | None, int]:
    """Stage 1 (module docstring): (result, branches in collision); the result is None when no
    admitted branch is within the limits and the tolerance."""
    T_tool0 = transform(R_d, p_d) @ inverse(arm.T_tool0_frame(frame))
    cands = [c for q in ik_tool0(T_tool0, q6_hint=float(q_current[5]))
             if (c := nearest_equivalent(q, q_current, lo, hi)) is not None]
    cands.sort(key=lambda c: float(np.linalg.norm(c - q_current)))
    rejected = 0
    for q in cands:
        p, R = arm.fk(q, frame)
        ep, er = float(np.linalg.norm(p_d - p)), float(np.linalg.norm(rotation_log(R_d @ R.T)))
        it = 0
        if ep > s.tolerance_m or er > s.tolerance_rad:  # polish (a few DLS steps)
            q, ep, er, it = _solve_from(arm, frame, p_d, R_d, q, s=s, lower=lo, upper=hi)
        if ep <= s.tolerance_m and er <= s.tolerance_rad:
            if collision_free is not None and not collision_free(q):
                rejected += 1
                continue
            return IKResult(True, q, ep, er, it, 0, len(cands)), rejected
    return None, rejected
