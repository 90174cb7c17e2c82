"""A singularity floor for planning: states where the TCP Jacobian's smallest singular value is below
a floor are invalid, as if in collision (``planner.singular_floor``).

σ_min(J(q)) (J: the TCP's 6 × 6 Jacobian, base frame, LOCAL_WORLD_ALIGNED) measures how far q is from
a configuration where the arm loses a direction of motion. Near one the admittance's resolved-rate
mapping (Jᵀ (J Jᵀ + λ² I)⁻¹, eq_dls) swings joints by radians for centimetres of TCP motion, and a
push there can carry the arm onto another IK branch (the UR5e's shoulder singularity: the wrist
centre at the shoulder offset d₄ from the base axis), through space the planner never checked.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg.lapack import dgesdd

from sdlrun.robot.model import ArmModel

__all__ = ["SingularFloor", "plan_floor", "sigma_min", "smallest_singular_value"]


def sigma_min(J: np.ndarray) -> float:
    """The smallest singular value of a 6 × 6 Jacobian (mixed units: m/rad in the linear rows, rad/rad
    in the angular ones); LAPACK's dgesdd called directly (half numpy.linalg.svd's cost)."""
    s = dgesdd(J, compute_uv=0)
    if s[-1] != 0:  # LAPACK's info: the iteration did not converge (never seen here)
        return float(np.linalg.svd(J, compute_uv=False)[-1])
    return float(s[1][-1])


def smallest_singular_value(arm: ArmModel, q: np.ndarray) -> float:
    """σ_min(J_tcp(q))."""
    return sigma_min(arm.jacobian(np.asarray(q, float)))


class SingularFloor:
    """``floor(q)`` is True where σ_min(J_tcp(q)) ≥ ``floor`` (a validity guard of a
    :class:`~sdlrun.planning.scene.CollisionScene`)."""

    def __init__(self, arm: ArmModel, floor: float):
        self.arm = arm
        self.floor = float(floor)

    def __call__(self, q) -> bool:
        return smallest_singular_value(self.arm, q) >= self.floor


def plan_floor(arm: ArmModel, floor: float, q_start: np.ndarray, q_goal: np.ndarray) -> SingularFloor:
    """The guard of one plan: ``floor`` capped by σ_min at the start and the goal (neither rejected)."""
    return SingularFloor(arm, min(float(floor), smallest_singular_value(arm, q_start),
                                  smallest_singular_value(arm, q_goal)))
