"""Atomic file writes: a unique temporary file in the target's directory, then ``os.replace``.

A reader never sees a half-written file, and concurrent writers never mix their bytes: the last
rename wins whole. Standard library only, so the lowest layers (the cache) may use it.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["replace_atomic"]


def replace_atomic(path: Path, data: bytes, mode: int | None = None) -> Path:
    """Write ``data`` to ``path`` atomically. ``mode`` sets the file's permission bits (``None``:
    ``mkstemp``'s private 0o600). The directory must exist."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        if mode is not None:
            os.fchmod(fd, mode)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path
