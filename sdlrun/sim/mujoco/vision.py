"""The ``evaluate-vision`` scene rendered by MuJoCo (``camera.renderer: mujoco``; EGL on the CPU): the
same target and distractor books, poses, occluding bar, viewpoints and lights as
:class:`sdlrun.sim.bullet.vision.VisionScene`, behind the same members (``show``, ``occlude``,
``clear_occlusion``, ``render``, ``T_W_cover``).

Each book is a mocap body (drawn only). Rendering: :class:`sdlrun.sim.mujoco.camera.MujocoCamera`;
the books: :func:`sdlrun.sim.mujoco.bodies.add_book`.
"""

from __future__ import annotations

import numpy as np

from sdlrun.core.geometry.frames import rot_z, transform
from sdlrun.sim.cover import T_W_cover
from sdlrun.sim.mujoco.bodies import add_book, quat_z
from sdlrun.sim.mujoco.camera import MujocoCamera, add_camera
from sdlrun.sim.mujoco.importer import mujoco as import_mujoco
from sdlrun.sim.spec import (
    BAR_HALF_THICKNESS_M,
    BAR_HEIGHT_SHARE,
    BAR_OFFSET_M,
    BAR_RGBA,
    BOOK_POSITION_W_M,
    PARKED_POSITION_W_M,
    CameraSpec,
    Frame,
    Light,
)

__all__ = ["MujocoVisionScene"]


class MujocoVisionScene:
    """A MuJoCo model with the two books, the bar and one camera; a renderer of the camera's size."""

    def __init__(self, size_m, yaw_rad: float, target_cover: np.ndarray, distractor_cover: np.ndarray,
                 spec: CameraSpec):
        mujoco = import_mujoco()
        self._mj = mujoco
        self.size_m = tuple(float(s) for s in size_m)
        self.T_W_book = transform(rot_z(yaw_rad), np.asarray(BOOK_POSITION_W_M, float))
        self.T_W_cover = T_W_cover(self.T_W_book, self.size_m)
        self._quat = quat_z(yaw_rad)
        ms = mujoco.MjSpec()
        add_camera(mujoco, ms)
        self._books = [self._add_book(ms, f"book{i}", img) for i, img in enumerate((target_cover, distractor_cover))]
        self._bar = ms.worldbody.add_geom(name="bar", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.005, 0.01, 0.01],
                                          pos=list(PARKED_POSITION_W_M), rgba=list(BAR_RGBA), contype=0,
                                          conaffinity=0)
        self.model = ms.compile()
        self.data = mujoco.MjData(self.model)
        self._bar_id = self.model.geom("bar").id
        self._mocap = [int(self.model.body_mocapid[self.model.body(f"book{i}").id]) for i in range(2)]
        self._camera = MujocoCamera(mujoco, self.model, spec)
        self.spec = spec
        self.show(True)

    def _add_book(self, ms, name: str, cover: np.ndarray):
        """A mocap body with the book's geoms (drawn only)."""
        body = ms.worldbody.add_body(name=name, mocap=True, pos=list(PARKED_POSITION_W_M), quat=self._quat)
        add_book(self._mj, ms, body, name, self.size_m, cover)
        return body

    def show(self, target: bool) -> None:
        """Put the target book (or, for a negative frame, the distractor) in place; park the other."""
        shown, parked = (0, 1) if target else (1, 0)
        self.data.mocap_pos[self._mocap[shown]] = BOOK_POSITION_W_M
        self.data.mocap_pos[self._mocap[parked]] = PARKED_POSITION_W_M
        for i in (shown, parked):
            self.data.mocap_quat[self._mocap[i]] = self._quat

    def occlude(self, width_m: float, offset_m: float) -> None:
        """A dark vertical bar of ``width_m`` in front of the cover, ``offset_m`` along its width axis."""
        T = self.T_W_cover
        m = self.model
        m.geom_pos[self._bar_id] = T[:3, 3] + BAR_OFFSET_M * T[:3, 2] + offset_m * T[:3, 0]
        m.geom_quat[self._bar_id] = self._quat
        m.geom_size[self._bar_id] = [BAR_HALF_THICKNESS_M, width_m / 2, BAR_HEIGHT_SHARE * self.size_m[2]]

    def clear_occlusion(self) -> None:
        self.model.geom_pos[self._bar_id] = PARKED_POSITION_W_M

    def render(self, spec: CameraSpec, T_W_cam: np.ndarray, rng: np.random.Generator | None = None,
               light: Light | None = None) -> Frame:
        """An RGB-D frame from ``T_W_cam`` (OpenCV convention); ``spec`` must be the scene's own."""
        return self._camera.render(self.data, T_W_cam, rng, light)

    def close(self) -> None:
        self._camera.close()
    def __enter__(self) -> MujocoVisionScene:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
