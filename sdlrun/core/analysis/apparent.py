"""What a person pushing the tool feels, from the two identifications of one push, and when a
step response has a plateau to overshoot. numpy only.

**Apparent lag.** A loop that responds to the applied force F_a after a delay τ (sensing, filter,
actuation) realises (M s² + B s + K) X = e^{−sτ} F_a, so to second order in τ the force the person
applies and the motion obey F_a ≈ [K + (B + Kτ) s + (M + Bτ + Kτ²/2) s²] X: the *apparent* mass
M_app = M + Bτ + Kτ²/2 and damping B_app = B + Kτ, with (M, B, K) what the controller realises from
its own input. Given both fits, τ solves K/2 τ² + B τ − (M_app − M) = 0 (τ = (M_app − M)/B without
a spring); negative when the apparent mass is below the controller's (a lead).
"""

from __future__ import annotations

import math

import numpy as np

from sdlrun.core.analysis.identify import Fit

__all__ = ["PLATEAU_TOLERANCE", "apparent_lag_s", "apparent_lag_se_s", "delayed_apparent_mass_kg", "plateau_s",
           "sensing_offset_N"]

#: a push holds a plateau while it stays within this share of its value at release
PLATEAU_TOLERANCE = 0.05
#: the sensing chain's transients around a push (filter, latency) are over this long after it (s)
TRANSIENT_S = 0.1


def apparent_lag_s(*, apparent: Fit, controller: Fit) -> float:
    """τ (s) of the delayed-loop model (module docstring) from the apparent and controller-side
    fits; nan when a mass or the controller's damping is undefined."""
    dM, B = apparent.M_kg - controller.M_kg, controller.B_Ns_m
    K = controller.K_N_m if math.isfinite(controller.K_N_m) else 0.0
    if not (math.isfinite(dM) and math.isfinite(B) and B > 0):
        return math.nan
    if K <= 0:
        return dM / B
    disc = B * B + 2.0 * K * dM
    return (-B + math.sqrt(disc)) / K if disc >= 0 else math.nan


def apparent_lag_se_s(*, apparent: Fit, controller: Fit) -> float:
    """The standard error of :func:`apparent_lag_s` to first order, √(SE(M_app)² + SE(M_c)²) / B_c
    (the damping's own error is a smaller share); nan when either mass's SE is unknown."""
    B = controller.B_Ns_m
    if not (math.isfinite(B) and B > 0):
        return math.nan
    return math.hypot(apparent.M_se_kg, controller.M_se_kg) / B


def delayed_apparent_mass_kg(*, M_kg: float, B_Ns_m: float, K_N_m: float, lag_s: float) -> float:
    """M_app = M + Bτ + Kτ²/2: the mass a person feels through a loop that lags the push by τ (s)."""
    return M_kg + B_Ns_m * lag_s + 0.5 * K_N_m * lag_s * lag_s


def sensing_offset_N(t_s, F_applied_N, F_meas_N, onset_s: float, release_s: float) -> np.ndarray:
    """The offset (n,) N the controller's force carries and the push does not — the sensor's residual
    bias and drift after the tare — as the line through F_m − F_a over the samples at rest (before
    the onset and after the release, :data:`TRANSIENT_S` clear of the push's own transients); a
    constant with rest on one side only, zeros with none. Signals along one axis, (n,)."""
    t = np.asarray(t_s, float)
    d = np.asarray(F_meas_N, float) - np.asarray(F_applied_N, float)
    before, after = t < onset_s - TRANSIENT_S, t > release_s + TRANSIENT_S
    rest = before | after
    if rest.sum() < 2:
        return np.zeros_like(t)
    if before.sum() >= 2 and after.sum() >= 2:
        slope, intercept = np.polyfit(t[rest], d[rest], 1)
        return intercept + slope * t
    return np.full_like(t, float(np.mean(d[rest])))


def plateau_s(t_s, F_u_N) -> float:
    """The push's plateau (s): the longest stretch over which |F_u| stays within
    :data:`PLATEAU_TOLERANCE` of its peak (about one sample for a half-sine, which peaks and falls;
    the hold time for a step or ramp)."""
    t, F = np.asarray(t_s, float), np.abs(np.asarray(F_u_N, float))
    if t.size < 2 or not np.any(F > 0):
        return 0.0
    held = np.r_[False, F >= (1.0 - PLATEAU_TOLERANCE) * F.max(), False].astype(np.int8)
    edges = np.diff(held)
    starts, ends = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0] - 1
    return float(np.max(t[ends] - t[starts]))
