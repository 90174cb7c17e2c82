"""Identification of a scalar mass-spring-damper from a logged force and displacement, without
differentiating the displacement, with a standard error per parameter. numpy only.

Integrating F = M ẍ + B ẋ + K x twice from the start of the samples (t₀ = 0):

    ∫₀ᵗ∫₀ˢ F = M x(t) + B ∫₀ᵗ x + K ∫₀ᵗ∫₀ˢ x + c₀ + c₁ t

where c₀ = −M x(0) and c₁ = −(M ẋ(0) + B x(0)) absorb the initial state, so the samples need not
start at rest. (M, B, K, c₀, c₁) is the least-squares solution (columns scaled to unit norm). The
force is taken as held over each period (ZOH): ∫₀^{t_k} F = Σ_{j<k} F_{j+lead} T_j exactly, where
``force_lead`` says which logged sample acted over [t_j, t_{j+1}] (0: the sample at its start, as
a push is applied; 1: the next one, the loop's timing for the force it measured — docs/metrics.md).
The displacement's integrals by the trapezoid rule (error O(T² ẍ)). No derivative enters, so the
estimate is unbiased where a differentiator's smoothing biases M (ζ ≫ 1) and insensitive to white
displacement noise, which integration averages.

**Standard errors.** The residual e = b − Aθ of the twice-integrated model holds a force noise n
integrated twice and a displacement noise ν, e ≈ C C n − (M + B C) ν (C the trapezoid integral),
so the ordinary least-squares errors, which assume white e, would be optimistic by orders of
magnitude. Instead Cov θ = (AᵀA)⁻¹ (GᵀG σ²_n + HᵀH σ²_ν) (AᵀA)⁻¹ with G = Cᵀ Cᵀ A and H = (M + B Cᵀ) A
(a sandwich estimator), σ²_ν from the displacement's second difference and σ²_n, the force noise's
long-run variance, from the residual's second difference at a coarse lag (:func:`_noise_variances`).
Checked against the scatter over 40 noise seeds (tests/test_identification.py).

**Undefined results** (:attr:`Fit.problem`, the parameter left nan): K̂ less than 2 standard
errors from zero has no stiffness to identify, and so has a spring carrying under 1 % of the rms
force — the model is refitted without a spring and K̂ is empty; K̂, M̂ or B̂ more than 2 SE below
zero is non-physical and every parameter is empty; a parameter ≤ 0 or whose SE exceeds half its
value is not identified (empty, the others kept).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Fit", "identify_integral", "scaled_lstsq"]

NAN = math.nan
#: a parameter within this many standard errors of zero is not distinguished from zero
ZERO_SE = 2.0
#: a spring whose force (K̂ · rms x) is below this share of the rms force is no stiffness
MIN_SPRING_SHARE = 0.01
#: a parameter whose standard error exceeds this share of its value is not identified
MAX_RELATIVE_SE = 0.5


@dataclass(frozen=True)
class Fit:
    """M̂ (kg), B̂ (N s/m), K̂ (N/m) and their standard errors; nan where undefined, with the
    reasons in ``problems`` ({parameter: why}; parameter "M", "B" or "K")."""

    M_kg: float = NAN
    B_Ns_m: float = NAN
    K_N_m: float = NAN
    M_se_kg: float = NAN
    B_se_Ns_m: float = NAN
    K_se_N_m: float = NAN
    problems: tuple[tuple[str, str], ...] = ()

    def problem(self, parameter: str) -> str:
        """Why ``parameter`` ("M", "B", "K") is empty ('' when it has a value)."""
        return dict(self.problems).get(parameter, "")

    @property
    def damping_ratio(self) -> float:
        """ζ = B̂ / (2√(K̂ M̂)); nan when any of the three is undefined."""
        M, B, K = self.M_kg, self.B_Ns_m, self.K_N_m
        return B / (2.0 * math.sqrt(K * M)) if all(math.isfinite(v) for v in (M, B, K)) and K * M > 0 else NAN


def _cumtrapz(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    out = np.zeros_like(y)
    out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))
    return out


def _reverse_cumtrapz(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The adjoint of :func:`_cumtrapz` (column-wise): (Cᵀ y) for out = C y."""
    h = np.diff(t)[:, None] if y.ndim == 2 else np.diff(t)
    out = np.zeros_like(y)
    # out_k = Σ_j C_jk y_j with C_jk = h_{k}/2 (j > k) + h_{k-1}/2 (k ≥ 1, j ≥ k)
    tail = np.cumsum(y[::-1], axis=0)[::-1]  # Σ_{j ≥ k} y_j
    out[:-1] += 0.5 * h * tail[1:]
    out[1:] += 0.5 * h * tail[1:]
    return out


