"""sdlrun's file cache (generated URDFs, cover textures): per user, private.

``$SDLRUN_CACHE`` if set, else ``$XDG_CACHE_HOME/sdlrun`` or ``~/.cache/sdlrun``: created with mode
0700, and used only when it is a directory owned by this user that nobody else may write (a shared,
predictable ``/tmp`` path would let another user plant a URDF or texture). Files are written to a
unique temporary name and renamed, so concurrent processes never read a partial file.
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path

from sdlrun.atomic import replace_atomic

__all__ = ["CacheError", "cache_dir", "write_cached"]


class CacheError(RuntimeError):
    """The cache directory is not safe to use."""


_PRIVATE_FALLBACK: list[Path] = []


def cache_dir() -> Path:
    """The cache directory (module docstring). Without ``$SDLRUN_CACHE`` and with no writable home,
    a private temporary directory of this process is used instead."""
    env = os.environ.get("SDLRUN_CACHE")
    if env:
        root = Path(env)
    else:
        base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        root = Path(base) / "sdlrun"
    try:
        root.mkdir(parents=True, exist_ok=True, mode=0o700)
    except OSError:
        if env:
            raise CacheError(f"{root}: cannot create the cache directory (SDLRUN_CACHE)") from None
        if not _PRIVATE_FALLBACK:
            _PRIVATE_FALLBACK.append(Path(tempfile.mkdtemp(prefix="sdlrun-cache-")))
        return _PRIVATE_FALLBACK[0]
    st = root.lstat()
    if not stat.S_ISDIR(st.st_mode) or (hasattr(os, "getuid") and st.st_uid != os.getuid()):
        raise CacheError(f"{root}: not a directory owned by this user; set SDLRUN_CACHE to a private directory")
    if st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        raise CacheError(f"{root}: writable by others; set SDLRUN_CACHE to a private directory (chmod 700)")
    return root


def write_cached(path: Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` in the cache atomically (a unique temp file, then rename)."""
    return replace_atomic(path, data)
