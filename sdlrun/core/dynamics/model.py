"""Closed-form mass-spring-damper responses (eq10 with x_d fixed), for verification and reports.

For M ẍ + B ẋ + K x = F(t), x(0) = ẋ(0) = 0, with ω_n = √(K/M) and ζ = B / (2√(KM)):

* step of height F (K > 0): x(t) = (F/K) [1 − e^{−ζω_n t} (cos ω_d t + ζ/√(1−ζ²) sin ω_d t)],
  ω_d = ω_n √(1−ζ²) when ζ < 1; the critically and over-damped forms use the real poles
  p₁,₂ = ω_n(−ζ ± √(ζ²−1)):  x(t) = (F/K) [1 + (p₂ e^{p₁t} − p₁ e^{p₂t}) / (p₁ − p₂)].
* any sampled force: :func:`response_to_force` propagates the exact matrix exponential over each
  sample interval with the force held (zero-order hold), which is exact for a piecewise-constant
  force such as the one a fixed-step simulator applies.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

__all__ = ["predict_deviation", "predict_response", "response_to_force", "settling_time_after", "static_deflection_m",
           "step_response"]


def static_deflection_m(F_N: float, K_N_m: float) -> float:
    """Δx_static = F / K (inf for K = 0)."""
    return float("inf") if K_N_m == 0 else F_N / K_N_m


def step_response(M: float, B: float, K: float, F: float, t_s: np.ndarray) -> np.ndarray:
    """Displacement (m) at times t_s (s) for a force step F (N) applied at t = 0 from rest."""
    t = np.asarray(t_s, dtype=float)
    if K == 0:
        a = B / M  # x = F/B (t − (1 − e^{−at})/a)
        return F / B * (t - (1.0 - np.exp(-a * t)) / a)
    wn = np.sqrt(K / M)
    zeta = B / (2.0 * np.sqrt(K * M))
    xs = F / K
    if zeta < 1.0 - 1e-9:
        wd = wn * np.sqrt(1.0 - zeta**2)
        return xs * (1.0 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * t)))
    if zeta <= 1.0 + 1e-9:
        return xs * (1.0 - np.exp(-wn * t) * (1.0 + wn * t))
    r = np.sqrt(zeta**2 - 1.0)
    p1, p2 = wn * (-zeta + r), wn * (-zeta - r)
    return xs * (1.0 + (p2 * np.exp(p1 * t) - p1 * np.exp(p2 * t)) / (p1 - p2))


def response_to_force(M: float, B: float, K: float, t_s: np.ndarray, F_N: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact response of one axis to a force sampled at t_s and held until the next sample.

    Returns (x_m, xdot_m_s), each shaped like t_s; x(t_0) = ẋ(t_0) = 0. The force sample F[k]
    acts over [t_k, t_{k+1}); the state at t_k reflects forces F[0..k−1].
    """
    t = np.asarray(t_s, dtype=float)
    F = np.asarray(F_N, dtype=float)
    n = t.size
    x = np.zeros(n)
    v = np.zeros(n)
    if n < 2:
        return x, v
    A = np.array([[0.0, 1.0, 0.0], [-K / M, -B / M, 1.0 / M], [0.0, 0.0, 0.0]])
    dts = np.diff(t)
    h0 = round(float(dts[0]), 12)
    if np.all(np.round(dts, 12) == h0):  # uniform sampling (every logged run): a prefix scan, no loop
        E = expm(A * h0)
        s = _zoh_scan(E[:2, :2], np.outer(F[: n - 1], E[:2, 2]))
        x[1:], v[1:] = s[:, 0], s[:, 1]
        return x, v
    cache: dict[float, np.ndarray] = {}
    s = np.zeros(2)
    for k in range(n - 1):
        h = round(float(dts[k]), 12)
        E = cache.get(h)
        if E is None:
            E = cache[h] = expm(A * h)
        s = E[:2, :2] @ s + E[:2, 2] * F[k]
        x[k + 1], v[k + 1] = s
    return x, v


def _zoh_scan(Phi: np.ndarray, u: np.ndarray) -> np.ndarray:
    """s[k] = Σ_{j≤k} Φ^{k−j} u[j] for every k (u: (m, 2)), i.e. the recurrence s[k] = Φ s[k−1] + u[k]
    from s[−1] = 0, as a Hillis–Steele prefix scan: after the step with offset d each row holds the
    sum over its last 2d inputs; ⌈log₂ m⌉ vectorised steps, and only bounded powers Φ^d of a stable
    (or marginally stable) Φ are ever formed, so nothing overflows."""
    y = np.array(u, dtype=float)
    P = np.array(Phi, dtype=float)
    d = 1
    while d < len(y):
        y[d:] += y[:-d] @ P.T  # the right side is evaluated from the previous step's rows first
        P = P @ P
        d *= 2
    return y


def predict_response(M, B, K, t_s: np.ndarray, F_N: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form deviation (m) and its rate (m/s), each (n, 3), of the diagonal target model driven
    by a logged force (shape (n, 3)), axis by axis with :func:`response_to_force`."""
    M3, B3, K3 = (np.broadcast_to(np.asarray(v, float), (3,)) for v in (M, B, K))
    F = np.asarray(F_N, float).reshape(-1, 3)
    xv = [response_to_force(M3[i], B3[i], K3[i], t_s, F[:, i]) for i in range(3)]
    return np.stack([x for x, _ in xv], axis=1), np.stack([v for _, v in xv], axis=1)


def predict_deviation(M, B, K, t_s: np.ndarray, F_N: np.ndarray) -> np.ndarray:
    """Closed-form deviation (m, shape (n, 3)): the first half of :func:`predict_response`."""
    return predict_response(M, B, K, t_s, F_N)[0]


def settling_time_after(t_s: np.ndarray, x: np.ndarray, t_release_s: float, band_fraction: float,
                        floor_m: float = 0.0) -> float:
    """Time after ``t_release_s`` from which |x| stays within max(band·peak, floor) (s); nan if never."""
    t = np.asarray(t_s)
    ax = np.abs(np.asarray(x))
    peak = float(ax.max()) if ax.size else 0.0
    band = max(band_fraction * peak, floor_m)
    after = t >= t_release_s
    outside = np.nonzero(after & (ax > band))[0]
    if outside.size == 0:
        return 0.0
    last = outside[-1]
    if last + 1 >= t.size:
        return float("nan")
    return float(t[last + 1] - t_release_s)
