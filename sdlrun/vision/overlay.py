"""Overlay images like the paper's Fig. "Output of vision algorithm": (a) the detected quad,
(b) the estimated cover axes projected with the intrinsics (x red, y green, z blue; OpenCV camera
convention, u = f_x X/Z + c_x)."""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["overlay_png"]


def _project(K: np.ndarray, T_cam_obj: np.ndarray, pts_obj: np.ndarray) -> np.ndarray:
    p = pts_obj @ T_cam_obj[:3, :3].T + T_cam_obj[:3, 3]
    uv = p @ K.T
    return uv[:, :2] / uv[:, 2:3]


def overlay_png(rgb: np.ndarray, K: np.ndarray, quad_px: np.ndarray | None, T_cam_obj: np.ndarray | None,
                axis_m: float = 0.06, label: str = "") -> bytes:
    """Side-by-side panels (a) quad, (b) axes, as PNG bytes; a panel says 'no detection' when empty."""
    bgr = cv2.cvtColor(np.ascontiguousarray(rgb[..., :3]), cv2.COLOR_RGB2BGR)
    a, b = bgr.copy(), bgr.copy()
    if quad_px is not None:
        cv2.polylines(a, [np.round(quad_px).astype(np.int32).reshape(-1, 1, 2)], True, (0, 255, 0), 2, cv2.LINE_AA)
    else:
        cv2.putText(a, "no detection", (10, 30), cv2.FONT_HERSHEY_SIMPLEX, 0.8, (0, 0, 255), 2, cv2.LINE_AA)
    if T_cam_obj is not None:
        uv = _project(K, T_cam_obj, np.array([[0, 0, 0], [axis_m, 0, 0], [0, axis_m, 0], [0, 0, axis_m]], float))
        o = tuple(int(round(v)) for v in uv[0])
        for i, colour in ((1, (0, 0, 255)), (2, (0, 255, 0)), (3, (255, 0, 0))):
            cv2.arrowedLine(b, o, tuple(int(round(v)) for v in uv[i]), colour, 2, cv2.LINE_AA, tipLength=0.15)
    for img, tag in ((a, "(a) quad"), (b, "(b) axes")):
        cv2.putText(img, f"{tag} {label}", (10, img.shape[0] - 12), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 2,
                    cv2.LINE_AA)
    ok, buf = cv2.imencode(".png", np.hstack([a, b]))
    if not ok:
        raise RuntimeError("PNG encoding failed")
    return buf.tobytes()
