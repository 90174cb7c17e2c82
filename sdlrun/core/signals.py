"""Smoothing differentiation of sampled signals (Savitzky–Golay), for the Table II metrics.

A Savitzky–Golay filter fits, in a sliding window of w = 2m + 1 samples, the least-squares
polynomial of order p and returns its value or its d-th derivative at the window's centre:

    y⁽ᵈ⁾(t_k) ≈ d! c_d / Δtᵈ,   c = argmin Σ_{i=−m}^{m} (y_{k+i} − Σ_j c_j iʲ)²

It is exact for polynomials of order ≤ p (so the third derivative of a cubic is exact with p ≥ 3)
and attenuates noise above roughly f ≈ (p + 1) / (3.2 w Δt). Near the ends ``mode="interp"`` fits
one polynomial to the first/last window. The window is given in seconds and rounded to an odd
sample count; the defaults (0.05 s, p = 3) are documented in docs/metrics.md.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import savgol_filter

__all__ = ["savgol_window_samples", "savgol_derivatives"]


def savgol_window_samples(window_s: float, dt_s: float, polyorder: int, n: int) -> int:
    """Odd window length (samples) nearest ``window_s``, at least polyorder + 2, at most n (0 if too short)."""
    w = max(int(round(window_s / dt_s)), polyorder + 2)
    w += 1 - w % 2
    if w > n:
        w = n - (1 - n % 2)
    return w if w > polyorder else 0


def savgol_derivatives(y: np.ndarray, dt_s: float, window_s: float = 0.05, polyorder: int = 3,
                       orders: tuple[int, ...] = (0, 1, 2)) -> list[np.ndarray]:
    """Smoothed y and its derivatives of the given orders along axis 0 (y: (n,) or (n, k), uniform dt_s).

    Returns one array shaped like y per order (units of y / sᵈ); all-NaN when the signal is
    shorter than polyorder + 1 samples.
    """
    y = np.asarray(y, dtype=float)
    w = savgol_window_samples(window_s, dt_s, polyorder, y.shape[0])
    if w == 0:
        return [np.full_like(y, np.nan) for _ in orders]
    return [savgol_filter(y, w, polyorder, deriv=d, delta=dt_s, axis=0, mode="interp") for d in orders]
