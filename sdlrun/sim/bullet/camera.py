"""RGB-D rendering with PyBullet in the OpenCV camera convention (x right, y down, z forward).

View: computeViewMatrix(eye, eye + z_C, −y_C) (OpenGL looks down −z with y up; the GL→CV flip is
diag(1, −1, −1)). Projection from the vertical fov, near and far. Depth buffer d ∈ [0, 1] → metric
z-depth: z = far·near / (far − (far − near)·d). Intrinsics: f_y = (H/2)/tan(fov_v/2), f_x = f_y,
c = (W/2, H/2) (see :func:`sdlrun.core.geometry.planar_pose.intrinsics`). Renderer: TinyRenderer (CPU).
"""

from __future__ import annotations

import numpy as np

from sdlrun.sim.bullet.native import pb
from sdlrun.sim.spec import CameraSpec, Frame, Light, sensor_effects


def render(cid: int, spec: CameraSpec, T_W_cam: np.ndarray, rng: np.random.Generator | None = None,
           light: Light | None = None) -> Frame:
    eye = T_W_cam[:3, 3]
    R = T_W_cam[:3, :3]
    view = pb.computeViewMatrix(eye.tolist(), (eye + R[:, 2]).tolist(), (-R[:, 1]).tolist(), physicsClientId=cid)
    proj = pb.computeProjectionMatrixFOV(spec.fov_v_deg, spec.width / spec.height, spec.near_m, spec.far_m,
                                         physicsClientId=cid)
    lit = {} if light is None else {"lightDirection": list(light.direction), "lightAmbientCoeff": light.ambient,
                                    "lightDiffuseCoeff": light.diffuse, "lightSpecularCoeff": 0.05}
    _, _, rgba, dbuf, seg = pb.getCameraImage(spec.width, spec.height, view, proj, renderer=pb.ER_TINY_RENDERER,
                                              shadow=0, physicsClientId=cid, **lit)
    rgb = np.asarray(rgba, np.uint8).reshape(spec.height, spec.width, 4)[:, :, :3].copy()
    d = np.asarray(dbuf, float).reshape(spec.height, spec.width)
    far, near = spec.far_m, spec.near_m
    depth = far * near / (far - (far - near) * d)
    depth[d >= 1.0] = np.nan  # nothing hit: no depth
    rgb, depth = sensor_effects(rgb, depth, spec, rng)
    segm = np.asarray(seg, np.int64).reshape(spec.height, spec.width)
    return Frame(rgb, depth, segm & ((1 << 24) - 1) if segm.max() >= (1 << 24) else segm, spec.K, T_W_cam)
