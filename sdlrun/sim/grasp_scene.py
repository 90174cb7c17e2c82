"""The grasp scene in the simulated world: the holder and the textured book on the table, the
coupled parallel gripper, and the physics-based grasp judgement.

Frames: T_W_* in PyBullet's world, T_B_* in the robot base frame (T_W_B from :class:`World`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdlrun.core.frames import inverse, quat_to_matrix, quat_wxyz_from_xyzw, quat_xyzw_from_wxyz, transform
from sdlrun.core.grasp import HolderGeometry, book_centre_in_holder, holder_boxes
from sdlrun.core.planar_pose import quaternion_wxyz
from sdlrun.sim.book import add_book
from sdlrun.sim.bullet import contact_points
from sdlrun.sim.native import pb
from sdlrun.sim.world import World


@dataclass
class BookScene:
    book: int
    holder: list[int]
    T_W_holder: np.ndarray
    size_m: tuple[float, float, float]


def add_book_in_holder(world: World, T_W_holder: np.ndarray, size_m, template: np.ndarray, mass_kg: float,
                       friction: float, geometry: HolderGeometry = HolderGeometry()) -> BookScene:
    """Static holder boxes at T_W_holder (plate bottom on the table) and the dynamic book in it."""
    c = world.cid
    ids = []
    for _, half, centre in holder_boxes(size_m, geometry):
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half.tolist(), physicsClientId=c)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half.tolist(), rgbaColor=[0.45, 0.45, 0.5, 1],
                                   physicsClientId=c)
        p = T_W_holder[:3, :3] @ centre + T_W_holder[:3, 3]
        q = quat_xyzw_from_wxyz(quaternion_wxyz(T_W_holder[:3, :3]))
        ids.append(pb.createMultiBody(0, col, vis, p.tolist(), q.tolist(), physicsClientId=c))
    T_W_book = T_W_holder @ transform(np.eye(3), book_centre_in_holder(size_m, geometry) + [0, 0, 5e-4])
    book = add_book(c, size_m, T_W_book, template, mass_kg)
    world.name_body(book, "book")
    for i in ids:
        world.name_body(i, "holder")
    pb.changeDynamics(book, -1, lateralFriction=friction, frictionAnchor=1, physicsClientId=c)
    for j in world.finger_idx:
        pb.changeDynamics(world.robot, j, lateralFriction=friction, frictionAnchor=1, physicsClientId=c)
    return BookScene(book, ids, T_W_holder, tuple(size_m))


def book_pose_world(world: World, scene: BookScene) -> np.ndarray:
    pos, q = pb.getBasePositionAndOrientation(scene.book, physicsClientId=world.cid)
    return transform(quat_to_matrix(quat_wxyz_from_xyzw(q)), np.asarray(pos, float))


def book_pose_base(world: World, scene: BookScene) -> np.ndarray:
    return inverse(world.T_W_B) @ book_pose_world(world, scene)


def couple_fingers(world: World) -> int:
    """A JOINT_GEAR constraint q_left = q_right, so the fingers close symmetrically about the TCP
    (two independently force-controlled fingers let the book drift with them)."""
    c = world.cid
    left, right = world.finger_idx
    cid = pb.createConstraint(world.robot, left, world.robot, right, pb.JOINT_GEAR, [1, 0, 0], [0, 0, 0], [0, 0, 0],
                              physicsClientId=c)
    pb.changeConstraint(cid, gearRatio=-1, maxForce=1000, erp=0.2, physicsClientId=c)
    return cid


def finger_contacts(world: World, scene: BookScene) -> tuple[int, int]:
    """Number of contact points (penetration ≤ 0.5 mm gap) between each finger and the book."""
    c = world.cid
    out = []
    for j in world.finger_idx:
        pts = contact_points(pb.getContactPoints(world.robot, scene.book, j, -1, physicsClientId=c))
        out.append(sum(1 for p in pts if p.distance_m <= 5e-4))
    return out[0], out[1]
