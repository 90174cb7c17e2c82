"""The metric registry: every metric defined once (:mod:`.definitions`), its type (:mod:`.registry`),
and the typed ``metrics.csv`` row and table (:mod:`.table`).

Refer to a metric by its record, never by a string spelled again::

    from sdlrun.metrics import METRIC, lookup
    METRIC.max_deviation_cm.unit      # 'cm'
    lookup("force0_magnitude_N").unit # 'N' (a pattern family)

May import: nothing of sdlrun but itself and the shared root pieces; the standard library
(:mod:`.table` uses pandas). Imported by the tasks, the campaign, the report and the docs generator
alike.
"""

from __future__ import annotations

from functools import lru_cache
from types import MappingProxyType

from sdlrun.metrics.definitions import ALL, PATTERNS
from sdlrun.metrics.registry import Metric, UnknownMetric

__all__ = ["METRIC", "Metric", "UnknownMetric", "is_known", "lookup"]

_BY_NAME = MappingProxyType({m.name: m for m in ALL})


class _Names:
    """Attribute access to the metric records: ``METRIC.settling_time_s`` (an unknown name raises
    AttributeError at the line that misspells it)."""

    __slots__ = ()

    def __getattr__(self, name: str) -> Metric:
        try:
            return _BY_NAME[name]
        except KeyError:
            raise AttributeError(f"no metric named {name!r} (sdlrun/metrics/definitions.py)") from None

    def __dir__(self):
        return sorted(_BY_NAME)


METRIC = _Names()


@lru_cache(maxsize=1024)
def lookup(name: str) -> Metric:
    """The metric of a ``metrics.csv`` column or a report figure (pattern families included;
    cached: every cell of metrics.csv asks)."""
    m = _BY_NAME.get(name)
    if m is not None:
        return m
    for p in PATTERNS:
        if p.regex.match(name):
            return p.metric(name)
    raise UnknownMetric(f"{name!r} is not a defined metric (add it to sdlrun/metrics/definitions.py)")


def is_known(name: str) -> bool:
    try:
        lookup(name)
    except UnknownMetric:
        return False
    return True
