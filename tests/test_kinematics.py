"""pinocchio and PyBullet agree on the same URDF; the Jacobian matches finite differences."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sdlrun.experiment.settings import defaults
from sdlrun.experiment.settings.sim import gripper_spec, world_spec
from sdlrun.robot.description import build_robot_urdf
from sdlrun.robot.model import ArmModel
from sdlrun.sim.bullet.world import World


@pytest.fixture(scope="module")
def world_arm():
    w = World(replace(world_spec(defaults()), base_yaw_rad=0.4, base_position_m=(0.2, -0.1, 0.0)))
    yield w, ArmModel(w.urdf)
    w.close()


def test_tcp_pose_agrees_with_pybullet(world_arm):
    world, arm = world_arm
    rng = np.random.default_rng(1)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 6)
        world.reset_arm(q)
        p_pb, R_pb = world.tcp_pose_base()
        p, R = arm.fk(q)
        assert np.linalg.norm(p - p_pb) < 1e-6
        assert np.max(np.abs(R - R_pb)) < 1e-6


def test_jacobian_matches_finite_differences(world_arm):
    _, arm = world_arm
    rng = np.random.default_rng(2)
    q = rng.uniform(-2, 2, 6)
    J = arm.jacobian(q)
    h = 1e-6
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = h
        p1, R1 = arm.fk(q + dq)
        p0, R0 = arm.fk(q - dq)
        assert np.allclose((p1 - p0) / (2 * h), J[:3, i], atol=1e-6)
        W = (R1 @ R0.T - R0 @ R1.T) / (4 * h)  # skew of ω for a small rotation
        assert np.allclose([W[2, 1], W[0, 2], W[1, 0]], J[3:, i], atol=1e-5)


def test_mass_matrix_symmetric_positive_and_gravity_matches_pybullet(world_arm):
    import pybullet as pb

    world, arm = world_arm
    q = np.array([0.3, -1.2, 1.4, -1.0, -1.5, 0.2])
    s = arm.state(q, np.zeros(6))
    assert np.allclose(s.M, s.M.T) and np.all(np.linalg.eigvalsh(s.M) > 0)
    world.reset_arm(q)
    qf = [0.0, 0.0]
    tau_pb = pb.calculateInverseDynamics(world.robot, list(q) + qf, [0.0] * 8, [0.0] * 8, physicsClientId=world.cid)
    assert np.allclose(s.nle, tau_pb[:6], atol=1e-3)


def test_distal_mass_is_the_gripper(world_arm):
    _, arm = world_arm
    assert arm.distal_mass_kg == pytest.approx(1.0 + 2 * 0.05 + 3e-5, abs=1e-6)


def test_closed_form_ik_all_branches_reproduce_the_pose_to_1e9():
    from sdlrun.robot.ur5e_ik import dh_fk, ik_tool0

    arm = ArmModel(build_robot_urdf(gripper_spec(defaults())))
    rng = np.random.default_rng(11)
    for _ in range(200):
        q = rng.uniform(-np.pi, np.pi, 6)
        if abs(np.sin(q[4])) < 0.05:  # away from the wrist singularity (θ6 is free there)
            continue
        p, R = arm.fk(q, "tool0")
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, p
        assert np.abs(dh_fk(q) - T).max() < 1e-9  # the DH model is the URDF's
        sols = ik_tool0(T)
        assert len(sols) == 8 or len(sols) >= 2
        for s in sols:
            ps, Rs = arm.fk(s, "tool0")
            assert np.abs(ps - p).max() < 1e-9 and np.abs(Rs - R).max() < 1e-9
        assert any(np.allclose(np.angle(np.exp(1j * (s - q))), 0.0, atol=1e-7) for s in sols)


def test_ik_picks_the_branch_nearest_the_current_configuration(world_arm):
    from sdlrun.experiment.settings.planning import ik_settings
    from sdlrun.planning.ik import solve_ik

    _, arm = world_arm
    q0 = np.array([0.3, -1.7, 1.8, -1.7, -1.5, 0.4])
    p, R = arm.fk(q0 + 0.02, "tcp")
    r = solve_ik(arm, p, R, q0, settings=ik_settings(defaults()), rng=np.random.default_rng(0), frame="tcp")
    assert r.success and r.method == "closed_form" and r.iterations == 0
    assert np.allclose(r.q, q0 + 0.02, atol=1e-8)  # the same branch, not another of the eight
    far = solve_ik(arm, np.array([3.0, 0.0, 0.2]), np.eye(3), q0, settings=ik_settings(defaults()),
                   rng=np.random.default_rng(0), frame="tcp")
    assert not far.success and far.reason.startswith("no IK solution")
