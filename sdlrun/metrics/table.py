"""The typed ``metrics.csv``: rows written with each value as its kind says, and read back so that
booleans are booleans and warnings lists (:class:`~sdlrun.metrics.registry.Kind`).

In a CSV cell a boolean is ``True``/``False``, a text list its items joined by :data:`LIST_SEP`, an
empty cell a missing value (what it means: the metric's ``missing``). pandas at the edge only.
"""

from __future__ import annotations

import math

import pandas as pd

from sdlrun.metrics import lookup
from sdlrun.metrics.definitions import RECORD
from sdlrun.metrics.registry import Kind

__all__ = ["LIST_SEP", "cell", "metrics_frame", "numeric", "parse_bools", "parse_list", "typed"]

LIST_SEP = "; "
_TRUE, _FALSE = {"true", "1", "1.0"}, {"false", "0", "0.0"}


def cell(name: str, value):
    """A record value as its CSV cell (lists joined; everything else as it is)."""
    if lookup(name).kind is Kind.TEXT_LIST:
        return LIST_SEP.join(value) if isinstance(value, (list, tuple)) else ("" if value is None else value)
    return value


def metrics_frame(rows: list[dict]) -> pd.DataFrame:
    """``metrics.csv`` from trial rows (column order: first appearance); every column must be a
    defined metric (:func:`~sdlrun.metrics.lookup` raises on one that is not)."""
    frame = pd.DataFrame([{k: cell(k, v) for k, v in r.items()} for r in rows])
    for c in frame.columns:
        lookup(c)
    return frame


#: the record's identity columns (trial, seed, outcome, reason), never summarised
_IDS = frozenset(m.name for m in RECORD)


def numeric(name: str, s: pd.Series) -> pd.Series | None:
    """The column as numbers when its metric is numeric (booleans as 0/1; a missing value as nan),
    else None (text, lists, the record's ids): what summary.csv, the console and MLflow summarise."""
    if name in _IDS or not lookup(name).kind.numeric:
        return None
    if pd.api.types.is_bool_dtype(s):  # bool, or the nullable boolean of a typed table (<NA> → nan)
        return pd.Series(s.astype("Float64").to_numpy(float, na_value=math.nan), index=s.index)
    if pd.api.types.is_numeric_dtype(s):
        return s
    return s.map(lambda v: float(v) if isinstance(v, (bool, int, float)) else float("nan")).astype(float)


def parse_bools(values) -> pd.Series:
    """A column of booleans as written (``True``/``False``, also ``true``/``1``; empty → <NA>)."""
    s = pd.Series(values)
    if s.dtype == bool:
        return s.astype("boolean")

    def one(v):
        if v is None or (isinstance(v, float) and math.isnan(v)):
            return pd.NA
        if isinstance(v, bool):
            return v
        t = str(v).strip().lower()
        return True if t in _TRUE else False if t in _FALSE else pd.NA

    return pd.Series([one(v) for v in s], index=s.index, dtype="boolean")


def parse_list(value) -> list[str]:
    """A text-list cell (or a list already) as a list; empty → []."""
    if isinstance(value, (list, tuple)):
        return [str(v) for v in value]
    if value is None or (isinstance(value, float) and math.isnan(value)) or str(value) == "":
        return []
    return str(value).split(LIST_SEP)


def typed(frame: pd.DataFrame) -> pd.DataFrame:
    """A ``metrics.csv`` as read by pandas, each defined column converted to its kind: booleans to
    the nullable boolean dtype, text lists to lists, numbers to floats where pandas left text.
    Columns no definition covers are left as read."""
    out = frame.copy()
    for c in out.columns:
        try:
            kind = lookup(c).kind
        except KeyError:
            continue
        if kind is Kind.BOOL:
            out[c] = parse_bools(out[c])
        elif kind is Kind.TEXT_LIST:
            out[c] = [parse_list(v) for v in out[c]]
        elif kind in (Kind.FLOAT, Kind.INT) and not pd.api.types.is_numeric_dtype(out[c]):
            out[c] = pd.to_numeric(out[c], errors="coerce")
    return out
