"""The scene members of the PyBullet world (a mixin of :class:`sdlrun.sim.bullet.world.World`): the grasp
scene's bodies (static boxes, the textured book, free or fixed), their poses, the finger coupling
and contacts, and the eye-in-hand RGB-D frame (TinyRenderer). A body's handle is its PyBullet body
id. The MuJoCo world has the same members (:mod:`sdlrun.sim.mujoco.scene`).
"""

from __future__ import annotations

import numpy as np

from sdlrun.core.geometry.frames import quat_to_matrix, quat_wxyz_from_xyzw, quat_xyzw_from_wxyz, transform
from sdlrun.core.geometry.planar_pose import quaternion_wxyz
from sdlrun.sim.bullet import book as book_body
from sdlrun.sim.bullet.camera import render as tiny_render
from sdlrun.sim.bullet.native import pb
from sdlrun.sim.bullet.tuples import contact_points
from sdlrun.sim.spec import FINGER_CONTACT_GAP_M, CameraSpec, Frame, Light

__all__ = ["BulletSceneMembers"]


class BulletSceneMembers:
    """Needs the world's ``cid``, ``robot``, ``finger_idx`` and ``name_body``."""

    def add_box(self, half_m, T_W: np.ndarray, rgba=(0.55, 0.35, 0.2, 1.0), name: str = "") -> int:
        """A static box (half extents ``half_m``, m) centred at ``T_W``; its handle."""
        c, half = self.cid, [float(h) for h in half_m]
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=list(rgba), physicsClientId=c)
        q = quat_xyzw_from_wxyz(quaternion_wxyz(T_W[:3, :3]))
        body = pb.createMultiBody(0, col, vis, T_W[:3, 3].tolist(), q.tolist(), physicsClientId=c)
        if name:
            self.name_body(body, name)
        return body

    def add_book(self, size_m, T_W_book: np.ndarray, template: np.ndarray, mass_kg: float,
                 friction: float | None = None, name: str = "book") -> int:
        """The textured book (centre at ``T_W_book``): free with ``mass_kg`` > 0, else fixed; its handle."""
        body = book_body.add_book(self.cid, tuple(size_m), T_W_book, template, mass_kg)
        if friction is not None:
            pb.changeDynamics(body, -1, lateralFriction=friction, frictionAnchor=1, physicsClientId=self.cid)
        self.name_body(body, name)
        return body

    def body_pose_world(self, body: int) -> np.ndarray:
        """T_W_body (4, 4) of a scene body now."""
        pos, q = pb.getBasePositionAndOrientation(body, physicsClientId=self.cid)
        return transform(quat_to_matrix(quat_wxyz_from_xyzw(q)), np.asarray(pos, float))

    def set_finger_friction(self, friction: float) -> None:
        for j in self.finger_idx:
            pb.changeDynamics(self.robot, j, lateralFriction=friction, frictionAnchor=1, physicsClientId=self.cid)

    def couple_fingers(self) -> None:
        """A JOINT_GEAR constraint q_left = q_right, so the fingers close symmetrically about the TCP
        (two independently force-controlled fingers let the book drift with them)."""
        c = self.cid
        left, right = self.finger_idx
        cid = pb.createConstraint(self.robot, left, self.robot, right, pb.JOINT_GEAR, [1, 0, 0], [0, 0, 0], [0, 0, 0],
                                  physicsClientId=c)
        pb.changeConstraint(cid, gearRatio=-1, maxForce=1000, erp=0.2, physicsClientId=c)

    def finger_contacts(self, body: int) -> tuple[int, int]:
        """Contacts (gap ≤ FINGER_CONTACT_GAP_M) between each finger and a scene body after the last step."""
        out = []
        for j in self.finger_idx:
            pts = contact_points(pb.getContactPoints(self.robot, body, j, -1, physicsClientId=self.cid))
            out.append(sum(1 for p in pts if p.distance_m <= FINGER_CONTACT_GAP_M))
        return out[0], out[1]

    def render(self, spec: CameraSpec, T_W_cam: np.ndarray, rng: np.random.Generator | None = None,
               light: Light | None = None) -> Frame:
        """The RGB-D frame of a camera at ``T_W_cam`` (OpenCV convention), by TinyRenderer."""
        return tiny_render(self.cid, spec, T_W_cam, rng, light)
