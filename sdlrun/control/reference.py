"""A planned joint trajectory as the Cartesian reference x_d(t) of the admittance loop.

Sampled once at the control rate (the loop then indexes, no FK per step):
    p_d(t), R_d(t) = FK_tcp(q(t)),   [v_d; ω_d](t) = J_tcp(q(t)) q̇(t)   (base frame, LOCAL_WORLD_ALIGNED)
Held at the final pose after the trajectory ends.
"""

from __future__ import annotations

import numpy as np

from sdlrun.core.motion.joint_trajectory import JointTrajectory
from sdlrun.robot.model import ArmModel


class JointPathReference:
    def __init__(self, traj: JointTrajectory, arm: ArmModel, rate_hz: float):
        """``traj``: a timed joint path (``duration_s``, ``sample(t) -> (q, q̇, q̈)``): a
        :class:`JointTrajectory` or :class:`~sdlrun.planning.timing.SplineTrajectory`."""
        self.T = 1.0 / rate_hz
        n = int(np.ceil(traj.duration_s * rate_hz)) + 1
        self.n = n
        self.q = np.zeros((n, 6))
        self.p = np.zeros((n, 3))
        self.R = np.zeros((n, 3, 3))
        self.v = np.zeros((n, 3))
        self.w = np.zeros((n, 3))
        self.qdd = np.zeros((n, 6))  # the planned joint accelerations (rad/s²), for the planned jerk
        for k in range(n):
            q, qd, self.qdd[k] = traj.sample(k * self.T)
            self.q[k] = q
            self.p[k], self.R[k] = arm.fk(q)
            tw = arm.jacobian(q) @ qd
            self.v[k], self.w[k] = tw[:3], tw[3:]
        self.duration_s = traj.duration_s
        self._zero = np.zeros(3)
        #: a :class:`~sdlrun.core.dynamics.virtual_wall.DirectionalWall` the loop applies to the admittance (None: none)
        self.wall = None

    def sample(self, t_s: float):
        k = int(round(t_s / self.T))
        if k >= self.n - 1:
            return self.p[-1], self._zero, self.R[-1], self._zero
        k = max(k, 0)
        return self.p[k], self.v[k], self.R[k], self.w[k]
