"""Segment monitors of a grasp trial (see :data:`sdlrun.control.loop.Monitor`).

They see only what the controller sees (the measured force, the tool and nominal positions), never
the ground-truth pulse list.
"""

from __future__ import annotations

import numpy as np


class ReleaseMonitor:
    """Ends the transit when a push has been felt (‖F_meas‖ > push_threshold_N) and then released
    (‖F_meas‖ < release_threshold_N for release_hold_s): the cue to replan from where the arm is."""

    def __init__(self, grasp, rate_hz: float):
        self.push2 = grasp.push_threshold_N**2
        self.rel2 = grasp.release_threshold_N**2
        self.need = max(1, int(round(grasp.release_hold_s * rate_hz)))
        self.pushed = False
        self.quiet = 0

    def __call__(self, t_s: float, p: np.ndarray, p_d: np.ndarray, f_meas: np.ndarray) -> str | None:
        f2 = float(f_meas @ f_meas)
        if f2 > self.push2:
            self.pushed, self.quiet = True, 0
        elif self.pushed and f2 < self.rel2:
            self.quiet += 1
            if self.quiet >= self.need:
                return f"push released at t = {t_s:.3f} s"
        return None


class RecoveryMonitor:
    """Ends the wait at the pre-grasp when no push is felt and ‖x − x_d‖ < recovery_tolerance_m,
    both for release_hold_s."""

    def __init__(self, grasp, rate_hz: float):
        self.rel2 = grasp.release_threshold_N**2
        self.tol2 = grasp.recovery_tolerance_m**2
        self.need = max(1, int(round(grasp.release_hold_s * rate_hz)))
        self.ok = 0

    def __call__(self, t_s: float, p: np.ndarray, p_d: np.ndarray, f_meas: np.ndarray) -> str | None:
        d = p - p_d
        if float(f_meas @ f_meas) < self.rel2 and float(d @ d) < self.tol2:
            self.ok += 1
            if self.ok >= self.need:
                return f"recovered at t = {t_s:.3f} s"
        else:
            self.ok = 0
        return None


class PushMonitor:
    """Ends the approach as soon as a push is felt (‖F_meas‖ > push_threshold_N)."""

    def __init__(self, grasp):
        self.push2 = grasp.push_threshold_N**2

    def __call__(self, t_s: float, p: np.ndarray, p_d: np.ndarray, f_meas: np.ndarray) -> str | None:
        return f"push felt at t = {t_s:.3f} s" if float(f_meas @ f_meas) > self.push2 else None
