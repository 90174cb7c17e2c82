"""Regenerate this sample pairs directory (``python data/sample_pairs/make_pairs.py``).

Two pairs for ``sdlrun evaluate-vision --pairs data/sample_pairs``: the template is scikit-image's
``astronaut`` photograph (NASA, public domain), reduced to 256 × 256 px; each scene pastes it, through
a known homography (a plane turned 25° and 45° about its vertical axis, seen by a pinhole camera),
onto scikit-image's ``coffee`` photograph (public domain) and saves it as JPEG (quality 90). These
are synthetic views of real photographs, not camera pictures: the homography is exact, so the corner
error measures the detector alone. ``points`` lists 20 correspondences of each pair.
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
from skimage import data as skdata

from sdlrun.core.geometry.frames import rot_y
from sdlrun.core.geometry.planar_pose import plane_homography

HERE = Path(__file__).resolve().parent
SCENE_WH = (600, 400)


def tilt_H(deg: float, tpl_wh=(256, 256), f=500.0, width_m=0.3, dist_m=0.6) -> np.ndarray:
    """Template px → scene px for the template as a plane turned by ``deg`` about its vertical axis."""
    K = np.array([[f, 0, SCENE_WH[0] / 2], [0, f, SCENE_WH[1] / 2], [0, 0, 1]])
    R_cam_obj = rot_y(math.radians(deg)) @ np.diag([1.0, -1.0, -1.0])  # cover facing the camera
    s = width_m / tpl_wh[0]
    return plane_homography(K, R_cam_obj, [0, 0, dist_m], (s, s), tpl_wh)


def main() -> None:
    tpl = cv2.resize(skdata.astronaut(), (256, 256), interpolation=cv2.INTER_AREA)
    cv2.imwrite(str(HERE / "template.png"), cv2.cvtColor(tpl, cv2.COLOR_RGB2BGR))
    background = cv2.resize(skdata.coffee(), SCENE_WH, interpolation=cv2.INTER_AREA)
    rows = ["template,scene,H,points"]
    rng = np.random.default_rng(0)
    for deg in (25, 45):
        H = tilt_H(deg)
        warped = cv2.warpPerspective(tpl, H, SCENE_WH)
        mask = cv2.warpPerspective(np.full(tpl.shape[:2], 255, np.uint8), H, SCENE_WH) > 0
        scene = background.copy()
        scene[mask] = warped[mask]
        name = f"tilt{deg}"
        cv2.imwrite(str(HERE / f"{name}.jpg"), cv2.cvtColor(scene, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 90])
        np.savetxt(HERE / f"{name}_H.txt", H, fmt="%.10g")
        p = rng.uniform(20, 236, (20, 2))
        q = np.column_stack([p, np.ones(20)]) @ H.T
        np.savetxt(HERE / f"{name}_pts.txt", np.column_stack([p, q[:, :2] / q[:, 2:]]), fmt="%.4f")
        rows.append(f"template.png,{name}.jpg,{name}_H.txt,{name}_pts.txt")
    (HERE / "pairs.csv").write_text("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
