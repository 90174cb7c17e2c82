"""Scene bodies in an MjSpec, shared by the MuJoCo world (:mod:`sdlrun.sim.mujoco.world`) and the
``evaluate-vision`` scene (:mod:`sdlrun.sim.mujoco.vision`): a box, and the textured book.

The book (book frame as in :mod:`sdlrun.sim.bullet.book`: x through the thickness, y across the width, z
up; the cover on the −x face) is a box (the pages, light grey) and, ``COVER_GAP_M`` in front of its
−x face, the cover: a quad mesh whose texture coordinates put the cover image upright (image right
= cover i = −y_book, image up = j = +z_book). PyBullet's cube mesh puts the image on every face;
here only the cover carries it. The cover quad never collides; the pages box collides (when asked)
with the masks given.

Poses are (position (3,) m, quaternion wxyz) in the parent body's frame (the world for a root body).
"""

from __future__ import annotations

import numpy as np

__all__ = ["COVER_GAP_M", "PAGES_RGBA", "add_book", "quat_wxyz", "quat_z"]

PAGES_RGBA = (0.85, 0.84, 0.80, 1.0)
COVER_GAP_M = 2e-4
#: MuJoCo's contact friction besides the sliding coefficient: torsional (m) and rolling (m)
TORSIONAL_M, ROLLING_M = 0.005, 1e-4


def quat_wxyz(R: np.ndarray) -> list[float]:
    """The unit quaternion (w, x, y, z) of a rotation matrix (3, 3)."""
    from sdlrun.core.geometry.planar_pose import quaternion_wxyz

    return [float(v) for v in quaternion_wxyz(np.asarray(R, float))]


def quat_z(yaw_rad: float) -> list[float]:
    """The unit quaternion (w, x, y, z) of a rotation by ``yaw_rad`` about z."""
    return [float(np.cos(yaw_rad / 2)), 0.0, 0.0, float(np.sin(yaw_rad / 2))]


def add_book(mj, ms, body, name: str, size_m, cover: np.ndarray, collide: tuple[int, int] = (0, 0),
             mass_kg: float = 0.0, friction: float | None = None) -> None:
    """Give ``body`` (an MjsBody) the book's geoms: the pages box (``size_m`` = thickness, width,
    height, m; its mass ``mass_kg``; contype/conaffinity ``collide``; sliding ``friction``, condim 4)
    and the textured cover quad (``cover``: RGB uint8, drawn only)."""
    t, w, h = (float(s) for s in size_m)
    pages = body.add_geom(name=f"{name}_pages", type=mj.mjtGeom.mjGEOM_BOX, size=[t / 2, w / 2, h / 2],
                          rgba=list(PAGES_RGBA), contype=collide[0], conaffinity=collide[1])
    if mass_kg > 0:
        pages.mass = float(mass_kg)
    if friction is not None:
        pages.friction = [float(friction), TORSIONAL_M, ROLLING_M]
        pages.condim = 4
    img = np.ascontiguousarray(cover[:, :, :3], dtype=np.uint8)
    tex = ms.add_texture(name=f"{name}_tex", type=mj.mjtTexture.mjTEXTURE_2D, width=img.shape[1],
                         height=img.shape[0], nchannel=3)
    tex.data = img.tobytes()
    mat = ms.add_material(name=f"{name}_mat", specular=0.05)  # TinyRenderer's specular coefficient
    mat.textures[mj.mjtTextureRole.mjTEXROLE_RGB] = f"{name}_tex"
    x = -t / 2 - COVER_GAP_M  # image (u right, v down) onto the cover: u along −y_book, v along −z_book
    verts = [[x, w / 2, -h / 2], [x, -w / 2, -h / 2], [x, -w / 2, h / 2], [x, w / 2, h / 2]]
    mesh = ms.add_mesh(name=f"{name}_cover", uservert=np.ravel(verts).tolist(),
                       usertexcoord=[0, 1, 1, 1, 1, 0, 0, 0], userface=[0, 1, 2, 0, 2, 3])
    mesh.inertia = mj.mjtMeshInertia.mjMESH_INERTIA_SHELL
    cover_geom = body.add_geom(type=mj.mjtGeom.mjGEOM_MESH, meshname=f"{name}_cover", material=f"{name}_mat",
                               contype=0, conaffinity=0)
    cover_geom.mass = 0.0
