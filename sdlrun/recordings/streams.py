"""A recording as arrays: the streams ``sdlrun import`` reads, whatever the file format (numpy only).

Every stamp is in seconds from the recording's zero (the first wrench sample). ``Streams`` holds the
measured wrench (force in the header frame), the transform tree (``/tf``, ``/tf_static``), and
optionally a pose topic, a reference pose topic and the joint states.
"""

from __future__ import annotations

import stat
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sdlrun.errors import InputProblems
from sdlrun.recordings.tf_tree import TransformBuffer

__all__ = ["BAG_SUFFIXES", "MAX_GAP_PERIODS", "RecordingError", "Series", "Streams", "check_stamps",
           "recording_kind"]

#: the file suffixes of a bag: MCAP and SQLite 3 (ROS 2), ROS 1
BAG_SUFFIXES = (".mcap", ".db3", ".bag")

#: a gap longer than this many median periods of a stream is refused
MAX_GAP_PERIODS = 5.0


class RecordingError(InputProblems):
    """A recording that cannot be imported: one line per problem, naming the file and topic."""


@dataclass(frozen=True)
class Series:
    """One stream: its ``topic`` (or column group), stamps ``t_s`` (n,) s, ``values`` (n, k) and the
    header ``frame`` its vectors are expressed in ('' when it has none)."""

    topic: str
    t_s: np.ndarray
    values: np.ndarray
    frame: str = ""


@dataclass
class Streams:
    """What a reader took from one recording (module docstring). ``joints`` values are
    q (6) rad, q̇ (6) rad/s, τ (6) N m per row (nan where the recording has none)."""

    source: str  #: the file, for messages
    wrench: Series  #: force (n, 3) N, in ``wrench.frame``
    tf: TransformBuffer = field(default_factory=TransformBuffer)
    pose: Series | None = None  #: tool position (n, 3) m in ``pose.frame``
    reference: Series | None = None  #: nominal tool position x_d (n, 3) m in ``reference.frame``
    command: Series | None = None  #: commanded tool position x_cmd (n, 3) m in ``command.frame``
    joints: Series | None = None  #: (n, 18): q, q̇, τ
    provenance: dict = field(default_factory=dict)


def recording_kind(path: Path) -> str:
    """'bag' or 'csv' by what ``path`` is; raises :class:`RecordingError` for what cannot be a
    recording. Only ``stat`` is called: a FIFO or device is refused, never opened (no hang)."""
    try:
        st = path.stat()
    except OSError as e:
        raise RecordingError([f"{path}: {(e.strerror or 'cannot be read').lower()}"]) from None
    if stat.S_ISDIR(st.st_mode):
        if (path / "metadata.yaml").is_file():
            return "bag"
        raise RecordingError([f"{path}: a directory without metadata.yaml (not a ROS 2 bag)"])
    if not stat.S_ISREG(st.st_mode):
        raise RecordingError([f"{path}: not a regular file (a FIFO, device or socket is never read)"])
    if path.suffix.lower() in BAG_SUFFIXES:
        return "bag"
    if path.suffix.lower() == ".csv":
        return "csv"
    raise RecordingError([f"{path}: unknown recording type {path.suffix or '(no suffix)'!r} (expected a ROS 2 bag "
                          "directory, .mcap, .db3, .bag or a ur_rtde .csv)"])


def check_stamps(s: Series, source: str, max_gap_periods: float = MAX_GAP_PERIODS, values: bool = True) -> list[str]:
    """Problems with a stream's stamps: too few, non-finite, going backwards, or a gap longer than
    ``max_gap_periods`` median periods; with ``values``, a non-finite value too. One line each,
    naming ``source`` and the topic."""
    t = s.t_s
    where = f"{source}: {s.topic}"
    if t.size < 2:
        return [f"{where}: {t.size} message(s); at least 2 are needed"]
    if not np.all(np.isfinite(t)) or (values and not np.all(np.isfinite(s.values))):
        return [f"{where}: a non-finite stamp or value"]
    d = np.diff(t)
    back = np.nonzero(d < 0)[0]
    if back.size:
        k = int(back[0]) + 1
        return [f"{where}: stamps go backwards at message {k} (t = {t[k]:.6f} s after {t[k - 1]:.6f} s)"]
    positive = d[d > 0]
    if positive.size == 0:
        return [f"{where}: every message has the same stamp"]
    period = float(np.median(positive))
    big = np.nonzero(d > max_gap_periods * period)[0]
    if big.size:
        k = int(big[0])
        return [f"{where}: a gap of {d[k]:.3f} s at t = {t[k]:.3f} s (more than {max_gap_periods:g} periods of "
                f"{period * 1e3:.3g} ms)"]
    return []
