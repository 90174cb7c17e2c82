"""Checks of a trial's own files before ``report`` uses them: the scene's boxes (``scene.json``), the
control log (CSV or Parquet), stray trial directories and the files ``result.json`` recorded. Each
problem is one line naming the file (and the field or row)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from sdlrun.control.log import COLUMNS
from sdlrun.rundir.checks import ReportInputError, check_written
from sdlrun.rundir.directory import FILES_KEY
from sdlrun.rundir.safe_files import UnsafeFileError, loads_bounded, read_regular, why_json

__all__ = ["check_trial_files", "scene_boxes_of", "stray_trials", "timeseries_problem"]


def scene_boxes_of(f: Path) -> list[dict]:
    """The boxes of a scene.json, each a name (text), half extents (3 finite numbers, m) and a pose
    (4 x 4 finite, T_base_box)."""
    try:
        d = loads_bounded(read_regular(f, max_bytes=10_000_000).decode("utf-8"))
    except UnsafeFileError as e:
        raise ReportInputError(e.problems) from None
    except (OSError, ValueError) as e:
        raise ReportInputError([f"{f}: not a readable scene.json ({why_json(e)})"]) from None
    boxes = d.get("boxes") if isinstance(d, dict) else None
    if not isinstance(boxes, list):
        raise ReportInputError([f"{f}: boxes: expected a list of boxes"])
    for i, b in enumerate(boxes):
        why = None
        if not isinstance(b, dict):
            why = "not a mapping"
        elif not isinstance(b.get("name"), str):
            why = "name: missing or not text"
        else:
            for key, shape in (("half_m", (3,)), ("T_base", (4, 4))):
                try:
                    a = np.asarray(b.get(key), float)
                except (TypeError, ValueError):
                    a = np.zeros(0)
                if a.shape != shape or not np.all(np.isfinite(a)):
                    why = f"{key}: expected {' x '.join(map(str, shape))} finite numbers"
                    break
        if why:
            raise ReportInputError([f"{f}: boxes[{i}]: {why}"])
    return boxes


def timeseries_problem(f: Path) -> str | None:
    """A trial log that cannot be a complete timeseries.csv (checked without parsing it all)."""
    try:
        with f.open("rb") as fh:
            head = fh.readline()
            fh.seek(0, 2)
            size = fh.tell()
            fh.seek(max(0, size - 1))
            last = fh.read(1)
    except OSError as e:
        return f"{f}: unreadable ({e.strerror})"
    if head.rstrip(b"\r\n").decode("utf-8", "replace") != ",".join(COLUMNS):
        return f"{f}: not a timeseries.csv (its header is not the control log's columns)"
    if last != b"\n":
        return f"{f}: ends mid-row (truncated)"
    return None


def stray_trials(path: Path, n: int) -> list[Path]:
    """Trial directories (``trials/NNNN``) beyond the run's ``n`` trials."""
    root = path / "trials"
    if not root.is_dir() or root.is_symlink():
        return []
    return sorted(p for p in root.iterdir() if re.fullmatch(r"\d{4,}", p.name) and int(p.name) >= n)


def check_trial_files(d: Path, problems: list[str]) -> None:
    """The trial's result.json is readable and the files it lists are as the trial wrote them (else
    problem lines)."""
    f = d / "result.json"
    try:
        result = loads_bounded(read_regular(f, max_bytes=10_000_000).decode("utf-8"))
    except FileNotFoundError:
        problems.append(f"{f}: missing (the trial did not finish)")
    except UnsafeFileError as e:
        problems.extend(e.problems)
    except (OSError, ValueError) as e:
        problems.append(f"{f}: not a readable result.json ({why_json(e)})")
    else:
        if isinstance(result, dict):
            check_written(d, result.get(FILES_KEY), problems)
        else:
            problems.append(f"{f}: expected a JSON object")
