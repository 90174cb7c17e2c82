"""Time parameterisation along a planned joint path: TOPP-RA (``toppra``) over the whole path, or the
per-segment trapezoid of :mod:`sdlrun.core.motion.joint_trajectory`.

``toppra`` (the default, ``planner.timing``): the waypoints are joined by a cubic spline q(s),
s ∈ [0, 1] spaced by joint-space arc length (``natural``: straight through two waypoints); TOPP-RA finds the
time-optimal s(t) with |q̇_j| ≤ v_j and |q̈_j| ≤ a_j at every grid point (``GRID`` points; the
limits are scaled by ``LIMIT_SCALE`` so that the motion between grid points stays within them),
starting and ending at rest. Why TOPP-RA and not ruckig: ruckig plans state-to-state (its free
edition has no intermediate waypoints), so it cannot follow a multi-waypoint path the planner
checked; TOPP-RA parameterises exactly the given path. Its acceleration is bang-bang (the jerk is
unbounded at the switches), which the ``planned_jerk`` figure shows.

A spline through three or more waypoints leaves the straight segments the planner collision-checked;
it is re-checked against the true-size obstacles at ``recheck_resolution_rad``, and when it collides
the trapezoid (which stays on the segments) is used instead; the method used is recorded. Through two
waypoints the spline is the straight segment itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdlrun.choices import TimingMethod
from sdlrun.core.motion.joint_trajectory import JointTrajectory

__all__ = ["GRID", "LIMIT_SCALE", "SplineTrajectory", "TimedPath", "parameterise", "peak_jerk_rad_s3",
           "planned_jerk_rad_s3"]

GRID = 200
LIMIT_SCALE = 0.995


class SplineTrajectory:
    """q(t), q̇(t), q̈(t) of a TOPP-RA parameterised spline (the interface of :class:`JointTrajectory`)."""

    def __init__(self, waypoints: np.ndarray, vmax: np.ndarray, amax: np.ndarray):
        import toppra as ta
        from toppra import algorithm, constraint

        ta.setup_logging("WARNING")
        wp = np.asarray(waypoints, float)
        self.waypoints = wp
        arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(wp, axis=0), axis=1))]
        self.path = ta.SplineInterpolator(arc / arc[-1], wp, bc_type="natural")
        cons = [constraint.JointVelocityConstraint(LIMIT_SCALE * np.asarray(vmax, float)),
                constraint.JointAccelerationConstraint(LIMIT_SCALE * np.asarray(amax, float))]
        inst = algorithm.TOPPRA(cons, self.path, gridpoints=np.linspace(0.0, 1.0, GRID + 1),
                                parametrizer="ParametrizeConstAccel")
        self._traj = inst.compute_trajectory(0.0, 0.0)
        if self._traj is None:
            raise ValueError("TOPP-RA found no feasible parameterisation")
        self.duration_s = float(self._traj.duration)

    def sample(self, t_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q̇, q̈) at time t (held at rest at the ends)."""
        zero = np.zeros(self.waypoints.shape[1])
        if t_s <= 0.0:
            return self.waypoints[0].copy(), zero, zero
        if t_s >= self.duration_s:
            return self.waypoints[-1].copy(), zero, zero
        tr = self._traj
        return np.asarray(tr(t_s), float), np.asarray(tr(t_s, 1), float), np.asarray(tr(t_s, 2), float)

    def geometric_path(self, resolution_rad: float) -> np.ndarray:
        """States along the spline at ≤ ``resolution_rad`` (max-norm) spacing, for a collision re-check."""
        span = float(np.sum(np.max(np.abs(np.diff(self.waypoints, axis=0)), axis=1)))  # the segments' max-norm
        n = max(2, int(np.ceil(2.0 * span / resolution_rad)) + 1)  # twice as dense: the spline is longer
        return np.asarray(self.path(np.linspace(0.0, 1.0, n)), float)


@dataclass
class TimedPath:
    """A parameterised path: the trajectory, the method used and why (when it is not the one asked)."""

    trajectory: JointTrajectory | SplineTrajectory
    method: TimingMethod
    note: str = ""


def parameterise(waypoints: np.ndarray, vmax: np.ndarray, amax: np.ndarray, method: TimingMethod,
                 scene=None, recheck_resolution_rad: float = 0.005) -> TimedPath:
    """The path timed by ``method`` (module docstring); with ``toppra`` and ≥ 3 waypoints the spline
    is re-checked in ``scene`` (a :class:`~sdlrun.planning.scene.CollisionScene`) and the trapezoid
    used when it collides."""
    wp = np.asarray(waypoints, float)
    if method is TimingMethod.TRAPEZOID or len(wp) < 2 or not np.any(np.abs(np.diff(wp, axis=0)) > 1e-9):
        return TimedPath(JointTrajectory(wp, vmax, amax), TimingMethod.TRAPEZOID)
    spline = SplineTrajectory(wp, vmax, amax)
    if len(wp) >= 3 and scene is not None:
        states = spline.geometric_path(recheck_resolution_rad)
        with scene.exact():
            bad = scene.first_invalid(states, recheck_resolution_rad)
        if bad is not None:
            return TimedPath(JointTrajectory(wp, vmax, amax), TimingMethod.TRAPEZOID,
                             "the spline through the waypoints collides: per-segment trapezoid")
    return TimedPath(spline, TimingMethod.TOPPRA)


def peak_jerk_rad_s3(qdd_rad_s2: np.ndarray, period_s: float) -> float:
    """The largest joint jerk (rad/s³) of joint accelerations (n, 6) sampled every ``period_s``, by
    finite differences; a bang-bang profile gives Δq̈ / period."""
    qdd = np.asarray(qdd_rad_s2, float)
    return float(np.max(np.abs(np.diff(qdd, axis=0))) / period_s) if len(qdd) >= 3 else 0.0


def planned_jerk_rad_s3(trajectory, rate_hz: float) -> float:
    """:func:`peak_jerk_rad_s3` of the planned motion sampled at the control rate (what the controller
    is fed; :class:`~sdlrun.control.reference.JointPathReference` keeps the same samples as ``qdd``)."""
    T = 1.0 / rate_hz
    n = int(np.ceil(trajectory.duration_s * rate_hz)) + 1
    return peak_jerk_rad_s3(np.array([trajectory.sample(k * T)[2] for k in range(n)]), T)
