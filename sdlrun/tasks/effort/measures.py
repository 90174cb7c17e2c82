"""What one pull cost the operator, from its log (numpy only beside the config it reads):

    W = ∫ F_h · ẋ dt                (J: the hand's work on the tool, trapezoid; ẋ by central differences)
    F̄ = mean ‖F_h‖,  F̂ = max ‖F_h‖  (N, over the whole pull: the reach and the hold after it)

The task is done (``reached``) when the tool ends within :data:`REACH_TOLERANCE` of the reach
distance along u; a pull that did not reach has no effort to compare (its figures are kept, the
reductions against it are empty). A hand whose force oscillates or bounces is flagged
(:func:`hand_oscillation`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sdlrun.core.analysis.oscillation import OscillationGuard
from sdlrun.experiment.schema import Experiment

__all__ = ["BOUNCE_SHARE", "REACH_TOLERANCE", "PullMeasures", "hand_oscillation", "pull_measures"]

#: the task is done when the tool ends within this share of the reach distance
REACH_TOLERANCE = 0.1
#: a hand that pushes back against its own pull by this share of its peak pull has bounced
BOUNCE_SHARE = 0.2


@dataclass(frozen=True)
class PullMeasures:
    """The operator's cost of one pull (module docstring): J, N, m, s."""

    reached: bool = False
    distance_m: float = math.nan  # where the tool ended along u
    work_J: float = math.nan
    mean_force_N: float = math.nan
    peak_force_N: float = math.nan


def pull_measures(*, t_s: np.ndarray, x_m: np.ndarray, F_hand_N: np.ndarray, x0_m: np.ndarray, u: np.ndarray,
                  distance_m: float) -> PullMeasures:
    """:class:`PullMeasures` of a logged pull: t (n,) s, tool position x (n, 3) m, hand force (n, 3) N."""
    t, x, F = np.asarray(t_s, float), np.asarray(x_m, float), np.asarray(F_hand_N, float)
    if t.size < 3:
        return PullMeasures()
    v = np.gradient(x, t, axis=0)
    power = np.einsum("ij,ij->i", F, v)
    end = float((x[-1] - np.asarray(x0_m, float)) @ u)
    norm = np.linalg.norm(F, axis=1)
    return PullMeasures(reached=bool(abs(end - distance_m) <= REACH_TOLERANCE * distance_m), distance_m=end,
                        work_J=float(np.trapezoid(power, t)), mean_force_N=float(norm.mean()),
                        peak_force_N=float(norm.max()))


def hand_oscillation(t_s: np.ndarray, F_N: np.ndarray, u: np.ndarray, exp: Experiment) -> str:
    """Why the hand's force oscillated during a pull, or "": the stability guard's test
    (:class:`~sdlrun.core.analysis.oscillation.OscillationGuard`) over the logged hand force, or a bounce —
    the force along the pull reversing by more than ``BOUNCE_SHARE`` of its peak (a stiff grip
    ringing against the tool's mass: its "effort" is then no steady pull)."""
    g = exp.controller.stability_guard
    guard = OscillationGuard(1.0 / exp.controller.rate_hz, g.amplitude_N, g.min_frequency_hz)
    for t, f in zip(t_s, F_N, strict=True):
        why = guard.update(float(t), f)
        if why:
            return why.removeprefix("unstable: ")
    F_u = np.asarray(F_N, float) @ u
    if F_u.size < 3:
        return ""
    peak, back = float(F_u.max()), float(-F_u.min())
    if peak > 0 and back > BOUNCE_SHARE * peak:
        c = F_u - F_u.mean()
        crossings = int(np.sum(np.sign(c[1:]) != np.sign(c[:-1])))
        freq = crossings / (2.0 * (float(t_s[-1]) - float(t_s[0]))) if t_s[-1] > t_s[0] else float("nan")
        return (f"bounced: the hand's force along the pull swung from {peak:.1f} N to {-back:.1f} N "
                f"(≈ {freq:.1f} Hz)")
    return ""
