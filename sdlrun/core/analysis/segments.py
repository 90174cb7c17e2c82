"""Derivatives that never cross a reference discontinuity. numpy only.

A logged execution is cut into *pieces* wherever the reference jumps (a replan restarts the
nominal x_d from where the person left the arm; the admittance state is reset) or the segment
changes (``breaks``). Each piece is differentiated on its own (Savitzky–Golay,
:func:`~sdlrun.core.analysis.signals.savgol_derivatives`), and the samples within half a filter window of
an internal cut are marked invalid, so no metric differentiates across a jump:

    piece boundaries = {k : ‖x_d[k] − x_d[k−1]‖ > max(JUMP_FLOOR_M, JUMP_FACTOR · median_k ‖Δx_d‖)} ∪ breaks
"""

from __future__ import annotations

import numpy as np

from sdlrun.core.analysis.signals import savgol_derivatives, savgol_window_samples

__all__ = ["JUMP_FACTOR", "JUMP_FLOOR_M", "piece_starts", "piecewise_derivatives"]

#: a reference step of at least this much in one sample is a jump (m): 2 mm in 2 ms is 1 m/s,
#: beyond the planner's speeds
JUMP_FLOOR_M = 2e-3
#: ... or this many times the reference's median step, when it moves fast
JUMP_FACTOR = 10.0


def piece_starts(xd_m: np.ndarray, breaks: np.ndarray | None = None) -> np.ndarray:
    """Indices k > 0 where a new piece starts: a jump of x_d (n, 3) between k − 1 and k, or
    ``breaks[k]`` (bool (n,), e.g. a segment change). Sorted, unique."""
    xd = np.asarray(xd_m, float).reshape(len(xd_m), -1)
    if xd.shape[0] < 2:
        return np.zeros(0, int)
    step = np.linalg.norm(np.diff(xd, axis=0), axis=1)
    threshold = max(JUMP_FLOOR_M, JUMP_FACTOR * float(np.median(step)))
    starts = set((np.nonzero(step > threshold)[0] + 1).tolist())
    if breaks is not None:
        b = np.asarray(breaks, bool)
        starts |= set(np.nonzero(b[1:])[0] + 1)
    return np.array(sorted(starts), int)


def piecewise_derivatives(y: np.ndarray, dt_s: float, window_s: float, polyorder: int, orders: tuple[int, ...],
                          starts: np.ndarray) -> tuple[list[np.ndarray], np.ndarray]:
    """(the smoothed y and its derivatives of ``orders``, each shaped like y (n, …), differentiated
    piece by piece; valid (n,) bool): False within half a window of an internal cut and on pieces
    too short for the filter (their values are nan)."""
    y = np.asarray(y, float)
    n = y.shape[0]
    out = [np.full_like(y, np.nan) for _ in orders]
    valid = np.zeros(n, bool)
    edges = [0, *[int(s) for s in starts if 0 < s < n], n]
    half = savgol_window_samples(window_s, dt_s, polyorder, n) // 2
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        if b - a < 2 * half + 1 or b - a <= polyorder + 1:
            continue
        for o, d in zip(out, savgol_derivatives(y[a:b], dt_s, window_s, polyorder, orders), strict=True):
            o[a:b] = d
        lo = a + (half if a > 0 else 0)
        hi = b - (half if b < n else 0)
        valid[lo:hi] = True
    return out, valid
