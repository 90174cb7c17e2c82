"""The textured book: a mesh box (PyBullet ignores textures on GEOM_BOX) with a photograph on it.

Book frame O_book: x through the thickness, y across the width, z up; the cover is the −x face
(facing a viewer on the −x side). ``pybullet_data/cube.obj`` spans ±0.5 (meshScale = full size) and
puts the whole texture on every face, rotated 90° counter-clockwise on the −x face: the image is
rotated clockwise before it is saved as the texture (checked by a test with an asymmetric image).

Cover frame (the pose vision estimates): origin at the cover centre, i = −y_book (right as seen
from the front), j = +z_book (up), k = i × j = −x_book (out of the cover, toward the viewer).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import cv2
import numpy as np
import pybullet_data

from sdlrun.cache import cache_dir, write_cached
from sdlrun.core.geometry.frames import quat_xyzw_from_wxyz
from sdlrun.core.geometry.planar_pose import quaternion_wxyz
from sdlrun.sim.bullet.native import pb

_TEXTURES: dict[int, Path] = {}  # id(template) → its texture file, for the cached templates


def _texture_file(template: np.ndarray) -> Path:
    if not template.flags.writeable and id(template) in _TEXTURES:
        return _TEXTURES[id(template)]
    digest = hashlib.sha1(template.tobytes()).hexdigest()[:12]
    out = cache_dir() / f"cover_{digest}.png"
    if not out.exists():
        rotated = cv2.rotate(template, cv2.ROTATE_90_CLOCKWISE)
        ok, png = cv2.imencode(".png", cv2.cvtColor(rotated, cv2.COLOR_RGB2BGR))
        if not ok:
            raise RuntimeError("cannot encode the cover texture as PNG")
        write_cached(out, png.tobytes())
    if not template.flags.writeable:
        _TEXTURES[id(template)] = out
    return out


def add_book(cid: int, size_m: tuple[float, float, float], T_W_book: np.ndarray, template: np.ndarray,
             mass_kg: float = 0.45) -> int:
    """Create the book body (centre at T_W_book) with ``template`` on its −x face; returns the body id."""
    mesh = os.path.join(pybullet_data.getDataPath(), "cube.obj")
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[s / 2 for s in size_m], physicsClientId=cid)
    vis = pb.createVisualShape(pb.GEOM_MESH, fileName=mesh, meshScale=list(size_m), physicsClientId=cid)
    q = quat_xyzw_from_wxyz(quaternion_wxyz(T_W_book[:3, :3]))
    body = pb.createMultiBody(mass_kg, col, vis, T_W_book[:3, 3].tolist(), q.tolist(), physicsClientId=cid)
    tex = pb.loadTexture(str(_texture_file(template)), physicsClientId=cid)
    pb.changeVisualShape(body, -1, textureUniqueId=tex, rgbaColor=[1, 1, 1, 1], physicsClientId=cid)
    return body
