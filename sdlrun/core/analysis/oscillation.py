"""An online detector of a growing or sustained oscillation of the measured force: the signature of
an admittance loop gone unstable (a sensor delay the inertia compensation cannot follow, a joint
loop with too little margin), recognised before the force limit is reached. Pure Python, per
control period: O(1) work per axis.

Per base axis, the measured force F (N) is high-passed by subtracting its exponential moving average
(time constant ``1 / (2π f_min)``), h = F − F̄. Between sign changes of h a *half-cycle* keeps its
extremum p and its duration. Only half-cycles shorter than ``1 / (2 f_min)`` count (a push, its
release and the target's own response are far slower). The loop is declared unstable when

* *fast growth*: ``FAST_HALF_CYCLES`` (4) consecutive counted half-cycles, each |pₖ| ≥ 1.5 |pₖ₋₁|,
  the last ≥ A, or
* *sustained*: ``SUSTAINED_HALF_CYCLES`` (6) consecutive counted half-cycles, each |pₖ| ≥ 0.9 |pₖ₋₂|
  (the half-cycle of the same sign one cycle before), all ≥ A/2 and one of the last two ≥ A, the
  full cycles (consecutive pairs of half-cycles) lasting alike,

and for fast growth the half-cycles last alike (the longest at most ``REGULARITY`` = 1.5 times
the shortest: a periodic oscillation, where the spike of a push's onset or of an impact lasts far
longer than the noise half-cycles before it). The sustained test compares like with like — each
half with its own sign's, each full cycle with the others — because an oscillation need not be
symmetric: a tool bouncing on a stiff surface (a limit cycle of the contact, measured: 0 to 32 N
at 20 Hz) presses briefly and flies longer. A is the amplitude threshold (``amplitude_N``, well
above the sensor's noise). A decaying ringing (|pₖ| < 0.9 |pₖ₋₁|) never qualifies. The reason names
the axis, the frequency (1 / (2 · mean half duration)), the growth per half-cycle and the amplitude.
"""

from __future__ import annotations

import math
from collections import deque

__all__ = ["BounceGuard", "FAST_GROWTH", "FAST_HALF_CYCLES", "REGULARITY", "SUSTAINED_HALF_CYCLES", "OscillationGuard"]

#: consecutive half-cycles, each at least FAST_GROWTH times its predecessor, that make fast growth
FAST_HALF_CYCLES = 4
FAST_GROWTH = 1.5
#: an oscillation's half-cycles last alike: the longest at most this many times the shortest
REGULARITY = 1.5
#: consecutive non-decaying half-cycles that make a sustained oscillation
SUSTAINED_HALF_CYCLES = 6
#: a half-cycle at least this share of its predecessor does not decay
NOT_DECAYING = 0.9
#: a sustained oscillation growing at least this much per half-cycle is called growing
GROWING = 1.05
_AXES = "xyz"


def _regular(halves: list[tuple[float, float]]) -> bool:
    """The half-cycles last alike (a periodic oscillation, not noise around a step or an impact)."""
    d = [h for _, h in halves]
    return min(d) > 0 and max(d) <= REGULARITY * min(d)


def _regular_cycles(halves: list[tuple[float, float]]) -> bool:
    """The full cycles (consecutive pairs of half-cycles) last alike: periodic, its halves possibly unequal."""
    d = [a[1] + b[1] for a, b in zip(halves[:-1], halves[1:], strict=True)]
    return min(d) > 0 and max(d) <= REGULARITY * min(d)


class _Axis:
    __slots__ = ("mean", "sign", "peak", "start_s", "halves")

    def __init__(self):
        self.mean = 0.0
        self.sign = 0
        self.peak = 0.0
        self.start_s = 0.0
        self.halves: deque[tuple[float, float]] = deque(maxlen=SUSTAINED_HALF_CYCLES)  # (|peak| N, duration s)


