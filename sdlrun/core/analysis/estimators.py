"""The estimators Table II's metrics are made of, numpy/scipy only: the push's window and axis, the
force-tracking residual of eq10, settling and recovery from the final value, the rest spread and
its window correction, the log decrement, energy and work, overshoots. Each takes arrays (base
frame, SI units) and returns a number; :mod:`sdlrun.core.analysis.metrics` composes them.
"""

from __future__ import annotations

import math

import numpy as np

from sdlrun.core.analysis.identify import scaled_lstsq

__all__ = ["damping_ratio_from_gains", "deviation_overshoot_pct", "energy_dissipated_J", "force_at_samples",
           "force_axis", "force_tracking_rmse_N", "force_work_J", "identify_second_order", "log_decrement_zeta",
           "pooled_spread_m", "pulse_window", "rest_spread_m", "settling_from_final", "slow_time_constant_s",
           "velocity_overshoot_pct", "window_mean_factor"]

NAN = math.nan


def pulse_window(t_s: np.ndarray, F_N: np.ndarray, threshold_N: float) -> tuple[float, float] | None:
    """(onset, release) times (s): first sample with ‖F‖ > threshold, and the sample after the last one."""
    active = np.nonzero(np.linalg.norm(F_N, axis=1) > threshold_N)[0]
    if active.size == 0:
        return None
    last = active[-1]
    release = t_s[last + 1] if last + 1 < t_s.size else t_s[last]
    return float(t_s[active[0]]), float(release)


def force_axis(F_N: np.ndarray) -> np.ndarray:
    """u = ∫F dt / ‖∫F dt‖ (uniform sampling); zero vector when there is no net force."""
    s = np.asarray(F_N, float).sum(axis=0)
    n = float(np.linalg.norm(s))
    return s / n if n > 0 else np.zeros(3)


def force_tracking_rmse_N(F_N, dx_m, dv_m_s, da_m_s2, M, B, K) -> float:
    """RMSE (N) of F − (M Δẍ + B Δẋ + K Δx) over the samples given (3-D norm, diagonal gains)."""
    r = np.asarray(F_N) - (np.asarray(M) * da_m_s2 + np.asarray(B) * dv_m_s + np.asarray(K) * dx_m)
    return float(np.sqrt(np.mean(np.sum(r * r, axis=1)))) if len(r) else NAN


def identify_second_order(F_N, x_m, v_m_s, a_m_s2) -> tuple[float, float, float]:
    """Least-squares (M, B, K) of the scalar model F = M ẍ + B ẋ + K x over the given samples.

    Solves min ‖[ẍ ẋ x] θ − F‖₂ (columns scaled to unit norm for conditioning); nan when the
    regressors are rank-deficient (e.g. no motion).
    """
    A = np.column_stack([a_m_s2, v_m_s, x_m])
    f = np.asarray(F_N, float)
    if A.shape[0] < 3 or not np.all(np.isfinite(A)):
        return (NAN, NAN, NAN)
    theta = scaled_lstsq(A, f)
    if theta is None:
        return (NAN, NAN, NAN)
    M, B, K = theta
    return float(M), float(B), float(K)


def damping_ratio_from_gains(M: float, B: float, K: float) -> float:
    """ζ = B / (2 √(K M)); nan unless M > 0 and K > 0."""
    return B / (2.0 * math.sqrt(K * M)) if M > 0 and K > 0 else NAN


def log_decrement_zeta(t_s, x_m, v_m_s, t_release_s: float, floor_m: float) -> float:
    """ζ from the logarithmic decrement of the free response after release (nan if < 2 extrema).

    Extrema are where the smoothed velocity changes sign, |x| > floor; successive extrema are half
    a period apart and alternate in sign, so δ_½ = ln(|x_k| / |x_{k+1}|) = π ζ / √(1 − ζ²) and

        ζ = δ_½ / √(π² + δ_½²)

    averaged over the consecutive pairs found.
    """
    after = np.nonzero(np.asarray(t_s) > t_release_s)[0]
    if after.size < 3:
        return NAN
    v = np.asarray(v_m_s)[after]
    x = np.asarray(x_m)[after]
    idx = np.nonzero(np.sign(v[1:]) != np.sign(v[:-1]))[0] + 1
    ext = [x[i] for i in idx if abs(x[i]) > floor_m]
    # an oscillation: consecutive extrema on opposite sides of the equilibrium (noise around an
    # offset makes same-side extrema, which are no decrement)
    d = [math.log(abs(a) / abs(b)) for a, b in zip(ext[:-1], ext[1:], strict=True) if a * b < 0 and abs(a) > abs(b)]
    if not d:
        return NAN
    delta = float(np.mean(d))
    return delta / math.sqrt(math.pi**2 + delta**2)


def energy_dissipated_J(t_s, dv_m_s, B) -> float:
    """∫ Σ_i B_i Δẋ_i² dt (J), trapezoidal rule."""
    p = np.sum(np.asarray(B) * np.asarray(dv_m_s) ** 2, axis=1)
    return float(np.trapezoid(p, t_s)) if len(p) > 1 else NAN


def force_work_J(t_s, F_N, v_m_s) -> float:
    """∫ F · ẋ dt (J): work done by the force on the tool, trapezoidal rule."""
    p = np.sum(np.asarray(F_N) * np.asarray(v_m_s), axis=1)
    return float(np.trapezoid(p, t_s)) if len(p) > 1 else NAN


