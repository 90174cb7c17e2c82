"""Identification of a scalar mass-spring-damper from a logged force and displacement, without
differentiating the displacement. numpy only.

Integrating F = M ẍ + B ẋ + K x twice from the start of the samples (t₀ = 0):

    ∫₀ᵗ∫₀ˢ F = M x(t) + B ∫₀ᵗ x + K ∫₀ᵗ∫₀ˢ x + c₀ + c₁ t

where c₀ = −M x(0) and c₁ = −(M ẋ(0) + B x(0)) absorb the initial state, so the samples need not
start at rest. (M, B, K, c₀, c₁) is the least-squares solution (columns scaled to unit norm). The
force is taken as held over each period (ZOH, as the loop applies it): ∫₀^{t_k} F = Σ_{j<k} F_j T_j
exactly; the displacement's integrals by the trapezoid rule (error O(T² ẍ)). No derivative enters,
so the estimate is unbiased where a differentiator's smoothing biases M (ζ ≫ 1: the inertial term
is a small share of F) and insensitive to white displacement noise, which integration averages.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["identify_integral", "scaled_lstsq"]

NAN = math.nan


def _cumtrapz(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    out = np.zeros_like(y)
    out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))
    return out


def identify_integral(t_s, F_N, x_m) -> tuple[float, float, float]:
    """(M kg, B N s/m, K N/m) of F = M ẍ + B ẋ + K x over contiguous samples t (n,) s, F (n,) N,
    x (n,) m (module docstring); nan when fewer than 10 samples or the regressors are degenerate."""
    t = np.asarray(t_s, float) - float(np.asarray(t_s, float)[0]) if len(t_s) else np.zeros(0)
    F, x = np.asarray(F_N, float), np.asarray(x_m, float)
    if t.size < 10 or not (np.all(np.isfinite(F)) and np.all(np.isfinite(x))):
        return (NAN, NAN, NAN)
    I1 = np.zeros_like(F)
    I1[1:] = np.cumsum(F[:-1] * np.diff(t))  # ZOH: exact
    I2 = _cumtrapz(I1, t)  # I1 is piecewise linear under ZOH: exact
    X1 = _cumtrapz(x, t)
    X2 = _cumtrapz(X1, t)
    theta = scaled_lstsq(np.column_stack([x, X1, X2, np.ones_like(t), t]), I2)
    if theta is None:
        return (NAN, NAN, NAN)
    M, B, K = theta[:3]
    return float(M), float(B), float(K)


def scaled_lstsq(A: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """argmin ‖A θ − b‖₂ with A's columns scaled to unit norm for conditioning; None when a column is
    zero or A is rank-deficient."""
    scale = np.linalg.norm(A, axis=0)
    if np.any(scale == 0):
        return None
    theta, _, rank, _ = np.linalg.lstsq(A / scale, b, rcond=None)
    return theta / scale if rank == A.shape[1] else None
