"""Why a metric has no value, or is flagged, in the trials of a ``metrics.csv``: counted from the
rows' ``undefined_metrics`` ("metric: why") and ``at_noise_floor`` lists, for the console summary and
the report's tables alike. pandas at the edge only."""

from __future__ import annotations

from collections import Counter

import pandas as pd

from sdlrun.metrics import METRIC
from sdlrun.metrics.table import parse_list

__all__ = ["at_noise_floor_count", "reasons_text", "undefined_reasons"]


def _short(why: str) -> str:
    """The reason without its trial-specific figures: the text before the first ':' (e.g. "no
    stiffness", "non-physical fit", "unstable trial (...)")."""
    return why.split(":", 1)[0].strip()


def undefined_reasons(metrics: pd.DataFrame | list[pd.DataFrame], name: str) -> Counter:
    """{short reason: trials} over the rows (of one table or several) whose ``undefined_metrics``
    names metric ``name``."""
    col, prefix = METRIC.undefined_metrics.name, f"{name}: "
    out: Counter = Counter()
    for frame in metrics if isinstance(metrics, list) else [metrics]:
        for cell in frame[col] if col in frame.columns else ():
            for note in parse_list(cell):
                if note.startswith(prefix):
                    out[_short(note[len(prefix):]).split(" (")[0]] += 1
    return out


def reasons_text(reasons: Counter) -> str:
    """The counted reasons as the console and the report write them: '2 unstable trial, 1 no plateau'."""
    return ", ".join(f"{v} {k}" for k, v in reasons.items())


def at_noise_floor_count(metrics: pd.DataFrame, name: str) -> int:
    """Trials whose ``at_noise_floor`` flags metric ``name``."""
    col = METRIC.at_noise_floor.name
    if col not in metrics.columns:
        return 0
    return sum(name in parse_list(cell) for cell in metrics[col])