def _ols(A: np.ndarray, b: np.ndarray, t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """(θ, standard errors) of min ‖Aθ − b‖ with b = ∫∫F and θ = (M, B, K, ...): the covariance of a
    force noise integrated twice and a displacement noise in the residual (module docstring)."""
    theta = scaled_lstsq(A, b)
    if theta is None:
        return None
    scale = np.linalg.norm(A, axis=0)
    As = A / scale
    P = np.linalg.pinv(As.T @ As)
    var_n, var_nu = _noise_variances(b - A @ theta, x, t, abs(float(theta[0])), abs(float(theta[1])))
    G = _reverse_cumtrapz(_reverse_cumtrapz(As, t), t)  # Cᵀ Cᵀ A: e's force part is C C n
    M, B = float(theta[0]), float(theta[1])
    H = M * As + B * _reverse_cumtrapz(As, t)  # Lᵀ A, e's displacement part −(M + B C) ν (K C C ν: negligible)
    cov_s = P @ (G.T @ G * var_n + H.T @ H * var_nu) @ P
    return theta, np.sqrt(np.clip(np.diag(cov_s), 0.0, None)) / scale


def _noise_variances(e: np.ndarray, x: np.ndarray, t: np.ndarray, M: float, B: float) -> tuple[float, float]:
    """(σ²_n (N²) per sample of the force noise, long-run; σ²_ν (m²) of the displacement noise).

    σ_ν from the displacement's second difference (1.4826 MAD / √6: the motion's own ẍT² is below any
    sensor's noise). σ²_n from the residual's second difference at a coarse lag m (n/30 samples, at
    least 10), where the force part's variance σ²_n T (2/3)(mT)³ outgrows the displacement part's
    6 M² σ²_ν + 2 B² σ²_ν m T², which is subtracted."""
    dt = float(np.median(np.diff(t)))
    d2x = np.diff(x, 2)
    var_nu = (1.4826 * float(np.median(np.abs(d2x - np.median(d2x))))) ** 2 / 6.0 if d2x.size else 0.0
    m = max(10, e.size // 30)
    if e.size < 2 * m + 1:
        m = max(1, (e.size - 1) // 2)
    d2e = e[2 * m:] - 2.0 * e[m:-m] + e[:-2 * m]
    displacement = 6.0 * M * M * var_nu + 2.0 * B * B * var_nu * m * dt * dt
    var_n = max(float(np.mean(d2e * d2e)) - displacement, 0.0) / (dt * (2.0 / 3.0) * (m * dt) ** 3)
    return var_n, var_nu


def identify_integral(t_s, F_N, x_m, *, force_lead: int = 0) -> Fit:
    """:class:`Fit` of F = M ẍ + B ẋ + K x over contiguous samples t (n,) s, F (n,) N, x (n,) m
    (module docstring); every value nan when fewer than 10 samples or the regressors are degenerate."""
    t = np.asarray(t_s, float) - float(np.asarray(t_s, float)[0]) if len(t_s) else np.zeros(0)
    F, x = np.asarray(F_N, float), np.asarray(x_m, float)
    if t.size < 10 or not (np.all(np.isfinite(F)) and np.all(np.isfinite(x))):
        return Fit(problems=tuple((p, "too few samples to fit") for p in "MBK"))
    if force_lead:
        F = np.r_[F[force_lead:], np.repeat(F[-1], force_lead)]
    I1 = np.zeros_like(F)
    I1[1:] = np.cumsum(F[:-1] * np.diff(t))  # ZOH: exact
    I2 = _cumtrapz(I1, t)  # I1 is piecewise linear under ZOH: exact
    X1 = _cumtrapz(x, t)
    X2 = _cumtrapz(X1, t)
    nuisance = [np.ones_like(t), t]
    full = _ols(np.column_stack([x, X1, X2, *nuisance]), I2, t, x)
    if full is None:
        return Fit(problems=tuple((p, "degenerate regressors (no motion)") for p in "MBK"))
    (M, B, K), (sM, sB, sK) = full[0][:3], full[1][:3]
    problems: dict[str, str] = {}
    if K < -ZERO_SE * sK:
        return _non_physical(f"K̂ = {K:.4g} ± {sK:.2g} N/m < 0")
    spring_share = K * float(np.sqrt(np.mean(x * x))) / max(float(np.sqrt(np.mean(F * F))), 1e-300)
    if K < ZERO_SE * sK:  # no stiffness to identify: refit without the spring
        problems["K"] = f"no stiffness: K̂ = {K:.3g} ± {sK:.2g} N/m, less than {ZERO_SE:g} standard errors from 0"
    elif spring_share < MIN_SPRING_SHARE:
        problems["K"] = (f"no stiffness: K̂ = {K:.3g} N/m carries {spring_share:.1e} of the force "
                         f"(< {MIN_SPRING_SHARE:.0%})")
    if "K" in problems:
        problems["K"] += " (fitted without it)"
        free = _ols(np.column_stack([x, X1, *nuisance]), I2, t, x)
        if free is None:
            return Fit(problems=tuple((p, "degenerate regressors (no motion)") for p in "MBK"))
        (M, B), (sM, sB) = free[0][:2], free[1][:2]
        K = sK = NAN
    if M < -ZERO_SE * sM:
        return _non_physical(f"M̂ = {M:.4g} ± {sM:.2g} kg < 0")
    if B < -ZERO_SE * sB:
        return _non_physical(f"B̂ = {B:.4g} ± {sB:.2g} N s/m < 0")
    values = {"M": [M, sM, "kg"], "B": [B, sB, "N s/m"], "K": [K, sK, "N/m"]}
    for name, (v, se, unit) in values.items():
        if math.isfinite(v) and (v <= 0 or se > MAX_RELATIVE_SE * abs(v)):
            problems[name] = f"not identified: {name}̂ = {v:.3g} ± {se:.2g} {unit} (SE > {MAX_RELATIVE_SE:.0%} of it)"
            values[name][0] = NAN
    (M, sM, _), (B, sB, _), (K, sK, _) = values.values()
    return Fit(float(M), float(B), float(K), float(sM), float(sB), float(sK), tuple(problems.items()))


def _non_physical(why: str) -> Fit:
    return Fit(problems=tuple((p, f"non-physical fit: {why}") for p in "MBK"))


def scaled_lstsq(A: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """argmin ‖A θ − b‖₂ with A's columns scaled to unit norm for conditioning; None when a column is
    zero or A is rank-deficient."""
    scale = np.linalg.norm(A, axis=0)
    if np.any(scale == 0):
        return None
    theta, _, rank, _ = np.linalg.lstsq(A / scale, b, rcond=None)
    return theta / scale if rank == A.shape[1] else None
