"""Checks of files a config names: a cover texture is a known photo or a readable image (its first
bytes, its size, decoded with OpenCV).
"""

from __future__ import annotations

from typing import Annotated

from pydantic import AfterValidator, Field

from sdlrun.choices import (
    COVER_PHOTOS,
)

#: leading bytes of the image formats a texture file may have (PNG, JPEG, BMP, TIFF, WebP)
_IMAGE_MAGIC = (b"\x89PNG\r\n\x1a\n", b"\xff\xd8\xff", b"BM", b"II*\x00", b"MM\x00*", b"RIFF")
MAX_TEXTURE_BYTES = 50_000_000
MIN_TEXTURE_PX = 16


def texture_ref(v: str) -> str:
    """A cover texture: a name in :data:`~sdlrun.choices.COVER_PHOTOS`, or a readable image file
    (PNG, JPEG, BMP, TIFF or WebP, checked by its first bytes; at most MAX_TEXTURE_BYTES)."""
    if v in COVER_PHOTOS:
        return v
    import os
    import stat

    try:
        st = os.stat(v)
    except (OSError, ValueError):
        raise ValueError(f"{v[:200]!r} is neither a scikit-image photo ({', '.join(COVER_PHOTOS)}) nor an existing "
                         "image file") from None
    if not stat.S_ISREG(st.st_mode) or st.st_size > MAX_TEXTURE_BYTES:
        raise ValueError(f"{v[:200]!r}: not a regular image file of at most {MAX_TEXTURE_BYTES // 10**6} MB")
    try:
        with open(v, "rb") as f:
            data = f.read(MAX_TEXTURE_BYTES + 1)
    except OSError as e:
        raise ValueError(f"{v[:200]!r}: cannot read ({e.strerror})") from None
    head = data[:12]
    if not any(head.startswith(m) for m in _IMAGE_MAGIC) or (head.startswith(b"RIFF") and head[8:12] != b"WEBP"):
        raise ValueError(f"{v[:200]!r}: not a PNG, JPEG, BMP, TIFF or WebP image")
    import cv2
    import numpy as np

    try:
        img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)  # the bytes read, decoded whole
    except cv2.error:  # the header declares more pixels than sdlrun.MAX_IMAGE_PIXELS
        img = None
    if img is None or min(img.shape[:2]) < MIN_TEXTURE_PX:
        raise ValueError(f"{v[:200]!r}: its first bytes name an image, but it does not decode to one of at least "
                         f"{MIN_TEXTURE_PX} x {MIN_TEXTURE_PX} pixels")
    return v


Texture = Annotated[str, AfterValidator(texture_ref), Field(max_length=4096)]
