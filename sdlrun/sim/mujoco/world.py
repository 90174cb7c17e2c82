"""MuJoCo world: the same UR5e + gripper (the URDF the kinematic model loads, compiled by MuJoCo),
mount, floor and table as :class:`sdlrun.sim.bullet.world.World`, behind the same engine boundary
(:class:`sdlrun.sim.protocol.WorldLike`).

A thin physics wrapper. Frames: MuJoCo's world frame W; the robot base B is ``base_link`` placed at
``T_W_B``. Public methods speak B unless their name says ``world``. Each physics step is
``mj_step1`` (positions and velocities), then the commands of this step (joint torques in
``qfrc_applied``, the push at the TCP origin in ``xfrc_applied`` — a body force, so the wrist sensor
feels it as PyBullet's does — and the fingers' PD), then ``mj_step2``: every command acts for one step
only, as in PyBullet.

The wrist F/T reading is a MuJoCo ``force``/``torque`` sensor pair at a site on the flange body (the
flange frame, as PyBullet's joint-reaction reading of ``wrist_3-flange``); its sign is chosen so that
the two engines read the same at rest (tests/test_mujoco_world.py). Joint friction is MuJoCo's
``frictionloss`` (a constraint, like PyBullet's velocity motor held at zero), joint damping
``damping``. The robot's geoms collide with the scene, not with each other (as PyBullet loads a URDF
without self-collision); the mount box is drawn and planned around but, as in PyBullet, the base
links sitting in it do not touch it. Scene bodies collide with the robot and with each other.
Contacts use elliptic friction cones with ``impratio`` = IMPRATIO (MuJoCo's advice for grasping).

The fingers: a speed-limited, force-limited servo (:meth:`MujocoWorld.hold_fingers`), coupled
q_left = q_right by a joint equality once :meth:`couple_fingers` is called (PyBullet: a gear
constraint).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from sdlrun.core.constants import GRAVITY_WORLD_M_S2
from sdlrun.core.geometry.frames import rot_z, transform
from sdlrun.robot.description import build_robot_urdf
from sdlrun.robot.ur5e import ARM_JOINTS, FINGER_JOINTS
from sdlrun.sim.mujoco import surface as mujoco_surface
from sdlrun.sim.mujoco.bodies import quat_z
from sdlrun.sim.mujoco.camera import add_camera
from sdlrun.sim.mujoco.importer import mujoco as import_mujoco
from sdlrun.sim.mujoco.scene import SceneMembers
from sdlrun.sim.mujoco.servo import VelocityServo
from sdlrun.sim.spec import ArmReading, WorldSpec, surface_box
from sdlrun.sim.workcell import static_boxes, table_top_z_world_m

__all__ = ["FINGER_SPEED_M_S", "MujocoWorld"]

#: the fingers' servo: closing speed v* = clip(FINGER_GAIN_1_S · (q_target − q), ±FINGER_SPEED_M_S)
FINGER_SPEED_M_S = 0.15  # the URDF's finger velocity limit
FINGER_GAIN_1_S = 20.0
#: MuJoCo's friction-to-normal impedance ratio (elliptic cones): soft friction lets a held book creep
#: down 1.4 cm in a 10 cm lift at 1, 0.45 mm at 10 (configs/smoke/grasp.yaml, three seeds)
IMPRATIO = 10.0
_COMPILER = ('<mujoco><compiler balanceinertia="true" discardvisual="false" fusestatic="false" '
             'strippath="false"/></mujoco>')
#: robot geoms collide with scene geoms only (contype & conaffinity masks)
_ROBOT, _SCENE = 1, 2
FLANGE_BODY, TCP_BODY, ROBOT_ROOT = "flange", "tcp", "base_link"
FINGER_BODIES = ("finger_left", "finger_right")
_RGBA = {"mount": [0.25, 0.25, 0.28, 1], "table": [0.6, 0.5, 0.4, 1]}
_FLOOR = [0.5, 0.5, 0.5, 1]
_ZERO6 = np.zeros(6)
_ZERO6.setflags(write=False)


def _sensor_range(m, name: str) -> np.ndarray:
    """The indices of a 3-D sensor's values in ``sensordata``."""
    adr = int(m.sensor_adr[m.sensor(name).id])
    return np.arange(adr, adr + 3)


