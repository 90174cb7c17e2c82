"""Force-pulse profiles (the simulated person's push). numpy only.

A pulse of magnitude F (N) along unit direction u, starting at t0 for a duration D:

* ``step``:      f(t) = F                          for t0 ≤ t < t0 + D
* ``ramp``:      trapezoid, linear rise over r = ramp_s, flat, linear fall over r
* ``half_sine``: f(t) = F sin(π (t − t0) / D)
and 0 outside [t0, t0 + D). The applied force is Σ f_k(t) u_k.

A pulse tied to a *phase* (a name such as ``transit``) has t0 = t_phase + start_s, where t_phase is
the phase's first start on the execution clock (told by :meth:`ForceProfile.start_phase`); until
then the pulse is inactive, and it never acts if its phase never starts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdlrun.choices import PulseShape


@dataclass(frozen=True)
class Pulse:
    direction: np.ndarray  # (3,) unit vector, base/world frame
    magnitude_N: float
    start_s: float  # from the execution start, or from its phase's start
    duration_s: float
    shape: PulseShape
    ramp_s: float  # rise and fall time of a ramp (s)
    phase: str | None = None  # None: start_s is absolute

    def __post_init__(self) -> None:
        object.__setattr__(self, "shape", PulseShape(self.shape))  # an unknown shape raises ValueError

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s

    def magnitude_at(self, tau_s: float) -> float:
        """|f| at pulse time tau_s = t − t0 (0 outside [0, D))."""
        tau = tau_s
        if tau < 0.0 or tau >= self.duration_s:
            return 0.0
        if self.shape is PulseShape.STEP:
            return self.magnitude_N
        if self.shape is PulseShape.HALF_SINE:
            return self.magnitude_N * float(np.sin(np.pi * tau / self.duration_s))
        r = self.ramp_s  # PulseShape.RAMP
        if r <= 0.0:
            return self.magnitude_N
        return self.magnitude_N * min(1.0, tau / r, (self.duration_s - tau) / r)


class ForceProfile:
    """Sum of pulses; ``at(t)`` returns the force vector (N, shape (3,)). The phase-tied pulses'
    clocks start with :meth:`start_phase`."""

    def __init__(self, pulses: list[Pulse]):
        self.pulses = list(pulses)
        self.phase_starts: dict[str, float] = {}
        self._zero = np.zeros(3)

    def start_phase(self, phase: str, t_s: float) -> None:
        """The phase ``phase`` starts at execution time t_s (only its first start counts)."""
        self.phase_starts.setdefault(str(phase), float(t_s))

    def onset_s(self, pulse: Pulse) -> float | None:
        """t0 of a pulse on the execution clock (None: its phase has not started)."""
        if pulse.phase is None:
            return pulse.start_s
        t = self.phase_starts.get(str(pulse.phase))
        return None if t is None else t + pulse.start_s

    def at(self, t_s: float, p_m: np.ndarray | None = None, v_m_s: np.ndarray | None = None) -> np.ndarray:
        """Force at t_s. ``p_m``/``v_m_s`` (the TCP's position and velocity, base frame, as the control
        loop passes them to every force source) are unused by a time profile."""
        f = self._zero
        for p in self.pulses:
            t0 = p.start_s if p.phase is None else self.onset_s(p)
            if t0 is None:
                continue
            m = p.magnitude_at(t_s - t0)
            if m != 0.0:
                f = f + m * p.direction
        return f

    def sample(self, t_s: np.ndarray) -> np.ndarray:
        """The force at each time (N, shape (n, 3))."""
        return np.array([self.at(float(t)) for t in np.asarray(t_s, float)]).reshape(-1, 3)

    def outlasting(self, phase_ends: dict[str, float]) -> list[str]:
        """One line per phase-tied pulse that was still acting when its phase ended
        (``phase_ends``: phase name → end time on the execution clock)."""
        out = []
        for i, p in enumerate(self.pulses):
            t0 = self.onset_s(p) if p.phase is not None else None
            end = phase_ends.get(str(p.phase)) if p.phase is not None else None
            if t0 is None or end is None or t0 + p.duration_s <= end + 1e-9:
                continue
            out.append(f"forces.{i} ({p.magnitude_N:g} N, {p.phase} + {p.start_s:g} s for {p.duration_s:g} s) "
                       f"outlasted its phase by {t0 + p.duration_s - end:.2f} s (the {p.phase} ended at {end:.2f} s)")
        return out

    @property
    def last_release_s(self) -> float | None:
        """End of the last absolute pulse (phase-tied ones have no fixed time)."""
        return max((p.end_s for p in self.pulses if p.phase is None), default=None)

    @property
    def first_onset_s(self) -> float | None:
        return min((p.start_s for p in self.pulses if p.phase is None), default=None)
