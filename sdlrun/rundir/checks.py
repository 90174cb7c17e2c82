"""What ``sdlrun report`` reads is checked before it is used: every CSV complete and well-formed,
typed as its writer wrote it, and consistent with the run's manifest.

A table is refused (one line naming the file, and the row where there is one) when it is not UTF-8,
ends mid-row (sdlrun's writers end every file with a newline), has a row whose field count differs
from the header's, lacks a required column, or holds a value its column's kind cannot take:
``int`` (whole numbers), ``num`` (numbers or empty), ``bool`` (True/False), ``outcome_value`` (an
:class:`~sdlrun.choices.Outcome`). A column that is a defined metric is checked as its kind says
(:mod:`sdlrun.metrics.definitions`); another column named with a unit suffix (``_cm``, ``_N``,
``_s``: the naming rule of :func:`sdlrun.rundir.units.unit_of`) is ``num`` unless said otherwise.
"""

from __future__ import annotations

import csv
import io
import json
import os
import stat
from pathlib import Path

import numpy as np
import pandas as pd

from sdlrun.choices import Outcome
from sdlrun.errors import InputProblems
from sdlrun.metrics import is_known, lookup
from sdlrun.metrics.registry import Kind
from sdlrun.rundir.directory import field_type_problem
from sdlrun.rundir.safe_files import UnsafeFileError, loads_bounded, read_regular, why_json
from sdlrun.rundir.units import unit_of

__all__ = ["CHECKED_SUFFIXES", "ReportInputError", "check_written", "read_manifest_checked", "read_table",
           "text_columns"]

#: the files whose recorded sizes a report checks (tables, logs and records; not figures)
CHECKED_SUFFIXES = {".csv", ".json", ".parquet", ".log", ".yaml"}

_BOOLS = {"True", "False", "true", "false", "1", "0", ""}


class ReportInputError(InputProblems):
    """Run directories that cannot be reported; ``problems`` holds one line each."""


_OUTCOMES = {o.value for o in Outcome}
#: columns of the other tables (pairs.csv, frames.csv) that hold text although their names end like a unit
TEXT_COLUMNS = {"template", "scene"}
#: the check of each metric kind (text is not checked)
_CHECK_KIND = {Kind.FLOAT: "num", Kind.INT: "num", Kind.BOOL: "bool", Kind.TEXT: "str", Kind.TEXT_LIST: "str"}


def text_columns() -> set[str]:
    return set(TEXT_COLUMNS)


#: the manifest fields a report uses, with the JSON types each may have (absent is fine)
_MANIFEST_TYPES: dict[str, tuple[type, ...]] = {
    "trials": (int,), "warnings": (list,), "recording": (dict,), "recorded_dir": (str, type(None)),
    "pairs_dir": (str, type(None)), "git_commit": (str, type(None)), "files": (dict,), "frames": (int,),
    "pairs": (int,), "versions": (dict,), "renderer": (str,)}


def read_manifest_checked(path: Path, problems: list[str]) -> dict | None:
    """manifest.json as a dict whose ``complete`` is the boolean true and whose fields a report uses
    have their types; else a problem line."""
    f = path / "manifest.json"
    if not os.path.lexists(f):
        problems.append(f"{f}: missing (not an sdlrun run directory)")
        return None
    try:
        m = loads_bounded(read_regular(f, max_bytes=50_000_000).decode("utf-8"))
    except UnsafeFileError as e:
        problems.extend(e.problems)
        return None
    except (OSError, UnicodeDecodeError, ValueError) as e:
        problems.append(f"{f}: unreadable ({why_json(e)})")
        return None
    if not isinstance(m, dict):
        problems.append(f"{f}: expected a JSON object, got {type(m).__name__}")
        return None
    if m.get("complete") is not True:
        what = "false (the run did not finish)" if m.get("complete") in (False, None) else \
            f"{json.dumps(m.get('complete'))[:40]}, not true"
        problems.append(f"{f}: complete is {what}")
        return None
    bad = field_type_problem(m, _MANIFEST_TYPES)
    if bad:
        problems.append(f"{f}: {bad}")
        return None
    if isinstance(m.get("warnings"), list) and not all(isinstance(w, str) for w in m["warnings"]):
        problems.append(f"{f}: warnings: expected a list of text lines")
        return None
    return m


