"""The book's cover, engine-neutral: the photograph (a scikit-image photo by name or an image file),
resized to the cover's aspect ratio, and the cover frame on the book.

Book frame O_book: x through the thickness, y across the width, z up; the cover is the −x face
(facing a viewer on the −x side). Cover frame (the pose vision estimates): origin at the cover
centre, i = −y_book (right as seen from the front), j = +z_book (up), k = i × j = −x_book (out of the
cover, toward the viewer).
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np

from sdlrun.choices import COVER_PHOTOS

__all__ = ["TEMPLATE_PX_PER_M", "T_W_cover", "cover_image", "cover_template"]

TEMPLATE_PX_PER_M = 2000.0


@lru_cache(maxsize=8)
def cover_image(name_or_path: str) -> np.ndarray:
    """RGB uint8 image: a scikit-image photograph by name (``astronaut``, ``coffee``, ``chelsea``, ...)
    or an image file. Read once per process (read-only)."""
    from skimage import data as skdata

    if name_or_path in COVER_PHOTOS:  # a fixed list: never an arbitrary attribute of skimage.data
        img = getattr(skdata, name_or_path)()
    else:
        try:
            bgr = cv2.imread(name_or_path, cv2.IMREAD_COLOR)
        except cv2.error:  # the header declares more pixels than sdlrun.MAX_IMAGE_PIXELS
            bgr = None
        if bgr is None:
            raise FileNotFoundError(f"cover texture {name_or_path!r}: not a scikit-image photo or readable image")
        img = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    if img.ndim == 2:
        img = np.stack([img] * 3, -1)
    out = np.ascontiguousarray(img[:, :, :3])
    out.setflags(write=False)
    return out


@lru_cache(maxsize=8)
def cover_template(name_or_path: str, width_m: float, height_m: float) -> np.ndarray:
    """The cover as it appears on the book (RGB), resized to the cover's aspect ratio. Made once per
    process (read-only)."""
    w, h = int(round(width_m * TEMPLATE_PX_PER_M / 2)), int(round(height_m * TEMPLATE_PX_PER_M / 2))
    out = cv2.resize(cover_image(name_or_path), (w, h), interpolation=cv2.INTER_AREA)
    out.setflags(write=False)
    return out


def T_W_cover(T_W_book: np.ndarray, size_m: tuple[float, float, float]) -> np.ndarray:
    """Pose of the cover frame (i, j, k as in the module docstring) in the world."""
    Rb = T_W_book[:3, :3]
    T = np.eye(4)
    T[:3, :3] = np.column_stack([-Rb[:, 1], Rb[:, 2], -Rb[:, 0]])
    T[:3, 3] = T_W_book[:3, 3] - Rb[:, 0] * size_m[0] / 2
    return T
