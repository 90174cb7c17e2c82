"""The scene members of the MuJoCo world (a mixin of :class:`sdlrun.sim.mujoco.world.MujocoWorld`):
the grasp scene's bodies (static boxes, the textured book, free or fixed), their poses, the finger
coupling and contacts, what the robot touches, and the eye-in-hand RGB-D frame.

A MuJoCo model is compiled whole, so a body added after the world was built goes into the world's
MjSpec and the model is compiled again (``MjSpec.recompile``, which keeps the state of what was
there) before the next step, read or frame: a grasp trial's setup adds its dozen bodies for one
compilation. A body's handle is its MuJoCo body id: bodies added to the world body come after the
robot's in MuJoCo's depth-first order, so the id is known when the body is added (checked after
each compilation).
"""

from __future__ import annotations

import numpy as np

from sdlrun.core.geometry.frames import transform
from sdlrun.sim.mujoco.bodies import ROLLING_M, TORSIONAL_M, add_book, quat_wxyz
from sdlrun.sim.mujoco.camera import MujocoCamera
from sdlrun.sim.spec import FINGER_CONTACT_GAP_M, CameraSpec, Frame, Light

__all__ = ["SceneMembers"]


class SceneMembers:
    """Scene bodies, contacts and the camera; needs the world's ``_mj``, ``_ms``, ``model``, ``data``,
    ``_pending`` (a compilation due), ``_robot_root`` and ``_sync()``."""

    # --- bodies --------------------------------------------------------------------------------
    def _new_body(self, T_W: np.ndarray, name: str):
        handle = self._next_body
        self._next_body += 1
        self._pending = True
        self.body_names[handle] = name
        return handle, self._ms.worldbody.add_body(name=f"scene{handle}", pos=np.asarray(T_W[:3, 3], float).tolist(),
                                                   quat=quat_wxyz(T_W[:3, :3]))

    def add_box(self, half_m, T_W: np.ndarray, rgba=(0.55, 0.35, 0.2, 1.0), name: str = "") -> int:
        """A static box (half extents ``half_m``, m) centred at ``T_W``; its handle."""
        handle, body = self._new_body(T_W, name or "box")
        body.add_geom(type=self._mj.mjtGeom.mjGEOM_BOX, size=[float(h) for h in half_m], rgba=list(rgba),
                      contype=self._SCENE, conaffinity=self._ROBOT | self._SCENE)
        return handle

    def add_book(self, size_m, T_W_book: np.ndarray, template: np.ndarray, mass_kg: float,
                 friction: float | None = None, name: str = "book") -> int:
        """The textured book (centre at ``T_W_book``): free with ``mass_kg`` > 0, else fixed; its handle."""
        handle, body = self._new_body(T_W_book, name)
        if mass_kg > 0:
            body.add_freejoint()
        add_book(self._mj, self._ms, body, f"scene{handle}", size_m, template,
                 collide=(self._SCENE, self._ROBOT | self._SCENE), mass_kg=mass_kg, friction=friction)
        return handle

    def body_pose_world(self, body: int) -> np.ndarray:
        """T_W_body (4, 4) of a scene body now."""
        self._sync()
        self._mj.mj_kinematics(self.model, self.data)
        return transform(self.data.xmat[body].reshape(3, 3).copy(), self.data.xpos[body].copy())

    # --- the gripper ---------------------------------------------------------------------------
    def set_finger_friction(self, friction: float) -> None:
        """The fingers' sliding friction coefficient (condim 4, as the book's)."""
        for g in self._finger_geoms_spec():
            g.friction = [float(friction), TORSIONAL_M, ROLLING_M]
            g.condim = 4
        self._pending = True

    def couple_fingers(self) -> None:
        """q_left = q_right (a joint equality), so the fingers close symmetrically about the TCP."""
        self._coupled = True
        self._pending = True

    def finger_contacts(self, body: int) -> tuple[int, int]:
        """Contacts (gap ≤ FINGER_CONTACT_GAP_M) between each finger and a scene body after the last step."""
        self._sync()
        m, d = self.model, self.data
        counts = [0, 0]
        for c in d.contact[: d.ncon]:
            b1, b2 = int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])
            for i, f in enumerate(self._finger_bodies):
                if {b1, b2} == {f, body} and c.dist <= FINGER_CONTACT_GAP_M:
                    counts[i] += 1
        return counts[0], counts[1]

    # --- contacts ------------------------------------------------------------------------------
    def name_body(self, body: int, name: str) -> None:
        """Name a scene body (its handle) for :meth:`touching`."""
        self.body_names[int(body)] = str(name)

    def touching(self) -> list[str]:
        self._sync()
        m, d = self.model, self.data
        root = m.body_rootid
        out = set()
        for c in d.contact[: d.ncon]:
            for mine, other in ((c.geom1, c.geom2), (c.geom2, c.geom1)):
                b_mine, b_other = int(m.geom_bodyid[mine]), int(m.geom_bodyid[other])
                if root[b_mine] == self._robot_root and root[b_other] != self._robot_root:
                    out.add(self._static_names.get(int(other), f"geom {int(other)}") if b_other == 0
                            else self.body_names.get(b_other, f"body {b_other}"))
        return sorted(out)

    # --- the camera ----------------------------------------------------------------------------
    def render(self, spec: CameraSpec, T_W_cam: np.ndarray, rng: np.random.Generator | None = None,
               light: Light | None = None) -> Frame:
        """The RGB-D frame of a camera at ``T_W_cam`` (OpenCV convention), as in every kit."""
        self._sync()
        if self._camera is None or self._camera.spec != spec:
            if self._camera is not None:
                self._camera.close()
            self._camera = MujocoCamera(self._mj, self.model, spec)
        return self._camera.render(self.data, T_W_cam, rng, light)