class OscillationGuard:
    """Feed it every control period's measured force (:meth:`update`); it returns why the loop is
    unstable, or None. ``period_s`` the control period, ``amplitude_N`` A, ``min_frequency_hz`` f_min."""

    def __init__(self, period_s: float, amplitude_N: float, min_frequency_hz: float):
        self.T = float(period_s)
        self.A = float(amplitude_N)
        self.max_half_s = 0.5 / float(min_frequency_hz)
        self.alpha = 1.0 - math.exp(-self.T * 2.0 * math.pi * float(min_frequency_hz))
        self.axes = [_Axis(), _Axis(), _Axis()]

    def reset(self) -> None:
        self.axes = [_Axis(), _Axis(), _Axis()]

    def update(self, t_s: float, f_N) -> str | None:
        """One period: t (s) and the measured force (3,) N, base axes. Inlined per axis (the hot
        path: one multiply-add and one comparison per axis unless a half-cycle ends)."""
        alpha = self.alpha
        for i, a in enumerate(self.axes):
            f = float(f_N[i])
            a.mean += alpha * (f - a.mean)
            h = f - a.mean
            if h > 0.0:
                s = 1
            elif h < 0.0:
                s = -1
            else:
                continue
            if s == a.sign:
                if abs(h) > abs(a.peak):
                    a.peak = h
                continue
            why = self._half_cycle_ends(i, a, t_s) if a.sign != 0 else None
            a.sign, a.peak, a.start_s = s, h, t_s
            if why:
                return why
        return None

    def _half_cycle_ends(self, i: int, a: _Axis, t: float) -> str | None:
        duration = t - a.start_s
        if duration > self.max_half_s:  # too slow for an oscillation: the history restarts
            a.halves.clear()
            return None
        a.halves.append((abs(a.peak), duration))
        return self._judge(i, t)

    def _judge(self, i: int, t: float) -> str | None:
        halves = list(self.axes[i].halves)
        fast = halves[-FAST_HALF_CYCLES:]
        if len(fast) == FAST_HALF_CYCLES and _regular(fast):
            ps = [p for p, _ in fast]
            if ps[-1] >= self.A and all(b >= FAST_GROWTH * a for a, b in zip(ps[:-1], ps[1:], strict=True)):
                return self._reason(i, t, fast, "growing")
        if len(halves) == SUSTAINED_HALF_CYCLES and _regular_cycles(halves):
            ps = [p for p, _ in halves]
            steady = all(b >= NOT_DECAYING * a for a, b in zip(ps[:-2], ps[2:], strict=True))
            if max(ps[-2:]) >= self.A and min(ps) >= 0.5 * self.A and steady:
                return self._reason(i, t, halves, None)
        return None

    def _reason(self, i: int, t: float, halves: list[tuple[float, float]], kind: str | None) -> str:
        """The reason; ``kind`` None: growing from GROWING per half-cycle, else sustained."""
        ps = [p for p, _ in halves][-3:]  # the growth of the last half-cycles (the first may be the filter's warm-up)
        freq = 1.0 / (2.0 * sum(d for _, d in halves) / len(halves))
        growth = (ps[-1] / ps[0]) ** (1.0 / (len(ps) - 1)) if ps[0] > 0 else math.inf
        kind = kind or ("growing" if growth >= GROWING else "sustained")
        return (f"unstable: a {kind} {freq:.1f} Hz oscillation of the measured force along {_AXES[i]} "
                f"(×{growth:.2f} per half-cycle, {ps[-1]:.1f} N) at t = {t:.3f} s")


class BounceGuard:
    """The contact's limit cycle: a tool that leaves a surface and strikes it again and again, as hard.
    A contact lasts while the measured normal force stays above ``release_N`` once it passed
    ``impact_N``; its peak is its impact. ``max_bounces`` consecutive contacts each struck at least
    ``NOT_DECAYING`` (0.9) times as hard as the one *two* before declare the loop unstable — two,
    because a limit cycle may alternate a hard strike with a light one (measured: 20 N and 5.8 N
    at 13 Hz, M_d 1.5 kg on 2·10⁴ N/m with a 6 ms sensor delay), which a comparison with the one
    just before reads as decay; a decaying series (a stable loop's bounces after a hard impact,
    either pattern) never qualifies. Slower than the oscillation guard's band: a heavy admittance
    bounces at ~1.5 Hz."""

    def __init__(self, impact_N: float, release_N: float, max_bounces: int):
        self.impact_N, self.release_N, self.max_bounces = float(impact_N), float(release_N), int(max_bounces)
        self.touching, self.peak, self.streak = False, 0.0, 0
        self.impacts: deque[float] = deque(maxlen=2)  # the last two contacts' peaks (N), oldest first

    def update(self, t_s: float, f_normal_N: float) -> str | None:
        """One period: t (s) and the measured force along the surface's outward normal (N)."""
        if self.touching:
            self.peak = max(self.peak, f_normal_N)
            if f_normal_N >= self.release_N:
                return None
            self.touching = False  # a contact ended: judge its impact against the one two before
            two_before = self.impacts[0] if len(self.impacts) == 2 else None
            self.impacts.append(self.peak)
            self.streak = self.streak + 1 if two_before is not None and self.peak >= NOT_DECAYING * two_before else 0
            if self.streak >= self.max_bounces:
                return (f"unstable: the tool bounced {self.streak + 2} times on the surface without decaying (a "
                        f"contact limit cycle, last impact {self.peak:.1f} N) at t = {t_s:.3f} s")
        elif f_normal_N > self.impact_N:
            self.touching, self.peak = True, f_normal_N
        return None
