"""IK, time parameterisation, grasp geometry and the OMPL planner with PyBullet collision checks."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sdlrun.core.geometry.frames import geodesic_angle_rad, rot_z, transform
from sdlrun.core.geometry.grasp import book_from_cover, grasp_candidates
from sdlrun.core.motion.joint_trajectory import JointTrajectory
from sdlrun.experiment.settings import defaults
from sdlrun.experiment.settings.planning import ik_settings, planner_settings
from sdlrun.experiment.settings.sim import gripper_spec
from sdlrun.planning.ik import solve_ik
from sdlrun.planning.restarts import plan_isolated, plan_with_restarts
from sdlrun.planning.rrt import PlanStatus
from sdlrun.planning.scene import Box
from sdlrun.robot.description import build_robot_urdf
from sdlrun.robot.model import ArmModel
from sdlrun.sim.bullet.planning_scene import BulletCollisionScene
from sdlrun.sim.cover import T_W_cover

Q_HOME = np.array([0.0, -1.9, 1.9, -1.571, -1.571, 0.0])

DEFAULTS = defaults()
IK = ik_settings(DEFAULTS)
PLANNER = planner_settings(DEFAULTS)


@pytest.fixture(scope="module")
def arm() -> ArmModel:
    return ArmModel(build_robot_urdf(gripper_spec(DEFAULTS)))


def test_ik_reaches_reachable_poses_within_1mm_and_half_degree(arm):
    rng = np.random.default_rng(3)
    for _ in range(8):
        q_true = Q_HOME + rng.uniform(-0.7, 0.7, 6)
        p, R = arm.fk(q_true)
        r = solve_ik(arm, p, R, Q_HOME, settings=IK, rng=rng)
        assert r.success, r.reason
        p2, R2 = arm.fk(r.q)
        assert np.linalg.norm(p2 - p) < 1e-3
        assert np.degrees(geodesic_angle_rad(R, R2)) < 0.5
        assert np.all(r.q >= arm.lower - 1e-12) and np.all(r.q <= arm.upper + 1e-12)


def test_ik_picks_the_solution_nearest_the_current_configuration(arm):
    p, R = arm.fk(Q_HOME)
    r = solve_ik(arm, p, R, Q_HOME + 0.05, settings=IK, rng=np.random.default_rng(0))
    assert r.success and np.linalg.norm(r.q - Q_HOME) < 1e-2


def test_ik_unreachable_pose_is_a_result_not_an_exception(arm):
    r = solve_ik(arm, np.array([2.0, 0.0, 0.3]), np.eye(3), Q_HOME, settings=replace(IK, restarts=2),
                 rng=np.random.default_rng(0))
    assert not r.success and r.q is None and "no IK solution" in r.reason
    assert r.position_error_m > 0.5 and r.seeds_tried == 3


def test_trapezoid_respects_limits_and_stays_on_the_segments():
    wp = np.array([[0.0] * 6, [1.0, -0.5, 0.2, 0.0, 0.0, 0.3], [1.2, 0.5, 0.2, 0.1, -0.4, 0.3]])
    vmax, amax = np.full(6, 0.8), np.full(6, 1.5)
    tr = JointTrajectory(wp, vmax, amax)
    ts = np.linspace(0.0, tr.duration_s, 4001)
    qs = np.array([tr.sample(t)[0] for t in ts])
    qds = np.array([tr.sample(t)[1] for t in ts])
    assert np.allclose(qs[0], wp[0]) and np.allclose(qs[-1], wp[-1])
    assert np.all(np.abs(qds) <= vmax + 1e-9)
    acc = np.diff(qds, axis=0) / np.diff(ts)[:, None]
    assert np.all(np.abs(acc) <= amax * 1.001 + 1e-6)
    # finite-difference velocity matches the analytic one
    fd = np.gradient(qs, ts, axis=0)
    assert np.max(np.abs(fd[5:-5] - qds[5:-5])) < 5e-3
    # on the first segment every sample is a convex combination of its end points
    seg0 = ts <= tr.segments[0].T
    s = (qs[seg0] @ wp[1]) / (wp[1] @ wp[1])
    assert np.allclose(qs[seg0], np.outer(s, wp[1]), atol=1e-12)
    # the limiting joint of segment 0 reaches its velocity limit (cruise) or the triangle peak
    assert np.abs(qds[seg0]).max() == pytest.approx(min(0.8, np.sqrt(1.5 * 1.0)), rel=1e-3)


def test_book_frame_round_trips_through_the_cover_frame():
    size = (0.03, 0.15, 0.21)
    T_book = transform(rot_z(0.3), np.array([0.5, 0.1, 0.36]))
    assert np.allclose(book_from_cover(T_W_cover(T_book, size), size), T_book)
    (Tg, Tp), (Tg2, _) = grasp_candidates(T_book, size, 0.02, 0.08)
    assert np.allclose(Tg[:3, 3], T_book[:3, 3] + [0, 0, 0.105 - 0.02])
    assert np.allclose(Tp[:3, 3] - Tg[:3, 3], [0, 0, 0.08])
    assert np.allclose(Tg[:3, 2], [0, 0, -1]) and np.allclose(Tg[:3, 0], T_book[:3, 0])
    assert np.allclose(Tg2[:3, 0], -T_book[:3, 0])
    for T in (Tg, Tg2):
        assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0)


@pytest.fixture(scope="module")
def wall_scene():
    """A wall in front of the robot: the direct joint-space line from A to B passes through it."""
    boxes = [Box("wall", (0.05, 0.3, 0.25), transform(np.eye(3), np.array([0.45, 0.0, 0.35]))),
             Box("floor", (2.0, 2.0, 0.02), transform(np.eye(3), np.array([0.0, 0.0, -0.1])))]
    with BulletCollisionScene(build_robot_urdf(gripper_spec(DEFAULTS)), boxes, margin_m=0.01) as scene:
        yield scene


Q_A = np.array([-1.2, -1.6, 1.6, -1.571, -1.571, 0.0])
Q_B = np.array([1.2, -1.6, 1.6, -1.571, -1.571, 0.0])


@pytest.mark.parametrize("algorithm", ["rrt_star", "rrt_connect", "bit_star", "informed_rrt_star"])
def test_returned_path_is_collision_free_at_0_005_rad(wall_scene, algorithm):
    assert wall_scene.valid(Q_A) and wall_scene.valid(Q_B)
    direct = np.array([Q_A, Q_B])
    assert wall_scene.first_invalid(direct, 0.005) is not None  # the straight line hits the wall
    s = replace(PLANNER, algorithm=algorithm, max_iterations=400, time_limit_s=20.0)
    r = plan_isolated(wall_scene, Q_A, Q_B, np.full(6, -2 * np.pi), np.full(6, 2 * np.pi), s, seed=4)
    assert r.solved, r.reason
    assert np.allclose(r.waypoints[0], Q_A) and np.allclose(r.waypoints[-1], Q_B)
    with wall_scene.exact():
        assert wall_scene.first_invalid(r.waypoints, 0.005) is None
    assert r.collision_checks > 0 and r.iterations_to_first_solution >= 1
    assert r.length_rad <= r.length_raw_rad + 1e-9


def test_same_seed_same_path_in_separate_processes(wall_scene):
    s = replace(PLANNER, max_iterations=150, time_limit_s=20.0)
    lo, hi = np.full(6, -2 * np.pi), np.full(6, 2 * np.pi)
    a = plan_isolated(wall_scene, Q_A, Q_B, lo, hi, s, seed=9)
    b = plan_isolated(wall_scene, Q_A, Q_B, lo, hi, s, seed=9)
    assert a.solved and np.array_equal(a.waypoints, b.waypoints) and a.collision_checks == b.collision_checks


def test_goal_inside_an_obstacle_fails_fast(wall_scene):
    q_in = None
    for q5 in np.linspace(-1.5, 1.5, 61):  # find a configuration with the tool inside the wall
        q = np.array([0.0, -1.2, 1.4, -1.8, -1.571, q5])
        if not wall_scene.valid(q):
            q_in = q
            break
    assert q_in is not None
    r = plan_with_restarts(wall_scene, Q_A, q_in, lower=np.full(6, -2 * np.pi), upper=np.full(6, 2 * np.pi),
                           settings=replace(PLANNER, time_limit_s=1.0), seed=1, attempts=3)
    assert not r.solved and r.reason.startswith("goal configuration in collision")
    assert r.status is PlanStatus.GOAL_INVALID and r.attempts == 1  # no fresh seed can fix the goal
    assert r.iterations == 0 and not r.hit_time_limit  # fails fast: refused before any search


def test_planner_time_limit_is_honoured(wall_scene):
    s = replace(PLANNER, max_iterations=10**9, refine_iterations=10**9, time_limit_s=0.3)
    r = plan_isolated(wall_scene, Q_A, Q_B, np.full(6, -2 * np.pi), np.full(6, 2 * np.pi), s, seed=2)
    # the cap, not the (unreachable) iteration budget, ended the search; no wall-time bound is asserted
    assert r.hit_time_limit and r.iterations < 10**9
    assert r.status in (PlanStatus.TIME_LIMIT, PlanStatus.SOLVED) and r.status.retryable != r.solved
    if r.solved:  # the cap covers the simplification too: past it, the path is returned as found
        assert r.length_rad == pytest.approx(r.length_raw_rad, rel=1e-12)
