"""PyBullet, imported without its C-level chatter.

``import pybullet`` prints ``pybullet build time: …`` from C straight to the process's file
descriptor 2, past Python's ``sys.stderr`` (and so past any redirection a caller set up in Python).
Every sdlrun module imports PyBullet from here, once, with descriptors 1 and 2 pointed at
``/dev/null`` for the import. (URDF loading stays quiet because every generated link has inertia.)
"""

from __future__ import annotations

import os
import sys
from contextlib import contextmanager

__all__ = ["pb", "quiet_native_output"]


@contextmanager
def quiet_native_output():
    """Silence C-level writes to stdout and stderr (file descriptors 1 and 2) inside the block."""
    for s in (sys.stdout, sys.stderr):
        try:
            s.flush()
        except (AttributeError, ValueError):
            pass
    saved = []
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in (1, 2):
            try:
                saved.append((fd, os.dup(fd)))
                os.dup2(devnull, fd)
            except OSError:  # no such descriptor (e.g. a daemon without stdout)
                pass
        yield
    finally:
        for fd, copy in saved:
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


with quiet_native_output():
    import pybullet as pb
