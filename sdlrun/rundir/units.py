"""The unit of a metric, read from its name's suffix (sdlrun names carry their units: ``force_N``,
``settling_time_s``). Pure Python.

The longest matching suffix wins (``_m_s3`` before ``_s``); names without one are counts or
dimensionless (``""``).
"""

from __future__ import annotations

__all__ = ["unit_of"]

#: suffix → unit, as printed
_SUFFIXES: dict[str, str] = {
    "_m_s3": "m/s³", "_m_s2": "m/s²", "_m_s": "m/s", "_Ns_m": "N s/m", "_N_m": "N/m", "_N_s": "N s",
    "_rad_s3": "rad/s³", "_rad_s": "rad/s", "_Nm": "N m", "_kg": "kg", "_cm": "cm", "_mm": "mm", "_m": "m", "_ms": "ms",
    "_s": "s", "_N": "N", "_J": "J", "_deg": "deg", "_rad": "rad", "_pct_of_peak": "% of peak", "_pct": "%",
    "_hz": "Hz", "_px": "px",
}
_ORDER = sorted(_SUFFIXES, key=len, reverse=True)


def unit_of(name: str) -> str:
    """``unit_of("peak_jerk_m_s3") == "m/s³"``, ``unit_of("steps") == ""``."""
    for suffix in _ORDER:
        if name.endswith(suffix):
            return _SUFFIXES[suffix]
    return ""
