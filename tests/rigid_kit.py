"""A third engine in one small package: the arm as a rigid multibody, integrated by pinocchio's
articulated-body algorithm (no contacts, no scene, no camera: enough for ``task: hold``).

It shows what an engine kit is: a world that implements :class:`sdlrun.sim.protocol.WorldLike` and
a ``KIT`` (:class:`sdlrun.sim.engines.EngineKit`); registering it is one line::

    register(EngineEntry(name="rigid", kit="tests.rigid_kit", package="pin"))

Dynamics, in the base frame B (semi-implicit Euler with the world's step h):

    q̈ = ABA(q, q̇, τ + J_tcpᵀ [F_ext; 0] − D q̇),   q̇⁺ = q̇ + h q̈,   q⁺ = q + h q̇⁺

with D the joints' viscous damping (``WorldSpec.joint_damping_Nms``). The wrist F/T reading is
Newton on the mass m beyond the flange, whose centre of mass accelerates at a_c:
r = R_B_Sᵀ (m a_c − m g_B − F_ext) (the force the wrist exerts on it, sensor frame), a_c from the
change of J_com q̇ over the step.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from sdlrun.core.constants import GRAVITY_WORLD_M_S2
from sdlrun.core.geometry.frames import rot_z, transform
from sdlrun.robot.description import build_robot_urdf
from sdlrun.robot.model import ArmModel
from sdlrun.sim.engines import EngineKit
from sdlrun.sim.spec import ArmReading, WorldSpec
from sdlrun.sim.workcell import table_top_z_world_m

__all__ = ["KIT", "RigidWorld"]


class RigidWorld:
    """The arm alone, stepped by pinocchio's forward dynamics (the members ``task: hold`` uses; the
    scene, contact and camera members say they are not here)."""

    def __init__(self, spec: WorldSpec, urdf: Path | None = None):
        self.spec = spec
        self.urdf = urdf or build_robot_urdf(spec.gripper)
        self.arm = ArmModel(self.urdf)
        bx, by, bz = spec.base_position_m
        self.T_W_B = transform(rot_z(spec.base_yaw_rad), np.array([bx, by, bz + spec.mount_height_m]))
        self.R_W_B = self.T_W_B[:3, :3]
        self.table_top_z_world_m = table_top_z_world_m()
        self.static_boxes: list = []
        self._g_B = self.R_W_B.T @ np.asarray(GRAVITY_WORLD_M_S2)
        self._damping = np.asarray(spec.joint_damping_Nms, float)
        self.reset_arm(np.asarray(spec.start_joints_rad, float))

    # --- state ---------------------------------------------------------------------------------
    def reset_arm(self, q: np.ndarray) -> None:
        self.q, self.qd = np.array(q, float), np.zeros(6)
        self._tau, self._f_tcp = np.zeros(6), None
        self._ft = np.zeros(6)
        self._vc = self._sense(np.zeros(3), np.zeros(3), 1.0)

    def read_arm(self) -> ArmReading:
        return ArmReading(self.q.copy(), self.qd.copy(), self._ft.copy())

    def tcp_pose_base(self) -> tuple[np.ndarray, np.ndarray]:
        return self.arm.fk(self.q)

    # --- actuation -------------------------------------------------------------------------------
    def set_torque_mode(self) -> None:
        pass

    def command_torques(self, tau_Nm: np.ndarray) -> None:
        self._tau = np.asarray(tau_Nm, float)

    def command_velocities(self, qd_rad_s: np.ndarray, max_torque_Nm: np.ndarray) -> None:
        raise NotImplementedError("the rigid engine has no velocity servo (controller.mode: pid only)")

    def apply_tcp_force_local(self, f_tcp_N: np.ndarray) -> None:
        self._f_tcp = np.asarray(f_tcp_N, float)

    def hold_fingers(self, opening_m: float, force_N: float = 100.0) -> None:
        pass  # the fingers are locked in the model

    # --- time ------------------------------------------------------------------------------------
    def step(self) -> None:
        h = self.spec.dt_s
        p, R, J = self.arm.tcp_pose_jacobian(self.q)
        f_B = np.zeros(3) if self._f_tcp is None else R @ self._f_tcp
        tau = self._tau + J[:3].T @ f_B - self._damping * self.qd
        qdd = pin.aba(self.arm.model, self.arm.data, self.q, self.qd, tau)
        self.qd = self.qd + h * qdd
        self.q = self.q + h * self.qd
        self._vc = self._sense(self._vc, f_B, h)
        self._tau, self._f_tcp = np.zeros(6), None  # cleared after every step, as in every engine

    def _sense(self, vc_before: np.ndarray, f_ext_B: np.ndarray, h: float) -> np.ndarray:
        """The wrist reading after a step of h (s) into ``_ft``, from one kinematics pass:
        r = R_B_Sᵀ (m a_c − m g_B − F_ext), a_c = (v_c − v_c,before) / h; returns v_c (m/s)."""
        kin = self.arm.state(self.q, self.qd)
        vc = kin.Jv_com @ self.qd
        m = self.arm.distal_mass_kg
        self._ft[:3] = kin.R_base_sensor.T @ (m * (vc - vc_before) / h - m * self._g_B - f_ext_B)
        return vc

    # --- what this engine does not have -----------------------------------------------------------
    def _absent(self, what: str):
        raise NotImplementedError(f"the rigid engine has no {what} (task: hold only)")

    def add_surface(self, spec) -> None:
        self._absent("contact surface")

    def surface_force_N(self) -> float:
        return 0.0

    def add_box(self, half_m, T_W, rgba=(0.55, 0.35, 0.2, 1.0), name: str = "") -> int:
        self._absent("scene bodies")

    def add_book(self, size_m, T_W_book, template, mass_kg, friction=None, name: str = "book") -> int:
        self._absent("scene bodies")

    def body_pose_world(self, body: int) -> np.ndarray:
        self._absent("scene bodies")

    def set_finger_friction(self, friction: float) -> None:
        pass

    def couple_fingers(self) -> None:
        pass

    def finger_contacts(self, body: int) -> tuple[int, int]:
        return 0, 0

    def render(self, spec, T_W_cam, rng=None, light=None):
        self._absent("camera")

    def name_body(self, body: int, name: str) -> None:
        pass

    def touching(self) -> list[str]:
        return []

    def close(self) -> None:
        pass

    def __enter__(self) -> RigidWorld:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


KIT = EngineKit(open_world=RigidWorld)
