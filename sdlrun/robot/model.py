"""Pinocchio kinematics and dynamics of the UR5e arm (fingers locked), base frame = ``base_link``.

Model vs data as in pinocchio: :class:`ArmModel` owns both; every query passes q (rad, shape (6,))
explicitly. Jacobians are ``LOCAL_WORLD_ALIGNED``: the twist [v; ω] of the frame origin expressed in
base-frame axes, so v = J[:3] q̇ is the velocity of the TCP point in the base frame.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from sdlrun.core.constants import GRAVITY_WORLD_M_S2
from sdlrun.robot.ur5e import ARM_JOINTS, DISTAL_LINKS, FINGER_JOINTS, SENSOR_LINK, TCP_LINK, TOOL0_LINK


@dataclass
class KinState:
    """Everything the control loop needs at one configuration (base frame)."""

    p_base_tcp: np.ndarray  # (3,) m
    R_base_tcp: np.ndarray  # (3, 3)
    J_tcp: np.ndarray  # (6, 6) LOCAL_WORLD_ALIGNED, rows [v; ω]
    M: np.ndarray  # (6, 6) joint-space inertia, kg m^2: upper triangle (crba's), symmetric by definition
    nle: np.ndarray  # (6,) Coriolis + centrifugal + gravity torque, N m
    R_base_sensor: np.ndarray  # (3, 3) flange (F/T sensor) orientation
    Jv_com: np.ndarray  # (3, 6) linear Jacobian of the distal COM (mass beyond the sensor)


class ArmModel:
    """Reduced pinocchio model of the six arm joints from the sdlrun robot URDF."""

    def __init__(self, urdf: Path, gravity_m_s2: tuple[float, float, float] = GRAVITY_WORLD_M_S2):
        full = pin.buildModelFromUrdf(str(urdf))
        lock = [full.getJointId(n) for n in FINGER_JOINTS if full.existJointName(n)]
        self.model = pin.buildReducedModel(full, lock, pin.neutral(full))
        self.model.gravity.linear = np.asarray(gravity_m_s2, dtype=float)
        self.data = self.model.createData()
        names = [self.model.names[i] for i in range(1, self.model.njoints)]
        if tuple(names) != ARM_JOINTS:
            raise ValueError(f"unexpected joint order {names}")
        self.tcp_id = self.model.getFrameId(TCP_LINK)
        self.tool0_id = self.model.getFrameId(TOOL0_LINK)
        self.sensor_id = self.model.getFrameId(SENSOR_LINK)
        self.lower = self.model.lowerPositionLimit.copy()
        self.upper = self.model.upperPositionLimit.copy()
        self._world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        self.distal_mass_kg, self.p_flange_com = self._distal_inertia(full, urdf)
        flange = self.model.frames[self.sensor_id]
        self.com_id = self.model.addFrame(
            pin.Frame("distal_com", flange.parentJoint, self.sensor_id,
                      flange.placement * pin.SE3(np.eye(3), self.p_flange_com), pin.FrameType.OP_FRAME))
        self.data = self.model.createData()

    def _distal_inertia(self, full, urdf: Path) -> tuple[float, np.ndarray]:
        """Mass (kg) and COM (flange frame, m) of the links beyond the wrist F/T sensor.

        Read from the URDF's ``<inertial>`` elements and placed with the full model's link
        frames (fingers at their neutral, closed position).
        """
        fdata = full.createData()
        pin.framesForwardKinematics(full, fdata, pin.neutral(full))
        oMs = fdata.oMf[full.getFrameId(SENSOR_LINK)]
        root = ET.parse(urdf).getroot()
        mass, moment = 0.0, np.zeros(3)
        for link in root.iter("link"):
            name = link.get("name")
            inertial = link.find("inertial")
            if name not in DISTAL_LINKS or inertial is None:
                continue
            m = float(inertial.find("mass").get("value"))
            origin = inertial.find("origin")
            xyz = np.array([float(v) for v in origin.get("xyz").split()]) if origin is not None else np.zeros(3)
            oMl = fdata.oMf[full.getFrameId(name)]
            mass += m
            moment += m * oMs.actInv(oMl.act(xyz))
        return mass, moment / mass

    def state(self, q: np.ndarray, qd: np.ndarray) -> KinState:
        """FK, Jacobians, M(q) and nle(q, q̇) in one pass (one computeJointJacobians call).

        The arrays are views into pinocchio's data: valid until the next call.
        """
        m, d = self.model, self.data
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacement(m, d, self.tcp_id)
        pin.updateFramePlacement(m, d, self.sensor_id)
        J = pin.getFrameJacobian(m, d, self.tcp_id, self._world)
        Jc = pin.getFrameJacobian(m, d, self.com_id, self._world)[:3]
        M = pin.crba(m, d, q)  # upper triangle only (the control kernel reads it so)
        nle = pin.nonLinearEffects(m, d, q, qd)
        oMf = d.oMf[self.tcp_id]
        return KinState(oMf.translation, oMf.rotation, J, M, nle, d.oMf[self.sensor_id].rotation, Jc)

    def fk(self, q: np.ndarray, frame: str = TCP_LINK) -> tuple[np.ndarray, np.ndarray]:
        """(p_base_frame (3,), R_base_frame (3, 3)) of a named frame."""
        fid = self.model.getFrameId(frame)
        pin.framesForwardKinematics(self.model, self.data, q)
        T = self.data.oMf[fid]
        return T.translation.copy(), T.rotation.copy()

    def T_tool0_frame(self, frame: str) -> np.ndarray:
        """T_tool0_frame (4×4) of a frame fixed to tool0 (``tool0``, ``tcp``): constant, from the model."""
        q = pin.neutral(self.model)
        p0, R0 = self.fk(q, TOOL0_LINK)
        p, R = self.fk(q, frame)
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R0.T @ R, R0.T @ (p - p0)
        return T

    def tcp_pose_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p_base_tcp (3,), R_base_tcp (3, 3), J_tcp (6, 6), LOCAL_WORLD_ALIGNED) from one kinematics
        pass (copies)."""
        m, d = self.model, self.data
        J = pin.computeFrameJacobian(m, d, q, self.tcp_id, self._world).copy()  # runs the joint FK
        oMf = pin.updateFramePlacement(m, d, self.tcp_id)
        return oMf.translation.copy(), oMf.rotation.copy(), J

    def jacobian(self, q: np.ndarray, frame: str = TCP_LINK) -> np.ndarray:
        fid = self.model.getFrameId(frame)
        return pin.computeFrameJacobian(self.model, self.data, q, fid, self._world).copy()
