"""Time parameterisation of planned paths (planning/timing.py): TOPP-RA against the trapezoid's closed
form, the limits, the straight segment, the collision fallback."""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np
import pytest

from sdlrun.choices import TimingMethod
from sdlrun.core.motion.joint_trajectory import JointTrajectory
from sdlrun.planning.timing import LIMIT_SCALE, SplineTrajectory, parameterise, planned_jerk_rad_s3

V = np.full(6, 0.47)
A = np.full(6, 1.5)
WP2 = np.array([[0.13, -2.58, 2.39, -2.41, -1.94, 0.21], [-0.27, -1.42, 0.94, -1.09, -1.57, 1.32]])
WP3 = np.array([WP2[0], [-0.1, -2.0, 1.6, -1.8, -1.7, 0.8], WP2[1]])


def _samples(traj, n=3000):
    ts = np.linspace(0.0, traj.duration_s, n)
    q, qd, qdd = (np.array(x) for x in zip(*(traj.sample(t) for t in ts), strict=True))
    return ts, q, qd, qdd


@pytest.mark.parametrize("wp", [WP2, WP3], ids=["2 waypoints", "3 waypoints"])
def test_toppra_keeps_the_limits_and_starts_and_ends_at_rest(wp):
    s = SplineTrajectory(wp, V, A)
    _, q, qd, qdd = _samples(s)
    assert np.all(np.abs(qd) <= V * (LIMIT_SCALE + 1e-3)) and np.all(np.abs(qdd) <= A * (LIMIT_SCALE + 1e-3))
    np.testing.assert_allclose(q[0], wp[0], atol=1e-9)
    np.testing.assert_allclose(q[-1], wp[-1], atol=1e-9)
    np.testing.assert_allclose(s.sample(0.0)[1], 0.0, atol=1e-9)
    np.testing.assert_allclose(s.sample(s.duration_s)[1], 0.0, atol=1e-9)


def test_on_one_segment_toppra_is_the_time_optimal_trapezoid():
    """Through two waypoints the path is the straight segment (every sample on it) and TOPP-RA's
    duration is the closed-form trapezoid's, less the 0.5 % limit margin (within 1 %)."""
    s = SplineTrajectory(WP2, V, A)
    _, q, _, _ = _samples(s)
    d = WP2[1] - WP2[0]
    u = (q - WP2[0]) @ d / (d @ d)
    np.testing.assert_allclose(q, WP2[0] + u[:, None] * d, atol=1e-9)
    trap = JointTrajectory(WP2, V, A).duration_s
    assert trap <= s.duration_s <= trap / LIMIT_SCALE * 1.005


def test_through_a_waypoint_toppra_does_not_stop():
    s, trap = SplineTrajectory(WP3, V, A), JointTrajectory(WP3, V, A)
    assert s.duration_s < 0.95 * trap.duration_s
    mid = np.argmin(np.linalg.norm(_samples(s)[1] - WP3[1], axis=1))
    assert np.linalg.norm(_samples(s)[2][mid]) > 0.05  # moving where the trapezoid is at rest


def test_the_trapezoids_planned_jerk_is_its_acceleration_step_times_the_rate():
    """The trapezoid switches q̈ between 0 and the limiting joint's a: the finite-difference jerk at
    500 Hz is a · 500 = 750 rad/s³."""
    assert planned_jerk_rad_s3(JointTrajectory(WP2, V, A), 500.0) == pytest.approx(1.5 * 500.0, rel=1e-9)


class _Blocked:
    """A scene where every re-check fails (the spline is taken to collide)."""

    def __init__(self, free: bool):
        self.free = free

    @contextmanager
    def exact(self):
        yield self

    def first_invalid(self, states, resolution):
        return None if self.free else states[len(states) // 2]


def test_a_colliding_spline_falls_back_to_the_trapezoid_and_says_why():
    t = parameterise(WP3, V, A, TimingMethod.TOPPRA, _Blocked(free=False))
    assert t.method is TimingMethod.TRAPEZOID and "collides" in t.note
    assert isinstance(t.trajectory, JointTrajectory)
    t = parameterise(WP3, V, A, TimingMethod.TOPPRA, _Blocked(free=True))
    assert t.method is TimingMethod.TOPPRA and t.note == ""
    assert parameterise(WP3, V, A, TimingMethod.TRAPEZOID).method is TimingMethod.TRAPEZOID