def check_written(directory: Path, recorded, problems: list[str]) -> None:
    """Each table or log the writer recorded (``files``: {relative path: bytes}) is still there, a
    regular file of that size: a file cut at a row boundary, emptied, replaced or edited is named.
    Nothing to check for a directory written before sizes were recorded (``recorded`` None)."""
    if recorded is None:
        return
    if not isinstance(recorded, dict) or not all(
            isinstance(k, str) and isinstance(v, int) and not isinstance(v, bool) for k, v in recorded.items()):
        problems.append(f"{directory}: files is not a mapping of file names to sizes")
        return
    for name, size in recorded.items():
        rel = Path(name)
        if rel.is_absolute() or ".." in rel.parts:
            problems.append(f"{directory}: files names {name[:60]!r}, which is outside the directory")
            return
        if rel.suffix not in CHECKED_SUFFIXES:
            continue
        f = directory / rel
        try:
            st = os.lstat(f)
        except OSError:
            problems.append(f"{f}: missing (the run wrote {size} bytes)")
            continue
        if not stat.S_ISREG(st.st_mode):
            problems.append(f"{f}: not a regular file (the run wrote one of {size} bytes)")
        elif st.st_size != size:
            problems.append(f"{f}: {st.st_size} bytes, the run wrote {size} (truncated or edited)")


def _kind_problem(series: pd.Series, kind: str) -> int | None:
    """The first row (0-based) whose value the kind cannot take, or None."""
    raw = series.astype(str).where(series.notna(), "")
    if kind == "bool":
        bad = ~raw.isin(_BOOLS)
    elif kind == "outcome_value":
        bad = ~raw.isin(_OUTCOMES)
    else:
        num = pd.to_numeric(series, errors="coerce")
        bad = num.isna() & (raw != "")
        if kind == "int":
            bad |= raw.eq("") | (num.notna() & (~np.isfinite(num) | (num != num.round())))
    idx = [i for i, b in enumerate(bad.tolist()) if b]
    return idx[0] if idx else None


def read_table(path: Path, problems: list[str], required: dict[str, str],
               unit_columns_numeric: bool = True) -> pd.DataFrame | None:
    """The checked table (module docstring) or None with a problem line appended."""
    try:
        raw = read_regular(path)
    except UnsafeFileError as e:
        problems.extend(e.problems)
        return None
    except OSError as e:
        problems.append(f"{path}: unreadable ({e.strerror})")
        return None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        problems.append(f"{path}: not UTF-8 text (byte {e.start})")
        return None
    if not text.strip():
        problems.append(f"{path}: empty")
        return None
    if "\x00" in text:
        problems.append(f"{path}:{text.count(chr(10), 0, text.index(chr(0))) + 1}: a NUL byte (a damaged file)")
        return None
    if not text.endswith("\n"):
        problems.append(f"{path}: ends mid-row (truncated)")
        return None
    try:
        rows = list(csv.reader(io.StringIO(text)))
    except csv.Error as e:
        problems.append(f"{path}: not a readable CSV ({e})")
        return None
    header = rows[0]
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            problems.append(f"{path}:{i}: {len(row)} fields, the header has {len(header)}")
            return None
    missing = [c for c in required if c not in header]
    if missing:
        problems.append(f"{path}: missing column(s) {', '.join(missing)}")
        return None
    df = pd.read_csv(io.StringIO(text))
    kinds = dict(required)
    if unit_columns_numeric:
        for c in df.columns:
            if c in kinds:
                continue
            if is_known(c):  # a defined metric: its kind
                kinds[c] = _CHECK_KIND[lookup(c).kind]
            elif c not in TEXT_COLUMNS and unit_of(c):  # another column whose name carries a unit
                kinds[c] = "num"
    for col, kind in kinds.items():
        if kind == "str":
            continue
        bad = _kind_problem(df[col], kind)
        if bad is not None:
            value = str(df[col].iloc[bad])[:40]
            problems.append(f"{path}:{bad + 2}: {col}: {value!r} is not {'an' if kind in 'int outcome' else 'a'} "
                            f"{kind} value")
            return None
    return df