def velocity_overshoot_pct(peak_speed_m_s: float, model_peak_speed_m_s: float) -> float:
    """100 (v_peak / v_model − 1), signed: how much faster (> 0) or slower (< 0) than the closed-form
    model the tool moved (never clipped: a clip at zero turns noise scatter into a bias)."""
    if not model_peak_speed_m_s > 0 or not math.isfinite(peak_speed_m_s):
        return NAN
    return 100.0 * (peak_speed_m_s / model_peak_speed_m_s - 1.0)


def deviation_overshoot_pct(x_u_m, t_s, t_release_s: float) -> float:
    """100 (max Δ_u before release / Δ_u at release − 1), ≥ 0: the step overshoot when the pulse
    lasts long enough for the response to settle (nan if the deviation at release is ~0)."""
    before = np.asarray(t_s) < t_release_s
    if not before.any():
        return NAN
    xb = np.asarray(x_u_m)[before]
    level = xb[-1]
    if abs(level) < 1e-9:
        return NAN
    return max(0.0, 100.0 * (float(np.max(xb * np.sign(level))) / abs(level) - 1.0))


def force_at_samples(F_N: np.ndarray) -> np.ndarray:
    """The force at the sample instants, (F[k−1] + F[k]) / 2 (F[−1] = 0).

    A logged force sample F[k] acts over the period after t_k (zero-order hold), so the state at
    t_k has seen F up to t_k⁻; the smooth force that a differentiator pairs with it is the mean of
    the held values on either side (without this a half-period lag biases the identified mass).
    """
    F = np.asarray(F_N, float)
    prev = np.vstack([np.zeros((1,) + F.shape[1:]), F[:-1]])
    return 0.5 * (prev + F)


def _contiguous_span(mask: np.ndarray) -> slice:
    idx = np.nonzero(mask)[0]
    return slice(int(idx[0]), int(idx[-1]) + 1) if idx.size else slice(0, 0)


def settling_from_final(t_s, dev_m, valid, t_release_s: float, band_m: float, final_window_s: float) -> float:
    """Settling time after release relative to the final value (python-control's ``step_info`` and
    MATLAB's convention): with Δ_f the median of the (filtered) deviation Δ (n, 3) over the last
    ``final_window_s`` of the valid samples, the time from release after which ‖Δ − Δ_f‖ ≤ band
    holds to the end (s). nan (censored: not settled within the log) when the final stretch itself
    spreads beyond the band, or when the last valid sample is outside it."""
    t, d = np.asarray(t_s, float), np.asarray(dev_m, float)
    ok = np.asarray(valid, bool) & np.all(np.isfinite(d), axis=1)
    idx = np.nonzero(ok)[0]
    if idx.size < 2:
        return NAN
    tail = idx[t[idx] >= t[idx[-1]] - final_window_s]
    final = np.median(d[tail], axis=0)
    e = np.linalg.norm(d - final, axis=1)
    if float(np.max(e[tail])) > band_m:
        return NAN
    outside = idx[(t[idx] >= t_release_s) & (e[idx] > band_m)]
    if outside.size == 0:
        return 0.0
    nxt = idx[idx > outside[-1]]
    return float(t[nxt[0]] - t_release_s) if nxt.size else NAN


def rest_spread_m(dev_m: np.ndarray) -> float:
    """σ of the deviation at rest: the RMS distance √(mean ‖Δ − Δ̄‖²) of the samples (n, 3) from their mean
    (m); for isotropic noise of σ per axis, √3 σ."""
    d = np.asarray(dev_m, float)
    return float(np.sqrt(np.mean(np.sum((d - d.mean(axis=0)) ** 2, axis=1)))) if len(d) else 0.0


def window_mean_factor(window_s: float, correlation_s: float) -> float:
    """The share of a stationary process's variance that its sample variance about the window mean
    keeps, for an exponential autocorrelation ρ(τ) = e^{−|τ|/τ_c} sampled densely over a window L:

        E[s²] / σ² = 1 − g(L/τ_c),   g(r) = (2/r) (1 − (1 − e^{−r}) / r)

    (1 for white noise, τ_c → 0; → 0 as the window shrinks to a correlation time). Clamped to
    [0.2, 1] so a short window never inflates an estimate more than √5 times."""
    if not correlation_s > 0 or not math.isfinite(correlation_s):
        return 1.0
    r = window_s / correlation_s
    if r <= 0:
        return 0.2
    g = (2.0 / r) * (1.0 - (1.0 - math.exp(-r)) / r)
    return min(1.0, max(0.2, 1.0 - g))


def pooled_spread_m(groups: list[np.ndarray], dt_s: float = 0.0, correlation_s: float = 0.0) -> float:
    """:func:`rest_spread_m` pooled over groups of samples (each about its own mean; groups of ≤ 10
    samples ignored): √(Σ nᵢ σᵢ² / cᵢ / Σ nᵢ), cᵢ = :func:`window_mean_factor` of the group's
    duration nᵢ·dt_s and the motion's correlation time (1: no correction); 0 without any group."""
    groups = [g for g in groups if len(g) > 10]
    n = sum(len(g) for g in groups)
    if not n:
        return 0.0
    var = sum(len(g) * rest_spread_m(g) ** 2 / window_mean_factor(len(g) * dt_s, correlation_s) for g in groups)
    return math.sqrt(var / n)


def slow_time_constant_s(M: float, B: float, K: float) -> float:
    """1 / the slowest decay rate of M s² + B s + K (s): the correlation time of the noise-driven
    motion of the target dynamics (the slow real pole when overdamped, 1/(ζ ω_n) when not); inf
    without a spring."""
    if not (M > 0 and K > 0):
        return math.inf
    rate = min(abs(r.real) for r in np.roots([M, B, K]))
    return 1.0 / rate if rate > 0 else math.inf


def _rms(r: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum(r * r, axis=1)))) if len(r) else NAN


