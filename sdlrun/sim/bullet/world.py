"""PyBullet world: the UR5e with its gripper on a mobile-base box, a table, stepping, forces, F/T sensor.

A thin physics wrapper (task logic lives elsewhere). Frames: PyBullet's world frame W; the robot
base frame B is ``base_link``, placed at ``T_W_B`` (base position + mount height, base yaw). Every
public method speaks the base frame B unless its name says ``world``; PyBullet quaternions (xyzw)
never leave this module.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sdlrun.core.constants import GRAVITY_WORLD_M_S2
from sdlrun.core.geometry.frames import rot_z, transform
from sdlrun.robot.description import build_robot_urdf
from sdlrun.robot.ur5e import ARM_JOINTS, FINGER_JOINTS, SENSOR_JOINT, TCP_JOINT
from sdlrun.sim.bullet.native import pb
from sdlrun.sim.bullet.scene import BulletSceneMembers
from sdlrun.sim.bullet.surface import add_surface, surface_normal_force_N
from sdlrun.sim.bullet.tuples import JOINT_POSITION, JOINT_REACTION, JOINT_VELOCITY, joint_info, link_frame
from sdlrun.sim.spec import ArmReading, SurfaceSpec, WorldSpec
from sdlrun.sim.workcell import static_boxes, table_top_z_world_m

#: colours of the drawn static boxes (the floor is not drawn)
_RGBA = {"mount": [0.25, 0.25, 0.28, 1], "table": [0.6, 0.5, 0.4, 1]}


class World(BulletSceneMembers):
    """Owns one PyBullet client (DIRECT unless ``gui``); its scene members: :mod:`sdlrun.sim.bullet.scene`."""

    def __init__(self, spec: WorldSpec, urdf: Path | None = None):
        self.spec = spec
        self.cid = pb.connect(pb.GUI if spec.gui else pb.DIRECT)
        self.urdf = urdf or build_robot_urdf(spec.gripper)
        c = self.cid
        pb.resetSimulation(physicsClientId=c)
        pb.setGravity(*GRAVITY_WORLD_M_S2, physicsClientId=c)
        pb.setPhysicsEngineParameter(fixedTimeStep=spec.dt_s, numSolverIterations=spec.solver_iterations,
                                     deterministicOverlappingPairs=1, physicsClientId=c)
        bx, by, bz = spec.base_position_m
        self.T_W_B = transform(rot_z(spec.base_yaw_rad), np.array([bx, by, bz + spec.mount_height_m]))
        self.R_W_B = self.T_W_B[:3, :3]
        self._build_static()
        q_base = pb.getQuaternionFromEuler((0.0, 0.0, spec.base_yaw_rad))
        self.robot = pb.loadURDF(str(self.urdf), self.T_W_B[:3, 3].tolist(), q_base, useFixedBase=True,
                                 flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=c)
        names = {joint_info(pb.getJointInfo(self.robot, j, physicsClientId=c)).joint_name: j
                 for j in range(pb.getNumJoints(self.robot, physicsClientId=c))}
        self.arm_idx = [names[n] for n in ARM_JOINTS]
        self.finger_idx = [names[n] for n in FINGER_JOINTS]
        self.sensor_idx = names[SENSOR_JOINT]
        self.tcp_idx = names[TCP_JOINT]
        self._read_idx = self.arm_idx + [self.sensor_idx]
        damping = dict(zip(self.arm_idx, spec.joint_damping_Nms, strict=True))
        for j in range(-1, pb.getNumJoints(self.robot, physicsClientId=c)):
            pb.changeDynamics(self.robot, j, linearDamping=0.0, angularDamping=0.0,
                              jointDamping=float(damping.get(j, 0.0)), physicsClientId=c)
        if self.spec.mount_height_m > 0:  # the fixed robot base sits in the mount box: skip those contacts
            for link in (-1, 0, 1):
                pb.setCollisionFilterPair(self.robot, self.base_box, link, -1, 0, physicsClientId=c)
        pb.enableJointForceTorqueSensor(self.robot, self.sensor_idx, True, physicsClientId=c)
        self.reset_arm(np.asarray(spec.start_joints_rad, dtype=float))
        self.set_torque_mode()
        self.hold_fingers(opening_m=spec.gripper.stroke_m)
        self._zero6 = [0.0] * 6
        self.surface: int | None = None  # the compliant surface of task: contact (add_surface)
        self.body_names.update({self.table: "table", self.floor: "floor"})
        if self.spec.mount_height_m > 0:
            self.body_names[self.base_box] = "mount"

    def _build_static(self) -> None:
        """The workcell's static boxes (:mod:`sdlrun.sim.workcell`), mirrored by ``static_boxes``."""
        c = self.cid
        self.body_names: dict[int, str] = {}  # scene bodies by engine id (touching)
        boxes = static_boxes(self.spec, self.T_W_B)
        #: static boxes (name, half extents, T_W_box), mirrored by the planning scene
        self.static_boxes: list[tuple[str, list[float], np.ndarray]] = [(b.name, list(b.half_m), b.T_W) for b in boxes]
        for b in boxes:
            col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=list(b.half_m), physicsClientId=c)
            vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=list(b.half_m), rgbaColor=_RGBA[b.name],
                                       physicsClientId=c) if b.name in _RGBA else -1
            q = pb.getQuaternionFromEuler((0, 0, b.yaw_rad))
            body = pb.createMultiBody(0, col, vis, b.centre_W_m.tolist(), q, physicsClientId=c)
            setattr(self, {"mount": "base_box"}.get(b.name, b.name), body)
        self.table_top_z_world_m = table_top_z_world_m()

    # --- arm state -------------------------------------------------------------------------
    def reset_arm(self, q: np.ndarray) -> None:
        for j, v in zip(self.arm_idx, q, strict=True):
            pb.resetJointState(self.robot, j, float(v), 0.0, physicsClientId=self.cid)

    def set_torque_mode(self) -> None:
        """Turn the default velocity motors into Coulomb friction: target velocity 0 with the friction
        torque as their force limit (0: off, so TORQUE_CONTROL commands act alone). The motors persist
        beside the torque commands."""
        pb.setJointMotorControlArray(self.robot, self.arm_idx, pb.VELOCITY_CONTROL, targetVelocities=[0.0] * 6,
                                     forces=[float(f) for f in self.spec.joint_friction_Nm], physicsClientId=self.cid)

    def hold_fingers(self, opening_m: float, force_N: float = 100.0) -> None:
        """Position-control both fingers to a total opening (m); motor targets persist across steps."""
        half = max(0.0, min(opening_m, self.spec.gripper.stroke_m)) / 2
        pb.setJointMotorControlArray(self.robot, self.finger_idx, pb.POSITION_CONTROL, targetPositions=[half, half],
                                     forces=[force_N, force_N], physicsClientId=self.cid)

    def read_arm(self) -> ArmReading:
        s = pb.getJointStates(self.robot, self._read_idx, physicsClientId=self.cid)
        P, V = JOINT_POSITION, JOINT_VELOCITY  # unrolled: ~2x faster than fromiter (the hot path)
        q = np.array([s[0][P], s[1][P], s[2][P], s[3][P], s[4][P], s[5][P]])
        qd = np.array([s[0][V], s[1][V], s[2][V], s[3][V], s[4][V], s[5][V]])
        return ArmReading(q, qd, np.array(s[6][JOINT_REACTION]))  # the flange's F/T reading

    def tcp_pose_base(self) -> tuple[np.ndarray, np.ndarray]:
        """(p_B_tcp, R_B_tcp) from PyBullet's own forward kinematics."""
        p_w, q_w = link_frame(pb.getLinkState(self.robot, self.tcp_idx, computeForwardKinematics=True,
                                              physicsClientId=self.cid))
        R_w = np.asarray(pb.getMatrixFromQuaternion(q_w), float).reshape(3, 3)
        return self.R_W_B.T @ (p_w - self.T_W_B[:3, 3]), self.R_W_B.T @ R_w

    # --- the contact task's surface -----------------------------------------------------------
    def add_surface(self, spec: SurfaceSpec) -> None:
        """Add the compliant surface (:mod:`sdlrun.sim.bullet.surface`); only the probe touches it."""
        self.surface = add_surface(self, spec)

    def surface_force_N(self) -> float:
        """The engine's normal contact force (N) between the tool and the surface (0 without one)."""
        return 0.0 if self.surface is None else surface_normal_force_N(self, self.surface)

    # --- actuation -------------------------------------------------------------------------
    def name_body(self, body: int, name: str) -> None:
        self.body_names[int(body)] = str(name)

    def touching(self) -> list[str]:
        pts = pb.getContactPoints(bodyA=self.robot, physicsClientId=self.cid)
        return sorted({self.body_names.get(p[2], f"body {p[2]}") for p in pts if p[2] != self.robot})

    def command_torques(self, tau_Nm: np.ndarray) -> None:
        """TORQUE_CONTROL for one physics step (PyBullet clears it after every step: re-send per step)."""
        pb.setJointMotorControlArray(self.robot, self.arm_idx, pb.TORQUE_CONTROL, forces=tau_Nm.tolist(),
                                     physicsClientId=self.cid)

    def command_velocities(self, qd_rad_s: np.ndarray, max_torque_Nm: np.ndarray) -> None:
        """VELOCITY_CONTROL (the ``ideal`` mode); persists until changed."""
        pb.setJointMotorControlArray(self.robot, self.arm_idx, pb.VELOCITY_CONTROL, targetVelocities=qd_rad_s.tolist(),
                                     forces=max_torque_Nm.tolist(), physicsClientId=self.cid)

    def apply_tcp_force_local(self, f_tcp_N: np.ndarray) -> None:
        """Apply a force (N, TCP link axes) at the TCP link origin for the next physics step (the
        TCP link has no inertial offset, so its COM frame is its link frame)."""
        pb.applyExternalForce(self.robot, self.tcp_idx, f_tcp_N.tolist(), (0.0, 0.0, 0.0), pb.LINK_FRAME,
                              physicsClientId=self.cid)

    def step(self) -> None:
        pb.stepSimulation(physicsClientId=self.cid)

    def close(self) -> None:
        if pb.isConnected(self.cid):
            pb.disconnect(self.cid)

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
