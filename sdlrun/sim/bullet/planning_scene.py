"""The planning scene's collision checks in PyBullet: a second DIRECT client, so planning never disturbs the
simulated world. Everything here is in the robot base frame B (the client's world frame is B).

A configuration q is valid when, after ``performCollisionDetection``, no robot link penetrates an
obstacle box (table, mount, floor, holder, book) grown by ``margin_m`` on every side, and no pair of
robot links that can collide (all pairs except parent/child, the gripper on wrist 3, and the two
fingers, which touch when closed) penetrates. The margin is built into the geometry because
Bullet's box–box test reports penetrations only, not positive distances (a distance threshold
silently does nothing for the gripper's boxes). ``exact()`` swaps in the boxes at their true size
(for the final re-check of a path).
Link geometry is the URDF's collision geometry (UR5e convex meshes, gripper boxes); fingers are
set to the open stroke. Checks are counted (``checks``) for the planner statistics.
"""

from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path

import numpy as np

from sdlrun.core.geometry.frames import quat_xyzw_from_wxyz
from sdlrun.core.geometry.planar_pose import quaternion_wxyz
from sdlrun.planning.scene import Box
from sdlrun.robot.ur5e import ARM_JOINTS, FINGER_JOINTS
from sdlrun.sim.bullet.native import pb
from sdlrun.sim.bullet.tuples import CONTACT_DISTANCE, contact_points, joint_info

#: link pairs that always touch by construction (names), excluded from self-collision
ALWAYS_TOUCHING = (("wrist_3_link", "gripper_body"), ("finger_left", "finger_right"))
PARK_Z_M = -100.0  # where the unused set of obstacle boxes waits