def _index(ix: np.ndarray):
    """A slice for contiguous indices (a view: cheaper to read and write than fancy indexing), else the array."""
    ix = np.asarray(ix, int)
    return slice(int(ix[0]), int(ix[-1]) + 1) if np.array_equal(ix, np.arange(ix[0], ix[0] + len(ix))) else ix


def _drop_urdf_visuals(ms) -> None:
    """Delete the URDF's visual geoms (MuJoCo's URDF import: group 1, no collision) and the meshes only
    they use: the arm is drawn and collides with its collision meshes, as ``discardvisual`` would do.
    (``discardvisual`` itself also drops the scene's drawn-only elements: the sky, the book covers.)"""
    visual = [g for g in ms.geoms if g.group == 1 and g.contype == 0 and g.conaffinity == 0]
    kept = {g.meshname for g in ms.geoms if g not in visual}
    for mesh in {g.meshname for g in visual if g.meshname} - kept:
        ms.delete(ms.mesh(mesh))
    for g in visual:
        ms.delete(g)


class MujocoWorld(SceneMembers):
    """Owns one MuJoCo model, its data and the MjSpec they are compiled from (scene bodies are added
    to it: :mod:`sdlrun.sim.mujoco.scene`)."""

    _ROBOT, _SCENE = _ROBOT, _SCENE

    def __init__(self, spec: WorldSpec, urdf: Path | None = None):
        mujoco = import_mujoco()
        if spec.gui:
            raise ValueError("sim.gui: the MuJoCo world has no viewer here (run headless)")
        self._mj = mujoco
        self.spec = spec
        self.urdf = urdf or build_robot_urdf(spec.gripper)
        text = re.sub(r"(<robot[^>]*>)", lambda m: m.group(1) + _COMPILER, self.urdf.read_text(), count=1)
        ms = mujoco.MjSpec.from_string(text)
        ms.option.timestep = spec.dt_s
        ms.option.gravity = list(GRAVITY_WORLD_M_S2)
        ms.option.iterations = spec.solver_iterations
        ms.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC  # with impratio: a grasped book does not creep out
        ms.option.impratio = IMPRATIO
        bx, by, bz = spec.base_position_m
        self.T_W_B = transform(rot_z(spec.base_yaw_rad), np.array([bx, by, bz + spec.mount_height_m]))
        self.R_W_B = self.T_W_B[:3, :3]
        root = ms.body("base_link")
        root.pos = self.T_W_B[:3, 3].tolist()
        root.quat = quat_z(spec.base_yaw_rad)
        _drop_urdf_visuals(ms)
        for g in ms.geoms:
            g.contype, g.conaffinity = _ROBOT, _SCENE
        for name, damping, friction in zip(ARM_JOINTS, spec.joint_damping_Nms, spec.joint_friction_Nm, strict=True):
            j = ms.joint(name)
            j.damping = [float(damping), 0.0, 0.0]  # MuJoCo 4: linear coefficient first
            j.frictionloss = float(friction)
        self._build_static(ms)
        add_camera(mujoco, ms)
        ms.body(FLANGE_BODY).add_site(name="ft_site")
        ms.add_sensor(name="ft_force", type=mujoco.mjtSensor.mjSENS_FORCE, objtype=mujoco.mjtObj.mjOBJ_SITE,
                      objname="ft_site")
        ms.add_sensor(name="ft_torque", type=mujoco.mjtSensor.mjSENS_TORQUE, objtype=mujoco.mjtObj.mjOBJ_SITE,
                      objname="ft_site")
        ms.add_equality(name="finger_coupling", type=mujoco.mjtEq.mjEQ_JOINT, objtype=mujoco.mjtObj.mjOBJ_JOINT,
                        name1=FINGER_JOINTS[0], name2=FINGER_JOINTS[1], data=[0.0, 1.0] + [0.0] * 10, active=False)
        self._ms = ms
        self.model = ms.compile()
        self.data = mujoco.MjData(self.model)
        self._next_body = self.model.nbody
        self._pending, self._coupled, self._camera = False, False, None
        self._surface = None  # the contact task's SurfaceSpec (add_surface)
        self._velocity_target: tuple[np.ndarray, np.ndarray] | None = None  # command_velocities
        self._tau = _ZERO6
        self._f_tcp: np.ndarray | None = None
        self._finger_target = np.zeros(2)
        self._finger_force = 100.0
        self.body_names: dict[int, str] = {}  # scene bodies by handle (touching)
        self._resolve()
        self.reset_arm(np.asarray(spec.start_joints_rad, dtype=float))
        self.hold_fingers(opening_m=spec.gripper.stroke_m)

    def _resolve(self) -> None:
        """Indices into the (newly) compiled model; the settings that live in the model."""
        m = self.model
        self._arm_q = _index([m.jnt_qposadr[m.joint(n).id] for n in ARM_JOINTS])
        self._arm_v = _index([m.jnt_dofadr[m.joint(n).id] for n in ARM_JOINTS])
        self._fin_q = _index([m.jnt_qposadr[m.joint(n).id] for n in FINGER_JOINTS])
        self._fin_v = _index([m.jnt_dofadr[m.joint(n).id] for n in FINGER_JOINTS])
        self._tcp = m.body(TCP_BODY).id
        self._ft = _index(np.r_[_sensor_range(m, "ft_force"), _sensor_range(m, "ft_torque")])  # [F; tau] (6,)
        self._robot_root = m.body(ROBOT_ROOT).id
        self._finger_bodies = [m.body(n).id for n in FINGER_BODIES]
        self._servo = VelocityServo(self._mj, self._arm_v, self._tcp)
        self._static_names = {m.geom(n).id: n for n in ("floor", "table")}
        for handle in self.body_names:
            if m.body(f"scene{handle}").id != handle:  # pragma: no cover - MuJoCo's body order changed
                raise RuntimeError(f"scene body {handle} compiled as body {m.body(f'scene{handle}').id}")
        self.data.eq_active[m.equality("finger_coupling").id] = self._coupled
        m.dof_damping[self._fin_v] = self._finger_force / FINGER_SPEED_M_S
        if self._surface is not None:
            mujoco_surface.set_surface_law(m, self._surface, self._tcp)
            self._surface_geoms = mujoco_surface.pair_geoms(m)
        if self._velocity_target is not None:
            m.dof_frictionloss[self._arm_v] = 0.0

    def _sync(self) -> None:
        """Compile the bodies added since the last compilation (the state of the rest kept)."""
        if self._pending:
            self.model, self.data = self._ms.recompile(self.model, self.data)
            self._pending = False
            if self._camera is not None:
                self._camera.close()
                self._camera = None
            self._resolve()
            self._mj.mj_forward(self.model, self.data)

    def _finger_geoms_spec(self):
        return [g for g in self._ms.geoms if g.parent.name in FINGER_BODIES]

    def _build_static(self, ms) -> None:
        """The workcell's static boxes (:mod:`sdlrun.sim.workcell`), mirrored by ``static_boxes``; the
        mount is drawn only (PyBullet filters the base's contacts with it)."""
        boxes = static_boxes(self.spec, self.T_W_B)
        self.static_boxes: list[tuple[str, list[float], np.ndarray]] = [(b.name, list(b.half_m), b.T_W) for b in boxes]
        for b in boxes:
            collides = b.name != "mount"
            ms.worldbody.add_geom(name=b.name, type=self._mj.mjtGeom.mjGEOM_BOX, size=list(b.half_m),
                                  pos=b.centre_W_m.tolist(), quat=quat_z(b.yaw_rad), rgba=_RGBA.get(b.name, _FLOOR),
                                  contype=_SCENE if collides else 0, conaffinity=_ROBOT | _SCENE if collides else 0)
        self.table_top_z_world_m = table_top_z_world_m()

    # --- arm state -------------------------------------------------------------------------
    def reset_arm(self, q: np.ndarray) -> None:
        self._sync()
        d = self.data
        d.qpos[self._arm_q] = q
        d.qvel[self._arm_v] = 0.0
        self._mj.mj_forward(self.model, d)

    def set_torque_mode(self) -> None:
        """Torques through qfrc_applied, friction the joints' frictionloss (ends the velocity servo)."""
        self._velocity_target = None
        self.model.dof_frictionloss[self._arm_v] = self.spec.joint_friction_Nm

    def hold_fingers(self, opening_m: float, force_N: float = 100.0) -> None:
        """The fingers' servo (persists): each closes toward half the opening at the speed v* (module
        constants) through a damper D = force_N / FINGER_SPEED_M_S, F = D (v* − q̇), so a finger
        moves at v* and a blocked finger presses with at most ``force_N``. The −D q̇ part is the
        joints' damping (MuJoCo integrates it implicitly: stable however stiff), D v* is applied."""
        half = max(0.0, min(opening_m, self.spec.gripper.stroke_m)) / 2
        self._finger_target = np.array([half, half])
        self._finger_force = float(force_N)
        self.model.dof_damping[self._fin_v] = self._finger_force / FINGER_SPEED_M_S

    def read_arm(self) -> ArmReading:
        self._sync()
        d = self.data
        return ArmReading(d.qpos[self._arm_q].copy(), d.qvel[self._arm_v].copy(), d.sensordata[self._ft].copy())

    def tcp_pose_base(self) -> tuple[np.ndarray, np.ndarray]:
        """(p_B_tcp, R_B_tcp) from MuJoCo's own forward kinematics of the current state."""
        self._sync()
        self._mj.mj_kinematics(self.model, self.data)
        p_w = self.data.xpos[self._tcp]
        R_w = self.data.xmat[self._tcp].reshape(3, 3)
        return self.R_W_B.T @ (p_w - self.T_W_B[:3, 3]), self.R_W_B.T @ R_w

    # --- the contact task's surface ----------------------------------------------------------
    def add_surface(self, spec) -> None:
        """The compliant surface (:mod:`sdlrun.sim.mujoco.surface`); only the probe touches it."""
        half, centre_W, yaw = surface_box(self.T_W_B, spec)
        T_W = transform(rot_z(yaw), centre_W)
        _, body = self._new_body(T_W, "surface")
        mujoco_surface.add_surface(self._mj, self._ms, body, half, spec, TCP_BODY)
        self.static_boxes.append(("surface", half.tolist(), T_W))
        self._surface = spec

    def surface_force_N(self) -> float:
        """The engine's normal contact force (N) between the probe and the surface (0 without one)."""
        if self._surface is None:
            return 0.0
        self._sync()
        return mujoco_surface.surface_normal_force_N(self._mj, self.model, self.data, self._surface_geoms)

    # --- actuation (one physics step each) -----------------------------------------------------
    def command_torques(self, tau_Nm: np.ndarray) -> None:
        self._tau = np.asarray(tau_Nm, float)

    def command_velocities(self, qd_rad_s: np.ndarray, max_torque_Nm: np.ndarray) -> None:
        """The ``ideal`` mode's velocity servo (:mod:`sdlrun.sim.mujoco.servo`; persists until
        :meth:`set_torque_mode`). The joints' frictionloss is off while it drives them (PyBullet's
        motor replaces its friction motor)."""
        if self._velocity_target is None:
            self.model.dof_frictionloss[self._arm_v] = 0.0
        self._velocity_target = (np.asarray(qd_rad_s, float), np.asarray(max_torque_Nm, float))

    def apply_tcp_force_local(self, f_tcp_N: np.ndarray) -> None:
        self._f_tcp = np.asarray(f_tcp_N, float)

    def step(self) -> None:
        """mj_step1, this step's commands into qfrc_applied, mj_step2; the commands are then cleared."""
        self._sync()
        mj, m, d = self._mj, self.model, self.data
        mj.mj_step1(m, d)
        d.qfrc_applied[:] = 0.0
        v_star = np.clip(FINGER_GAIN_1_S * (self._finger_target - d.qpos[self._fin_q]), -FINGER_SPEED_M_S,
                         FINGER_SPEED_M_S)
        d.qfrc_applied[self._fin_v] = m.dof_damping[self._fin_v] * v_star
        if self._f_tcp is not None:  # a body force (xfrc_applied), so the F/T sensor's cfrc_int carries it
            fx, fy, fz = (d.xmat[self._tcp].reshape(3, 3) @ self._f_tcp).tolist()
            rx, ry, rz = (d.xpos[self._tcp] - d.xipos[self._tcp]).tolist()  # at the origin: r × f about the COM
            d.xfrc_applied[self._tcp] = (fx, fy, fz, ry * fz - rz * fy, rz * fx - rx * fz, rx * fy - ry * fx)
        else:
            d.xfrc_applied[self._tcp] = 0.0
        d.qfrc_applied[self._arm_v] = self._tau if self._velocity_target is None else \
            self._servo.torques(m, d, *self._velocity_target, pushed=self._f_tcp is not None)
        mj.mj_step2(m, d)
        self._tau = _ZERO6  # every command acts for one step
        self._f_tcp = None

    def close(self) -> None:
        if self._camera is not None:
            self._camera.close()
            self._camera = None
        self.data = None

    def __enter__(self) -> MujocoWorld:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
