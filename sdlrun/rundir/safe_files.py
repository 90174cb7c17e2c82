"""Reading a run directory's files without following links out of it.

A run directory may be shared, copied or planted with links; what ``report`` and ``--resume`` read
is opened with ``O_NOFOLLOW | O_NONBLOCK`` and must be a regular file (a symlink, FIFO, socket or
device is refused, never opened for reading, never waited on).
"""

from __future__ import annotations

import json
import os
import re
import stat
from pathlib import Path

from sdlrun.errors import InputProblems

__all__ = ["MAX_JSON_DEPTH", "JsonTooDeep", "UnsafeFileError", "is_regular_file", "loads_bounded", "read_regular",
           "why_json"]

#: the deepest nesting a run file's JSON may have (sdlrun writes at most 4 levels)
MAX_JSON_DEPTH = 64
_STRING = re.compile(r'"(?:[^"\\]|\\.)*"')
_BRACKET = re.compile(r"[\[\]{}]")


class JsonTooDeep(ValueError):
    """A JSON document nested deeper than :data:`MAX_JSON_DEPTH` (the parser would recurse past
    Python's stack: refused before it is parsed)."""


def why_json(e: Exception) -> str:
    """What a refused JSON file's line says: the nesting bound's message, else the error's kind."""
    return str(e) if isinstance(e, JsonTooDeep) else type(e).__name__


def loads_bounded(text: str, *, max_depth: int = MAX_JSON_DEPTH):
    """``json.loads`` after checking the nesting depth (brackets outside strings) is at most
    ``max_depth``; :class:`JsonTooDeep` (a ValueError) otherwise."""
    depth = deepest = 0
    for b in _BRACKET.findall(_STRING.sub("", text)):
        depth += 1 if b in "[{" else -1
        if depth > deepest:
            deepest = depth
            if deepest > max_depth:
                raise JsonTooDeep(f"nested deeper than {max_depth} levels")
    return json.loads(text)


class UnsafeFileError(InputProblems):
    """A file that is not a regular file of the directory (a link, pipe, device, directory): one line."""

    def __init__(self, message: str):
        super().__init__([message])


def is_regular_file(path: Path) -> bool:
    """A regular file itself (``lstat``: a symlink to a file is not)."""
    try:
        return stat.S_ISREG(os.lstat(path).st_mode)
    except OSError:
        return False


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISLNK, "a symbolic link"), (stat.S_ISDIR, "a directory"),
                       (stat.S_ISFIFO, "a pipe"), (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a device"),
                       (stat.S_ISBLK, "a device")):
        if test(mode):
            return name
    return "not a regular file"


def read_regular(path: Path, max_bytes: int | None = None) -> bytes:
    """The bytes of a regular file, never through a link; :class:`UnsafeFileError` naming what the
    path is otherwise (FileNotFoundError when absent)."""
    st = os.lstat(path)
    if not stat.S_ISREG(st.st_mode):
        raise UnsafeFileError(f"{path}: {_kind(st.st_mode)}, not a regular file; refusing to read it")
    if max_bytes is not None and st.st_size > max_bytes:
        raise UnsafeFileError(f"{path}: {st.st_size} bytes, more than the {max_bytes} expected")
    fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):  # swapped between the lstat and the open
            raise UnsafeFileError(f"{path}: not a regular file; refusing to read it")
        with os.fdopen(fd, "rb", closefd=False) as f:
            return f.read()
    finally:
        os.close(fd)
