"""The scene of ``evaluate-vision``: the target book and a distractor book (another cover) in an
empty world, swapped for negative frames, and a dark occluding bar (a finger) in front of the cover.
Owns every engine call of that evaluation, so the task reads poses and renders only.

Frames: world W; the books stand at ``BOOK_POSITION_W_M`` with yaw ``yaw_rad``; the book not shown
waits at ``PARKED_POSITION_W_M``, 5 m to the side, outside every camera's view.
"""

from __future__ import annotations

import numpy as np

from sdlrun.core.geometry.frames import rot_z, transform
from sdlrun.sim.bullet.book import add_book
from sdlrun.sim.bullet.camera import render
from sdlrun.sim.bullet.native import pb
from sdlrun.sim.cover import T_W_cover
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

__all__ = ["VisionScene"]

class VisionScene:
    """A private DIRECT client with the target and distractor books (size_m (3,) m, cover images)."""

    def __init__(self, size_m, yaw_rad: float, target_cover: np.ndarray, distractor_cover: np.ndarray):
        self.cid = pb.connect(pb.DIRECT)
        self.size_m = tuple(size_m)
        self.T_W_book = transform(rot_z(yaw_rad), np.asarray(BOOK_POSITION_W_M, float))
        self.T_W_cover = T_W_cover(self.T_W_book, self.size_m)
        self._q_book = pb.getQuaternionFromEuler((0.0, 0.0, yaw_rad))
        self._target = add_book(self.cid, self.size_m, self.T_W_book, target_cover)
        self._distractor = add_book(self.cid, self.size_m, transform(np.eye(3), np.asarray(PARKED_POSITION_W_M)),
                                    distractor_cover)
        self._bar: int | None = None

    def show(self, target: bool) -> None:
        """Put the target book (or, for a negative frame, the distractor) in place; park the other."""
        place, away = list(BOOK_POSITION_W_M), list(PARKED_POSITION_W_M)
        pb.resetBasePositionAndOrientation(self._target, place if target else away, self._q_book,
                                           physicsClientId=self.cid)
        pb.resetBasePositionAndOrientation(self._distractor, away if target else place, self._q_book,
                                           physicsClientId=self.cid)

    def occlude(self, width_m: float, offset_m: float) -> None:
        """A dark vertical bar of ``width_m`` in front of the cover, ``offset_m`` along its width axis."""
        self.clear_occlusion()
        T = self.T_W_cover
        pos = T[:3, 3] + BAR_OFFSET_M * T[:3, 2] + offset_m * T[:3, 0]
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=[BAR_HALF_THICKNESS_M, width_m / 2,
                                                             BAR_HEIGHT_SHARE * self.size_m[2]],
                                   rgbaColor=list(BAR_RGBA), physicsClientId=self.cid)
        self._bar = pb.createMultiBody(0, -1, vis, pos.tolist(), self._q_book, physicsClientId=self.cid)

    def render(self, spec: CameraSpec, T_W_cam: np.ndarray, rng: np.random.Generator | None = None,
               light: Light | None = None) -> Frame:
        """An RGB-D frame from ``T_W_cam`` (OpenCV convention) by TinyRenderer."""
        return render(self.cid, spec, T_W_cam, rng, light)

    def clear_occlusion(self) -> None:
        if self._bar is not None:
            pb.removeBody(self._bar, physicsClientId=self.cid)
            self._bar = None

    def close(self) -> None:
        if pb.isConnected(self.cid):
            pb.disconnect(self.cid)

    def __enter__(self) -> VisionScene:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
