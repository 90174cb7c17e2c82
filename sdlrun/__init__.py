"""sdlrun: experiment runner for compliant, vision-guided manipulation.

The Python API (:mod:`sdlrun.api`) is imported on first use, so ``import sdlrun`` stays light::

    from sdlrun import simulate, evaluate_vision, report
"""

from __future__ import annotations

import os as _os

__version__ = "0.1.0"
#: the most pixels an image sdlrun reads may have: OpenCV checks it against the file's header before
#: it decodes (so a small file that declares a huge image is refused, not expanded), when this is set
#: before OpenCV loads — importing sdlrun does that (a user's own setting is kept)
MAX_IMAGE_PIXELS = 100_000_000
_os.environ.setdefault("OPENCV_IO_MAX_IMAGE_PIXELS", str(MAX_IMAGE_PIXELS))
__all__ = ["__version__", "evaluate_vision", "report", "simulate"]

_API = ("simulate", "evaluate_vision", "report")


def __getattr__(name: str):
    if name in _API:
        from sdlrun import api

        return getattr(api, name)
    raise AttributeError(f"module 'sdlrun' has no attribute {name!r}")
