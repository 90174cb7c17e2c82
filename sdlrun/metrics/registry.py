"""The metric type and the lookups built on the definitions (:mod:`sdlrun.metrics.definitions`).

A :class:`Metric` is one column of ``metrics.csv`` (a per-trial record field) or one run-level figure
of the report (``level="run"``): its name (which carries its unit), unit, table, value kind, which
way is better, the function that computes it, what an empty value means, and the text of its
definition. ``summary.csv``'s units, the console summary, the report's Table I/II rows and their
"missing" notes, the sweep table, MLflow's metric set, the type of each column read back and the
metric table of ``docs/metrics.md`` are all generated from these records. Pure Python.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from enum import StrEnum

__all__ = ["Better", "Kind", "Metric", "MetricPattern", "Table", "UnknownMetric"]


class Table(StrEnum):
    """Where a metric appears in the paper: Table I (vision, grasp), Table II (interaction), or neither."""

    I = "I"  # noqa: E741 - the paper's table number
    II = "II"
    OTHER = "other"


class Kind(StrEnum):
    """The type of a metric's value, as written to ``metrics.csv`` and read back."""

    FLOAT = "float"
    INT = "int"
    BOOL = "bool"
    TEXT = "text"
    #: a list of strings, written ``; ``-separated in a CSV cell (a list in ``result.json``)
    TEXT_LIST = "text_list"

    @property
    def numeric(self) -> bool:
        """Summarised as numbers (mean, std, n, p95): floats, integers and booleans (as 0/1)."""
        return self in (Kind.FLOAT, Kind.INT, Kind.BOOL)


class Better(StrEnum):
    """Which way a metric improves (``none``: a description, not a score)."""

    LOWER = "lower"
    HIGHER = "higher"
    NONE = "none"


class UnknownMetric(KeyError):
    """A name that no metric definition covers."""


#: what an empty value means when the definition does not say
NOT_APPLICABLE = "not applicable to this trial (its task or outcome has no such value)"


@dataclass(frozen=True)
class Metric:
    """One metric, defined once.

    ``computed_by`` is the dotted name of the function that computes it; ``missing`` what an empty
    value (nan) means, and ``censored`` the short phrase the report uses when a trial that logged an
    interaction lacks it (e.g. ``not settled``: the event did not happen within the log). ``label``
    is the report's row label (the paper's wording for its tables). Which metrics the console,
    ``--verbose`` and ``sweep.csv`` show is said once, in :mod:`sdlrun.metrics.definitions`.
    """

    name: str
    unit: str
    table: Table
    kind: Kind
    better: Better
    computed_by: str
    doc: str
    missing: str = NOT_APPLICABLE
    censored: str = ""
    label: str = ""
    level: str = "trial"  # "trial": a metrics.csv column; "run": a figure of the report (effort.csv, frames)
    se: str = ""  # the metric that holds this one's standard error (a fitted parameter), '' when none

    @property
    def title(self) -> str:
        return self.label or self.name.replace("_", " ")


@dataclass(frozen=True)
class MetricPattern:
    """A family of columns named by a pattern (``force{i}_magnitude_N`` for every pulse i)."""

    pattern: str  # the name with ``{i}`` where the index goes
    unit: str
    kind: Kind
    better: Better
    computed_by: str
    doc: str
    missing: str = NOT_APPLICABLE

    @property
    def regex(self) -> re.Pattern:
        return re.compile("^" + re.escape(self.pattern).replace(r"\{i\}", r"(\d+)") + "$")

    def metric(self, name: str) -> Metric:
        return Metric(name, self.unit, Table.OTHER, self.kind, self.better, self.computed_by, self.doc, self.missing)
