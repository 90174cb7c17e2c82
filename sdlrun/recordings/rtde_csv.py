"""Reading a ur_rtde CSV log (``RTDEReceiveInterface.startFileRecording``) into
:class:`~sdlrun.recordings.streams.Streams`.

Columns used: ``timestamp`` (s, the controller's clock), ``actual_TCP_pose_0..2`` (TCP position in
the robot base frame, m; ``_3..5`` the rotation vector, unused), ``actual_TCP_force_0..2`` (force at
the TCP in base axes, N), and when present ``actual_q_0..5`` (rad), ``actual_qd_0..5`` (rad/s) and
``target_TCP_pose_0..2`` (the commanded TCP position, x_cmd). Everything is in the base frame, so no
transform is needed; the frame is called ``base``.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from sdlrun.recordings.streams import RecordingError, Series, Streams

__all__ = ["MAX_ROWS", "REQUIRED", "read_rtde_csv"]

MAX_ROWS = 2_000_000
#: at most this many bytes are read (a 2 000 000-row log with every RTDE column is ~1.5 GB: read what is used)
MAX_BYTES = 2 * 1024**3
REQUIRED = ("timestamp", *(f"actual_TCP_pose_{i}" for i in range(3)), *(f"actual_TCP_force_{i}" for i in range(3)))
_Q = tuple(f"actual_q_{i}" for i in range(6))
_QD = tuple(f"actual_qd_{i}" for i in range(6))
_TARGET = tuple(f"target_TCP_pose_{i}" for i in range(3))


def _float(text: str, where: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise RecordingError([f"{where}: {text[:40]!r} is not a number"]) from None
    if not math.isfinite(v):
        raise RecordingError([f"{where}: {text[:40]!r} is not finite"])
    return v


def read_rtde_csv(path: Path) -> Streams:
    """The :class:`Streams` of a ur_rtde CSV log (module docstring); a missing column, a cell that is
    not a number or a short row is one line naming the file, line and column."""
    source = str(path)
    try:
        if path.stat().st_size > MAX_BYTES:
            raise RecordingError([f"{source}: larger than {MAX_BYTES // 1024**3} GiB"])
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise RecordingError([f"{source}: not a UTF-8 text file (not a ur_rtde CSV log)"]) from None
    except OSError as e:
        raise RecordingError([f"{source}: unreadable ({e.strerror})"]) from None
    rows = csv.reader(io.StringIO(text))
    header = next(rows, None)
    if not header:
        raise RecordingError([f"{source}: empty (not a ur_rtde CSV log)"])
    header = [h.strip() for h in header]
    missing = [c for c in REQUIRED if c not in header]
    if missing:
        raise RecordingError([f"{source}: line 1: missing column(s) {', '.join(missing)} (a ur_rtde "
                              "startFileRecording log has timestamp, actual_TCP_pose_*, actual_TCP_force_* ...)"])
    optional = [g for g in (_Q, _QD, _TARGET) if all(c in header for c in g)]
    cols = [*REQUIRED, *(c for g in optional for c in g)]
    idx = [header.index(c) for c in cols]
    data = []
    for line, row in enumerate(rows, start=2):
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(data) >= MAX_ROWS:
            raise RecordingError([f"{source}: more than {MAX_ROWS} rows"])
        if len(row) < len(header):
            raise RecordingError([f"{source}: line {line}: {len(row)} fields, the header has {len(header)} "
                                  "(a truncated row?)"])
        data.append([_float(row[i], f"{source}: line {line}, column {c}") for i, c in zip(idx, cols, strict=True)])
    if len(data) < 2:
        raise RecordingError([f"{source}: {len(data)} data row(s); at least 2 are needed"])
    a = np.asarray(data, float)
    t = a[:, 0] - a[0, 0]
    col = {c: i for i, c in enumerate(cols)}

    def block(names) -> np.ndarray:
        return a[:, [col[c] for c in names]]

    joints = None
    if _Q in optional:
        q = block(_Q)
        qd = block(_QD) if _QD in optional else np.full_like(q, np.nan)
        joints = Series("actual_q_*", t, np.hstack([q, qd, np.full_like(q, np.nan)]))
    command = Series("target_TCP_pose_*", t, block(_TARGET), "base") if _TARGET in optional else None
    return Streams(source, Series("actual_TCP_force_*", t, block(REQUIRED[4:7]), "base"),
                   pose=Series("actual_TCP_pose_*", t, block(REQUIRED[1:4]), "base"), command=command,
                   joints=joints, provenance={"format": "ur_rtde csv", "rows": len(data),
                                              "duration_s": float(t[-1])})
