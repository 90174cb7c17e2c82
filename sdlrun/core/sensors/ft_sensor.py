"""What a real wrist force sensor reports, given the true reading. numpy only.

Per control period k (period T, clock t_k = kT), for the true force f(t) in the sensor frame S (N):

1. sampling: the sensor samples every n = max(1, round(1/(rate·T))) periods and holds the value
   in between (a sensor at least as fast as the loop gives a fresh sample every period);
2. error at a sample:  y = f + b + ρ t d + ε,  with a constant bias b (drawn once per trial,
   b_i ~ U(−bias_i, bias_i)), a linear drift of rate ρ (N/s) along a random unit direction d
   (drawn once per trial), and white noise ε_i ~ N(0, σ_i²);
3. range: y_i clipped to ±range_i (saturation);
4. resolution: y_i rounded to a multiple of the quantum q (none when q = 0);
5. latency: the reading delivered at period k is the one made at period k − m,
   m = round(latency / T) (before the first m periods, the first reading).

The bias is what a tare at rest removes; drift after the tare is not removed. Profiles and their
sources (datasheets, manuals) are in docs/sensors.md.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

__all__ = ["UNLIMITED_N", "FTSensorModel", "FTSensorSpec"]

#: a sensor range beyond any force a simulated push or contact produces (N)
UNLIMITED_N = 1.0e6


@dataclass(frozen=True)
class FTSensorSpec:
    """A force sensor's error model, force axes of its own frame (from ``sensor`` by sdlrun.experiment.settings)."""

    noise_std_N: tuple[float, float, float]  # σ per axis, per sample
    bias_N: tuple[float, float, float]  # per-trial bias drawn uniformly within ± this, per axis
    drift_N_s: float  # drift rate (N/s) along a per-trial random direction
    rate_hz: float  # sample rate
    latency_s: float  # reading delay
    quantum_N: float  # resolution (0: none)
    range_N: tuple[float, float, float]  # saturation, per axis

    def passes_through(self, dt_s: float) -> bool:
        """True when the reported reading would equal the true one at control period ``dt_s``: no
        noise, bias, drift, latency or quantisation, a fresh sample every period, and a range no
        simulated force reaches (≥ UNLIMITED_N). Then the model can be skipped."""
        fresh = int(round(1.0 / (self.rate_hz * dt_s))) <= 1
        errors = any(self.noise_std_N) or any(self.bias_N) or self.drift_N_s or self.latency_s or self.quantum_N
        return fresh and not errors and min(self.range_N) >= UNLIMITED_N


class FTSensorModel:
    """Turns the true reading (N, sensor frame) into the reported one, one control period at a time."""

    def __init__(self, spec: FTSensorSpec, dt_s: float, rng: np.random.Generator):
        self.spec, self.dt_s = spec, float(dt_s)
        self.sigma = np.asarray(spec.noise_std_N, float)
        self.range = np.asarray(spec.range_N, float)
        self.every = max(1, int(round(1.0 / (spec.rate_hz * dt_s))))
        self.delay = int(round(spec.latency_s / dt_s))
        self.rng = rng
        self.bias = rng.uniform(-1.0, 1.0, 3) * np.asarray(spec.bias_N, float) if any(spec.bias_N) else np.zeros(3)
        d = rng.normal(size=3) if spec.drift_N_s else np.array([1.0, 0.0, 0.0])
        self.drift = spec.drift_N_s * d / np.linalg.norm(d)
        self._noisy = bool(np.any(self.sigma > 0))
        self._k = 0
        self._held = np.zeros(3)
        self._queue: deque[np.ndarray] = deque(maxlen=self.delay + 1)

    def read(self, f_true_N: np.ndarray) -> np.ndarray:
        """The reported force (3,) for this period, given the true force (3,) now."""
        if self._k % self.every == 0:
            y = f_true_N + self.bias + (self._k * self.dt_s) * self.drift
            if self._noisy:
                y = y + self.rng.normal(0.0, 1.0, 3) * self.sigma
            y = np.clip(y, -self.range, self.range)
            q = self.spec.quantum_N
            if q > 0.0:
                y = np.round(y / q) * q
            self._held = y
        self._k += 1
        queue = self._queue
        if not queue:
            queue.extend([self._held] * self.delay)
        queue.append(self._held)
        return queue[0]
