"""PyBullet's tuples read by name. PyBullet returns plain tuples (``getJointInfo``, ``getContactPoints``,
``getClosestPoints``, ``getLinkState``, ``getJointStates``); every index into one is written here
once, with its meaning, and the rest of sdlrun reads the fields by name.

Indices from the PyBullet Quickstart Guide (getJointInfo: 0 jointIndex, 1 jointName, 12 linkName;
getContactPoints/getClosestPoints: 1 bodyUniqueIdA, 2 bodyUniqueIdB, 3 linkIndexA, 4 linkIndexB,
5 positionOnA, 6 positionOnB, 7 contactNormalOnB, 8 contactDistance, 9 normalForce; getLinkState:
4 worldLinkFramePosition, 5 worldLinkFrameOrientation (xyzw); getJointStates: 0 position,
1 velocity, 2 reaction forces [Fx, Fy, Fz, Mx, My, Mz], 3 applied motor torque).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["CONTACT_DISTANCE", "JOINT_POSITION", "JOINT_REACTION", "JOINT_VELOCITY", "ContactPoint", "JointInfo",
           "contact_points", "joint_info", "joint_state", "link_frame"]

#: indices for the hot loops, where building a named tuple per entry would cost (collision checks,
#: the control period's joint read): contactDistance of a contact point, and a joint state's fields
CONTACT_DISTANCE = 8
JOINT_POSITION, JOINT_VELOCITY, JOINT_REACTION = 0, 1, 2


class JointInfo(NamedTuple):
    """The fields of ``getJointInfo`` sdlrun reads (a link's index equals its joint's)."""

    index: int
    joint_name: str
    link_name: str


def joint_info(raw: tuple) -> JointInfo:
    return JointInfo(int(raw[0]), raw[1].decode(), raw[12].decode())


class ContactPoint(NamedTuple):
    """One entry of ``getContactPoints``/``getClosestPoints``; ``distance_m`` < 0 is penetration
    (closest-point lists include positive distances)."""

    body_a: int
    body_b: int
    link_a: int
    link_b: int
    distance_m: float
    normal_force_N: float


def contact_points(raw: tuple | list | None) -> list[ContactPoint]:
    return [ContactPoint(int(p[1]), int(p[2]), int(p[3]), int(p[4]), float(p[8]), float(p[9])) for p in raw or ()]


def link_frame(raw: tuple) -> tuple[np.ndarray, tuple[float, float, float, float]]:
    """(position (3,) m, orientation quaternion xyzw) of a link's URDF frame, world, from ``getLinkState``."""
    return np.asarray(raw[4], float), raw[5]


class JointState(NamedTuple):
    position: float
    velocity: float
    reaction: tuple[float, ...]  # [Fx, Fy, Fz, Mx, My, Mz], the joint's F/T sensor when enabled
    motor_torque_Nm: float


def joint_state(raw: tuple) -> JointState:
    return JointState(float(raw[0]), float(raw[1]), tuple(raw[2]), float(raw[3]))
