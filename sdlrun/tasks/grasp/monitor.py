"""Segment monitors of a grasp trial (see :class:`sdlrun.control.protocols.Monitor`).

They see only what the controller sees (the measured force, the tool and nominal positions), never
the ground-truth pulse list. Each decides on the measured force low-passed once more at
``grasp.monitor_filter_hz`` (y⁺ = y + α (F_meas − y), α = 1 − exp(−2π f_c T)), so that sensor
noise does not read as a push or hide a release.
"""

from __future__ import annotations

import numpy as np

from sdlrun.core.dynamics.wrench import lowpass_alpha


class _Smoothed:
    """The monitors' low-passed force (N, base frame)."""

    def __init__(self, grasp, rate_hz: float):
        self.alpha = lowpass_alpha(grasp.monitor_filter_hz, 1.0 / rate_hz)
        self.y = np.zeros(3)

    def smooth2(self, f_meas: np.ndarray) -> float:
        """|y|² after this period's update."""
        self.y = self.y + self.alpha * (f_meas - self.y)
        return float(self.y @ self.y)


class ReleaseMonitor(_Smoothed):
    """Ends the transit when a push has been felt (‖F‖ > push_threshold_N) and then released
    (‖F‖ < release_threshold_N for release_hold_s): the cue to replan from where the arm is."""

    def __init__(self, grasp, rate_hz: float):
        super().__init__(grasp, rate_hz)
        self.push2 = grasp.push_threshold_N**2
        self.rel2 = grasp.release_threshold_N**2
        self.need = max(1, int(round(grasp.release_hold_s * rate_hz)))
        self.pushed = False
        self.quiet = 0

    def __call__(self, t_s: float, p: np.ndarray, p_d: np.ndarray, f_meas: np.ndarray) -> str | None:
        f2 = self.smooth2(f_meas)
        if f2 > self.push2:
            self.pushed, self.quiet = True, 0
        elif self.pushed and f2 < self.rel2:
            self.quiet += 1
            if self.quiet >= self.need:
                return f"push released at t = {t_s:.3f} s"
        return None


class RecoveryMonitor(_Smoothed):
    """Ends the wait at the pre-grasp when no push is felt and ‖x − x_d‖ < recovery_tolerance_m,
    both for release_hold_s."""

    def __init__(self, grasp, rate_hz: float):
        super().__init__(grasp, rate_hz)
        self.rel2 = grasp.release_threshold_N**2
        self.tol2 = grasp.recovery_tolerance_m**2
        self.need = max(1, int(round(grasp.release_hold_s * rate_hz)))
        self.ok = 0

    def __call__(self, t_s: float, p: np.ndarray, p_d: np.ndarray, f_meas: np.ndarray) -> str | None:
        d = p - p_d
        if self.smooth2(f_meas) < self.rel2 and float(d @ d) < self.tol2:
            self.ok += 1
            if self.ok >= self.need:
                return f"recovered at t = {t_s:.3f} s"
        else:
            self.ok = 0
        return None


class DescentMonitor(_Smoothed):
    """Ends the descent on contact or on a push. *Contact*: the force against the motion
    (F · −motion_dir) exceeds ``contact_force_N`` and outweighs the force across it (the fingers met
    something below); a *push*: any other ‖F‖ > push_threshold_N. ``contact`` tells which ended it."""

    def __init__(self, grasp, rate_hz: float, motion_dir: np.ndarray):
        super().__init__(grasp, rate_hz)
        self.push2 = grasp.push_threshold_N**2
        self.contact_N = grasp.contact_force_N
        self.back = -np.asarray(motion_dir, float) / np.linalg.norm(motion_dir)
        self.contact = False

    def __call__(self, t_s: float, p: np.ndarray, p_d: np.ndarray, f_meas: np.ndarray) -> str | None:
        f2 = self.smooth2(f_meas)
        against = float(self.y @ self.back)
        if against > 0.0 and against**2 > f2 - against**2:  # mostly against the motion: contact building up
            if against > self.contact_N:
                self.contact = True
                return f"contact felt at t = {t_s:.3f} s ({against:.1f} N against the descent)"
            return None
        return f"push felt at t = {t_s:.3f} s" if f2 > self.push2 else None
