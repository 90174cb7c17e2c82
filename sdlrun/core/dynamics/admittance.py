"""The admittance law of the paper (eq10, eq13, eq14) and its discretisation. numpy/scipy only.

Per translational axis i (diagonal gains), with Δx = x_cmd − x_d the admittance displacement:

    M_i Δẍ_i + B_i Δẋ_i + K_i Δx_i = F_i                                   (eq10)
    x_cmd = x_d + Δx                                                        (eq13)
    M_i > 0,  B_i > 0,  K_i ≥ 0                                             (eq14)

In state form s = [Δx, Δẋ]ᵀ:  ṡ = A s + b F,  A = [[0, 1], [−K/M, −B/M]],  b = [0, 1/M]ᵀ.

Discretisations at the control period T (force held constant over a period):

* ``zoh`` (default): exact zero-order hold, s⁺ = e^{AT} s + (∫₀ᵀ e^{Aτ} dτ) b F. It reproduces the
  continuous response to a piecewise-constant force exactly, and it is stable for every gain that
  passes eq14, at any T. This is why it is the default.
* ``semi_implicit`` (symplectic Euler): Δẋ⁺ = Δẋ + T (F − B Δẋ − K Δx)/M, then Δx⁺ = Δx + T Δẋ⁺.
  Cheaper to reason about on a real controller, but it goes unstable for stiff, light or heavily
  damped targets at low rates: :func:`check_discrete_stability` refuses such gains.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sdlrun.choices import Discretisation

__all__ = [
    "AdmittanceFilter",
    "AdmittanceGains",
    "check_discrete_stability",
    "eq14_violation",
    "discrete_matrices",
]


def _diag3(value: float | tuple[float, ...] | list[float], name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.size == 1:
        arr = np.repeat(arr, 3)
    if arr.size != 3:
        raise ValueError(f"{name} must be a scalar or 3 values (x, y, z), got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def eq14_violation(name: str, value) -> str | None:
    """Why a diagonal gain breaks eq14 (None: it holds): ``M_d`` and ``B_d`` > 0, ``K_d`` >= 0, finite,
    on every axis. ``value`` a scalar or a 3-sequence. The one statement of eq14 (the config's
    validator and :meth:`AdmittanceGains.from_diagonal` both call it)."""
    values = [float(c) for c in np.ravel(np.asarray(value, float))]
    strict = name != "K_d"
    if any((c <= 0) if strict else (c < 0) for c in values) or not all(math.isfinite(c) for c in values):
        shown = tuple(value) if isinstance(value, (tuple, list)) else value
        return f"eq14 requires {name} {'> 0' if strict else '>= 0'} (finite) on every axis, got {shown}"
    return None


@dataclass(frozen=True)
class AdmittanceGains:
    """Diagonal target inertia M (kg), damping B (N s/m) and stiffness K (N/m), each shape (3,)."""

    M: np.ndarray
    B: np.ndarray
    K: np.ndarray

    @classmethod
    def from_diagonal(cls, M, B, K) -> AdmittanceGains:
        """Build from scalars or 3-vectors; raises ValueError when eq14 fails (M ≻ 0, B ≻ 0, K ⪰ 0)."""
        for name, v in (("M_d", M), ("B_d", B), ("K_d", K)):
            why = eq14_violation(name, v)
            if why:
                raise ValueError(why)
        return cls(_diag3(M, "M_d"), _diag3(B, "B_d"), _diag3(K, "K_d"))

    @property
    def damping_ratio(self) -> np.ndarray:
        """ζ = B / (2 √(K M)); inf where K = 0."""
        with np.errstate(divide="ignore"):
            return self.B / (2.0 * np.sqrt(self.K * self.M))

    @property
    def natural_frequency_rad_s(self) -> np.ndarray:
        """ω_n = √(K / M)."""
        return np.sqrt(self.K / self.M)

    def poles(self, axis: int) -> np.ndarray:
        """Roots of M s² + B s + K for one axis (1/s)."""
        return np.roots([self.M[axis], self.B[axis], self.K[axis]])


def discrete_matrices(gains: AdmittanceGains, dt_s: float, method: Discretisation) -> tuple[np.ndarray, np.ndarray]:
    """Per-axis discrete update s⁺ = Ad s + bd F. Returns Ad shape (3, 2, 2), bd shape (3, 2)."""
    method = Discretisation(method)  # an unknown name raises ValueError
    from scipy.linalg import expm  # here, not at import: the CLI loads the schema (and this module) on every call

    Ad = np.empty((3, 2, 2))
    bd = np.empty((3, 2))
    T = float(dt_s)
    for i in range(3):
        M, B, K = gains.M[i], gains.B[i], gains.K[i]
        if method is Discretisation.ZOH:
            aug = np.zeros((3, 3))
            aug[:2, :2] = [[0.0, 1.0], [-K / M, -B / M]]
            aug[1, 2] = 1.0 / M
            E = expm(aug * T)
            Ad[i], bd[i] = E[:2, :2], E[:2, 2]
        else:  # Discretisation.SEMI_IMPLICIT
            a = 1.0 - T * B / M
            Ad[i] = [[1.0 - T * T * K / M, T * a], [-T * K / M, a]]
            bd[i] = [T * T / M, T / M]
    return Ad, bd


def check_discrete_stability(
    gains: AdmittanceGains, dt_s: float, method: Discretisation, task_gain_1_s: float | None = None
) -> tuple[bool, str]:
    """Is the admittance update stable and resolvable at control period ``dt_s``?

    Checks, per axis: the spectral radius of Ad is below 1 (the integrator mode λ = 1 is allowed
    when K = 0, where the free position is meant to drift); the fastest continuous pole satisfies
    |s|·T ≤ 0.5 (a time constant of at least two control periods, so the closed loop can follow
    Δx with its one-period sensor lag); and the Cartesian feedback gain satisfies K_task·T ≤ 0.5.
    Returns (ok, reason).
    """
    Ad, _ = discrete_matrices(gains, dt_s, method)
    axes = "xyz"
    for i in range(3):
        lam = np.abs(np.linalg.eigvals(Ad[i]))
        if gains.K[i] == 0:
            lam = lam[np.abs(lam - 1.0) > 1e-9] if np.any(np.abs(lam - 1.0) <= 1e-9) else lam
        rho = float(lam.max()) if lam.size else 0.0
        if rho >= 1.0:
            return False, (
                f"{method} admittance update is unstable on axis {axes[i]} at {1 / dt_s:g} Hz "
                f"(spectral radius {rho:.4f} >= 1): raise rate_hz, use discretisation zoh, or soften gains"
            )
        fastest = float(np.max(np.abs(gains.poles(i))))
        if fastest * dt_s > 0.5:
            return False, (
                f"admittance pole at {fastest:.1f} 1/s on axis {axes[i]} is too fast for {1 / dt_s:g} Hz "
                f"(|s|*T = {fastest * dt_s:.2f} > 0.5): raise M_d or rate_hz"
            )
    if task_gain_1_s is not None and task_gain_1_s * dt_s > 0.5:
        return False, (
            f"task_gain_1_s = {task_gain_1_s:g} is too high for {1 / dt_s:g} Hz (K_task*T = "
            f"{task_gain_1_s * dt_s:.2f} > 0.5)"
        )
    return True, "stable"


class AdmittanceFilter:
    """Discrete eq10 for the three translational axes; state Δx (m) and Δẋ (m/s), base frame.

    ``step(F)`` advances one control period with the force F (N, shape (3,)) held constant over it,
    as a 6×6 block update s⁺ = Φ s + Γ F with s = [Δx, Δẋ] (so one step costs two small matmuls).
    """

    def __init__(self, gains: AdmittanceGains, dt_s: float, method: Discretisation):
        Ad, bd = discrete_matrices(gains, dt_s, method)
        self.gains = gains
        self.dt_s = float(dt_s)
        self._Phi = np.zeros((6, 6))
        self._Gam = np.zeros((6, 3))
        for i in range(3):
            idx = [i, 3 + i]
            self._Phi[np.ix_(idx, idx)] = Ad[i]
            self._Gam[idx, i] = bd[i]
        self.state = np.zeros(6)

    def reset(self, dx_m: np.ndarray | None = None, dxdot_m_s: np.ndarray | None = None) -> None:
        self.state = np.zeros(6)
        if dx_m is not None:
            self.state[:3] = dx_m
        if dxdot_m_s is not None:
            self.state[3:] = dxdot_m_s

    @property
    def dx_m(self) -> np.ndarray:
        return self.state[:3]

    @property
    def dxdot_m_s(self) -> np.ndarray:
        return self.state[3:]

    def step(self, force_N: np.ndarray) -> np.ndarray:
        """Advance one period; returns the new state [Δx (3), Δẋ (3)] (a view, do not keep)."""
        self.state = self._Phi @ self.state + self._Gam @ force_N
        return self.state