class BulletCollisionScene:
    """Robot + static boxes on a private DIRECT client; ``valid(q)`` is the OMPL validity checker."""

    def __init__(self, urdf: Path, boxes: list[Box], margin_m: float = 0.01, finger_opening_m: float = 0.05):
        self.cid = pb.connect(pb.DIRECT)
        c = self.cid
        self.margin = float(margin_m)
        flags = pb.URDF_USE_SELF_COLLISION | pb.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
        self.robot = pb.loadURDF(str(urdf), [0, 0, 0], [0, 0, 0, 1], useFixedBase=True, flags=flags,
                                 physicsClientId=c)
        names = {}
        for j in range(pb.getNumJoints(self.robot, physicsClientId=c)):
            info = joint_info(pb.getJointInfo(self.robot, j, physicsClientId=c))
            names[info.joint_name] = j
            names[info.link_name] = j  # link index == joint index
        self.link_names = {v: k for k, v in names.items() if not k.endswith("joint") and "-" not in k}
        self.arm = [names[n] for n in ARM_JOINTS]
        for n in FINGER_JOINTS:
            pb.resetJointState(self.robot, names[n], finger_opening_m / 2, physicsClientId=c)
        for a, b in ALWAYS_TOUCHING:
            pb.setCollisionFilterPair(self.robot, self.robot, names[a], names[b], 0, physicsClientId=c)
        self.boxes: dict[int, str] = {}
        self._sets: dict[bool, list[tuple[int, list[float], list[float]]]] = {False: [], True: []}
        for exact in (False, True):
            grow = 0.0 if exact else self.margin
            for box in boxes:
                half = [h + grow for h in box.half_extents_m]
                col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
                q = quat_xyzw_from_wxyz(quaternion_wxyz(box.T_B_box[:3, :3])).tolist()
                pos = box.T_B_box[:3, 3].tolist()
                bid = pb.createMultiBody(0, col, -1, [0, 0, PARK_Z_M] if exact else pos, q, physicsClientId=c)
                self.boxes[bid] = box.name
                self._sets[exact].append((bid, pos, q))
                if box.name == "mount":  # the robot's base stands in it
                    for link in (-1, 0, 1):
                        pb.setCollisionFilterPair(self.robot, bid, link, -1, 0, physicsClientId=c)
        self._exact = False
        self.checks = 0
        #: an extra validity test of q (e.g. :class:`~sdlrun.planning.singularity.SingularFloor`); None: none
        self.guard = None

    def set_q(self, q) -> None:
        pb.resetJointStatesMultiDof(self.robot, self.arm, [[float(v)] for v in q], physicsClientId=self.cid)

    def _place(self, exact: bool) -> None:
        for e in (not exact, exact):
            for bid, pos, q in self._sets[e]:
                p = pos if e == exact else [pos[0], pos[1], PARK_Z_M]
                pb.resetBasePositionAndOrientation(bid, p, q, physicsClientId=self.cid)
        self._exact = exact

    @contextmanager
    def exact(self):
        """Within the block, obstacles have their true size (no margin)."""
        self._place(True)
        try:
            yield self
        finally:
            self._place(False)

    def collisions(self, q) -> list[tuple[str, str, float]]:
        """Every penetrating (link, other, distance m) pair at q (empty: q is valid); a state the
        ``guard`` rejects reports ("arm", "guard", 0.0)."""
        self.checks += 1
        if self.guard is not None and not self.guard(q):
            return [("arm", "guard", 0.0)]
        self.set_q(q)
        pb.performCollisionDetection(physicsClientId=self.cid)
        name, points = self.link_names, pb.getContactPoints(bodyA=self.robot, physicsClientId=self.cid)

        def other(p) -> str:
            if p.body_b == self.robot:
                return name.get(p.link_b, str(p.link_b))
            return self.boxes.get(p.body_b, str(p.body_b))

        return [(name.get(p.link_a, str(p.link_a)), other(p), p.distance_m) for p in contact_points(points)
                if p.distance_m < 0.0]

    def valid(self, q, guarded: bool = True) -> bool:
        """True when q is collision-free (with the margin unless inside ``exact()``) and passes the
        ``guard``, if any (``guarded=False``: a caller that has applied the guard itself)."""
        self.checks += 1
        if guarded and self.guard is not None and not self.guard(q):
            return False
        self.set_q(q)
        pb.performCollisionDetection(physicsClientId=self.cid)
        for p in pb.getContactPoints(bodyA=self.robot, physicsClientId=self.cid):
            if p[CONTACT_DISTANCE] < 0.0:  # hot: ~10k checks/s, no tuple per point
                return False
        return True

    def clearance_m(self, waypoints: np.ndarray, resolution_rad: float, max_m: float = 0.5) -> float:
        """The path's clearance: the least distance (m) between the robot and any obstacle at its true
        size (the mount the base stands in and the floor left out), over the states on the segments
        through ``waypoints`` at ≤ ``resolution_rad`` (max-norm) spacing; ``max_m`` when nothing is
        nearer; negative when a state penetrates."""
        skip = {"mount", "floor"}
        best = float(max_m)
        with self.exact():
            ids = [bid for bid, _, _ in self._sets[True] if self.boxes[bid] not in skip]
            for q0, q1 in zip(waypoints[:-1], waypoints[1:], strict=True):
                n = max(1, int(np.ceil(np.max(np.abs(q1 - q0)) / resolution_rad)))
                for i in range(n + 1):
                    self.set_q(q0 + (q1 - q0) * (i / n))
                    for bid in ids:
                        for p in pb.getClosestPoints(self.robot, bid, best, physicsClientId=self.cid):
                            best = min(best, float(p[CONTACT_DISTANCE]))
        return best

    def first_invalid(self, waypoints: np.ndarray, resolution_rad: float) -> np.ndarray | None:
        """The first state, on the straight segments through ``waypoints`` interpolated at ≤ resolution_rad
        (max-norm) spacing, that is in collision (None: the whole path is free)."""
        for q0, q1 in zip(waypoints[:-1], waypoints[1:], strict=True):
            n = max(1, int(np.ceil(np.max(np.abs(q1 - q0)) / resolution_rad)))
            for i in range(n + 1):
                q = q0 + (q1 - q0) * (i / n)
                if not self.valid(q):
                    return q
        return None

    def close(self) -> None:
        if pb.isConnected(self.cid):
            pb.disconnect(self.cid)

    def __enter__(self) -> BulletCollisionScene:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

