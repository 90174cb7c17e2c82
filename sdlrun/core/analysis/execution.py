"""One logged execution cut to its live span, its deviation from the reference and the
Savitzky–Golay estimates of it: what each part of :func:`sdlrun.core.analysis.metrics.interaction_metrics`
reads. numpy only."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from sdlrun.core.analysis.estimators import force_at_samples
from sdlrun.core.analysis.segments import piece_starts, piecewise_derivatives

if TYPE_CHECKING:
    from sdlrun.core.analysis.metrics import MetricSettings

__all__ = ["Execution", "execution"]


@dataclass
class Execution:
    """One logged execution cut to its live span, its deviation and the Savitzky–Golay estimates
    (base frame, SI units): what each part of
    :func:`~sdlrun.core.analysis.metrics.interaction_metrics` reads."""

    t: np.ndarray  # (n,) s
    x: np.ndarray  # (n, 3) m
    xd: np.ndarray  # (n, 3) m
    Fa: np.ndarray  # (n, 3) N, applied
    Fm: np.ndarray  # (n, 3) N, measured
    dev: np.ndarray  # (n, 3) m, x − x_d
    dx_s: np.ndarray  # (n, 3) smoothed deviation
    dv: np.ndarray  # (n, 3) its velocity
    da: np.ndarray  # (n, 3) its acceleration
    dj: np.ndarray  # (n, 3) its jerk
    Fm_s: np.ndarray  # (n, 3) smoothed measured force at the samples
    ok: np.ndarray  # (n,) bool: the derivatives are defined (no segment start or jump inside the fit)
    starts: np.ndarray  # segment starts
    dt: float  # median sample period (s)
    onset: float  # s
    release: float  # s


def execution(t, x, xd, Fa, Fm, *, breaks, win: tuple[float, float], s: MetricSettings) -> Execution:
    """The deviation and its Savitzky–Golay estimates, piecewise between segment starts and jumps."""
    dt = float(np.median(np.diff(t)))
    dev = x - xd
    starts = piece_starts(xd, breaks)
    (dx_s, dv, da, dj), ok = piecewise_derivatives(dev, dt, s.savgol_window_s, s.savgol_polyorder, (0, 1, 2, 3),
                                                   starts)
    (Fm_s,), _ = piecewise_derivatives(force_at_samples(Fm), dt, s.savgol_window_s, s.savgol_polyorder, (0,),
                                       starts)
    return Execution(t, x, xd, Fa, Fm, dev, dx_s, dv, da, dj, Fm_s, ok, starts, dt, *win)
