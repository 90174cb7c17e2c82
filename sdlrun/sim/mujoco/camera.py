"""The RGB-D camera of a MuJoCo model, in the OpenCV convention of :mod:`sdlrun.sim.bullet.camera`, shared by
the MuJoCo world (the eye-in-hand frame of a grasp trial) and the ``evaluate-vision`` scene.

MuJoCo's camera looks along its −z with y up; from the OpenCV pose T_W_cam (x right, y down, z
forward) its axes are x_mj = x_cv, y_mj = −y_cv. ``fovy`` is the vertical field of view, the
principal point the image centre, pixels square: the intrinsics of
:func:`sdlrun.core.geometry.planar_pose.intrinsics`. Depth is MuJoCo's linearised z-depth (m); beyond
``far_m`` (the background) it is NaN. The light is a directional light along −``Light.direction``
with the light's ambient and diffuse coefficients (without one, TinyRenderer's default light,
``TINY_DEFAULT_LIGHT``); the headlight is off; the background is white (TinyRenderer's). No
segmentation is rendered (the frame's ids are all −1).
"""

from __future__ import annotations

import numpy as np

from sdlrun.sim.spec import CameraSpec, Frame, Light, sensor_effects

__all__ = ["CAMERA", "TINY_DEFAULT_LIGHT", "MujocoCamera", "add_camera"]

CAMERA, LIGHT = "eye", "sun"
#: PyBullet's TinyRenderer light when none is given (its source: direction (−50, 30, 100) for a z-up
#: world, ambient 0.6, diffuse 0.35)
TINY_DEFAULT_LIGHT = Light((-50.0, 30.0, 100.0), 0.6, 0.35)
#: the scale MuJoCo's clip planes and sky are relative to (m): the sky must lie within the far plane
EXTENT_M = 2.0


def add_camera(mj, ms) -> None:
    """The camera ``eye`` (its fovy set by :class:`MujocoCamera`), the light ``sun``, a white sky, no
    headlight."""
    ms.visual.headlight.active = 0
    ms.stat.extent = EXTENT_M
    ms.add_texture(name="sky", type=mj.mjtTexture.mjTEXTURE_SKYBOX, builtin=mj.mjtBuiltin.mjBUILTIN_FLAT,
                   rgb1=[1, 1, 1], rgb2=[1, 1, 1], width=8, height=8)
    ms.worldbody.add_light(name=LIGHT, type=mj.mjtLightType.mjLIGHT_DIRECTIONAL, pos=[0, 0, 3], dir=[0, 0, -1],
                           castshadow=0)
    ms.worldbody.add_camera(name=CAMERA, pos=[0, 0, 0])


class MujocoCamera:
    """A renderer of ``spec``'s size bound to one compiled model (made again after a recompile)."""

    def __init__(self, mj, model, spec: CameraSpec):
        self._mj = mj
        model.vis.map.znear = spec.near_m / model.stat.extent
        model.vis.map.zfar = spec.far_m / model.stat.extent
        model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), spec.width)
        model.vis.global_.offheight = max(int(model.vis.global_.offheight), spec.height)
        self.model = model
        self.spec = spec
        self._cam = model.camera(CAMERA).id
        model.cam_fovy[self._cam] = spec.fov_v_deg
        self._light = model.light(LIGHT).id
        self._renderer = mj.Renderer(model, spec.height, spec.width)
        self._light_now: Light | None = None

    def render(self, data, T_W_cam: np.ndarray, rng: np.random.Generator | None = None,
               light: Light | None = None) -> Frame:
        """An RGB-D frame from ``T_W_cam`` (OpenCV convention) of ``data``'s current state."""
        mj, m, spec = self._mj, self.model, self.spec
        R = T_W_cam[:3, :3]
        m.cam_pos[self._cam] = T_W_cam[:3, 3]
        q = np.zeros(4)
        mj.mju_mat2Quat(q, np.column_stack([R[:, 0], -R[:, 1], -R[:, 2]]).ravel())
        m.cam_quat[self._cam] = q
        light = TINY_DEFAULT_LIGHT if light is None else light
        if light != self._light_now:
            self._light_now = light
            direction = np.asarray(light.direction, float)
            m.light_dir[self._light] = -direction / np.linalg.norm(direction)
            m.light_ambient[self._light] = [light.ambient] * 3
            m.light_diffuse[self._light] = [light.diffuse] * 3
        mj.mj_kinematics(m, data)  # the bodies where the state puts them (a step leaves them one step behind)
        mj.mj_camlight(m, data)  # and the moved camera's world pose
        r = self._renderer
        r.disable_depth_rendering()
        r.update_scene(data, camera=self._cam)
        rgb = r.render().copy()
        r.enable_depth_rendering()
        r.update_scene(data, camera=self._cam)
        depth = r.render().astype(float)
        depth[depth >= spec.far_m * 0.999] = np.nan  # nothing hit within the far plane: no depth
        rgb, depth = sensor_effects(rgb, depth, spec, rng)
        return Frame(rgb, depth, np.full(depth.shape, -1, np.int64), spec.K, T_W_cam)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
