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

import math

import numpy as np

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
    return [_savgol(y, w, polyorder, d, dt_s) for d in orders]


def _savgol(y: np.ndarray, w: int, p: int, d: int, dt: float) -> np.ndarray:
    """The d-th derivative of the order-p least-squares fit in each window of w samples, at its
    centre; in the first and last half-window, of the fit to the first/last window at each sample
    (scipy.signal.savgol_filter's ``mode="interp"``, reproduced in numpy; a test compares)."""
    m = w // 2
    i = np.arange(-m, m + 1, dtype=float)
    V = np.vander(i, p + 1, increasing=True)  # V[k, j] = i_k^j
    pinv = np.linalg.pinv(V)  # rows: the polynomial's coefficients from the window's samples
    c = pinv[d] * (math.factorial(d) / dt**d)
    flat = y.reshape(y.shape[0], -1)
    out = np.empty_like(flat)
    n = flat.shape[0]
    if n > 2 * m:  # interior: correlation with the centre-derivative weights
        windows = np.lib.stride_tricks.sliding_window_view(flat, w, axis=0)  # (n - w + 1, k, w)
        out[m:n - m] = windows @ c
    # edges: derivative of the edge window's fit, evaluated at each of its samples
    D = np.zeros((w, p + 1))
    for j in range(d, p + 1):
        D[:, j] = math.factorial(j) / math.factorial(j - d) * i**(j - d)
    E = (D @ pinv) / dt**d  # (w, w): value at sample k of the d-th derivative of the fit
    out[:m] = E[:m] @ flat[:w]
    out[n - m:] = E[m + 1:] @ flat[n - w:]
    return out.reshape(y.shape)
