"""Contact with a compliant surface (``task: contact``): the geometry, the closed form of the steady
contact force, and the contact metrics of a logged trial. numpy only.

Steady state. The tool's reference x_d lies a depth d beyond the surface along the inward normal
−n. The admittance (eq10) at rest gives K_d Δx = F, the surface F = K_e δ (penetration δ), the
tool sits at x_cmd = x_d + Δx (the joint loop's integral action removes the tracking error at
rest), and δ = d − Δx along n. Solving the two springs in series:

    F_ss = K_d K_e / (K_d + K_e) · d                                 (contact_force_closed_form_N)

with K_d the admittance stiffness along n. K_d = 0 (free floating) gives F_ss = 0: the
admittance yields until the force vanishes.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from sdlrun.choices import ContactSurface

__all__ = ["ContactGeometry", "ContactMetrics", "closed_form_contact_force_N", "contact_geometry", "oscillation_decay",
           "contact_metrics", "normal_axis", "settled_band_N", "surface_normal", "DECAY_BLOCK_S", "DECAYING_SHARE",
           "IMPACT_SKIP_S", "REST_MARGIN_S"]


@dataclass(frozen=True)
class ContactGeometry:
    """Where the surface and the reference are, base frame B (m); ``normal_B`` outward (unit)."""

    normal_B: np.ndarray
    surface_point_B_m: np.ndarray  # on the face, below/ahead of the probe at the start
    start_B_m: np.ndarray  # the TCP at the start pose
    reference_B_m: np.ndarray  # the TCP reference in contact: the probe's tip depth_m beyond the face
    depth_m: float


def surface_normal(surface: ContactSurface) -> np.ndarray:
    """The outward unit normal (base frame) of a table pad (+z) or a wall facing the robot (−x)."""
    return np.array([0.0, 0.0, 1.0]) if surface is ContactSurface.TABLE else np.array([-1.0, 0.0, 0.0])


def normal_axis(surface: ContactSurface) -> int:
    """The base axis (0 x, 1 y, 2 z) the surface's normal lies along."""
    return int(np.argmax(np.abs(surface_normal(surface))))


def contact_geometry(p_B_tcp0: np.ndarray, surface: ContactSurface, gap_m: float, depth_m: float,
                     probe_radius_m: float) -> ContactGeometry:
    """The surface ``gap_m`` from the ball probe (radius r, centred at the TCP) at the start pose,
    along −n: a table (n = +z) under it, or a wall (n = −x) ahead of it; the reference TCP
    ``depth_m`` beyond the face: x_d = p₀ − (gap + depth) n."""
    n = surface_normal(surface)
    p0 = np.asarray(p_B_tcp0, float)
    face = p0 - (probe_radius_m + gap_m) * n
    return ContactGeometry(n, face, p0, p0 - (gap_m + depth_m) * n, float(depth_m))


def closed_form_contact_force_N(K_d_N_m: float, K_e_N_m: float, depth_m: float) -> float:
    """F_ss = K_d K_e / (K_d + K_e) · d (module docstring); 0 when K_d = 0."""
    if K_d_N_m <= 0.0:
        return 0.0
    return float(K_d_N_m * K_e_N_m / (K_d_N_m + K_e_N_m) * depth_m)


@dataclass(frozen=True)
class ContactMetrics:
    """The contact task's metrics (names as in :mod:`sdlrun.metrics.definitions`)."""

    contact_force_N: float  # mean measured normal force over the steady window
    contact_force_engine_N: float  # the engine's own normal force, same window
    contact_force_error_pct: float  # 100 (contact_force_N / closed form − 1)
    peak_impact_force_N: float  # max measured normal force from first contact to the window's end
    contact_force_overshoot_pct: float  # 100 (peak / steady − 1)
    time_to_contact_s: float  # from the approach start to the first measured normal force above the threshold
    time_to_steady_contact_s: float  # from first contact until the force stays in the band to the window's end
    contact_band_N: float  # that band
    contact_force_spread_N: float  # max |F − contact_force_N| over the steady window

    def row(self) -> dict:
        return asdict(self)


def contact_metrics(t_s: np.ndarray, f_normal_N: np.ndarray, f_engine_N: np.ndarray, *, approach_start_s: float,
                    window: tuple[float, float], closed_form_N: float, threshold_N: float, band_share: float,
                    noise_sigmas: float, band_floor_N: float) -> ContactMetrics:
    """Metrics of one trial. ``f_normal_N`` (n,): the measured force along the outward normal (the
    F/T reading after compensation and filter, positive pushing the tool out); ``f_engine_N`` (n,):
    the engine's normal force; ``window`` = (start, end) s of the steady stretch. The band of
    steady contact: max(band_share · F_ss, noise_sigmas · σ of the force at rest before the first
    contact (from the approach's start to :data:`REST_MARGIN_S` before it; 0 with fewer than 10
    samples), band_floor_N)."""
    t, f, fe = np.asarray(t_s, float), np.asarray(f_normal_N, float), np.asarray(f_engine_N, float)
    w = (t >= window[0]) & (t <= window[1])
    nan = float("nan")
    if not w.any():
        return ContactMetrics(nan, nan, nan, nan, nan, nan, nan, nan, nan)
    steady, steady_engine = float(f[w].mean()), float(fe[w].mean())
    spread = float(np.abs(f[w] - steady).max())
    err = 100.0 * (steady / closed_form_N - 1.0) if closed_form_N > 0 else nan
    touching = np.flatnonzero((f > threshold_N) & (t >= approach_start_s) & (t <= window[1]))
    if touching.size == 0:
        return ContactMetrics(steady, steady_engine, err, nan, nan, nan, nan, nan, spread)
    k0 = int(touching[0])
    span = slice(k0, int(np.flatnonzero(t <= window[1])[-1]) + 1)
    peak = float(f[span].max())
    # σ at rest before the first contact (the sensor's noise as measured): never the window's spread,
    # which an oscillation of the contact widens until the band hides the oscillation it should show
    rest = (t >= approach_start_s) & (t < t[k0] - REST_MARGIN_S)
    sigma = float(f[rest].std()) if rest.sum() >= 10 else 0.0
    band = max(band_share * abs(steady), noise_sigmas * sigma, band_floor_N)
    outside = np.flatnonzero(np.abs(f[span] - steady) > band)
    t_first = float(t[k0])
    settle = 0.0 if outside.size == 0 else float(t[span][outside[-1]] + (t[1] - t[0] if len(t) > 1 else 0.0)) - t_first
    over = 100.0 * (peak / steady - 1.0) if steady > 0 else nan
    return ContactMetrics(steady, steady_engine, err, peak, over, t_first - approach_start_s, settle, band, spread)


#: the rest before the first contact ends this long before it (s): the impact's own rise excluded
REST_MARGIN_S = 0.05
#: the envelope of the contact force's oscillation: its peak-to-peak over blocks this long (s)
DECAY_BLOCK_S = 0.1
#: a not-settled contact whose fitted oscillation envelope fell to this share over the press is decaying
DECAYING_SHARE = 0.5
#: the decay is judged from this long after the first contact (s): the impact's own transient left out
IMPACT_SKIP_S = 0.5


def oscillation_decay(t_s: np.ndarray, f_N: np.ndarray, *, start_s: float, end_s: float) -> tuple[float, float]:
    """(λ (1/s), exp(−λ · span)) of the force's oscillation over [start_s, end_s]: the envelope is the
    peak-to-peak of f in consecutive :data:`DECAY_BLOCK_S` blocks, λ minus the slope of the
    least-squares line through log(envelope) against the blocks' centres (> 0: decaying, decay time
    1/λ), and the second figure how far the fitted envelope shrank over the span (1: sustained).
    (nan, nan) with fewer than 3 blocks or a zero envelope. Measured: a 1.31 N limit cycle holds its
    envelope to 0.1 % for 3.5 s; a slow decay goes 12.4 → 1.7 N in 3.3 s."""
    t, f = np.asarray(t_s, float), np.asarray(f_N, float)
    edges = np.arange(start_s, end_s - DECAY_BLOCK_S / 2, DECAY_BLOCK_S)
    env, mid = [], []
    for a in edges:
        m = (t >= a) & (t < a + DECAY_BLOCK_S)
        if m.sum() >= 3:
            env.append(float(f[m].max() - f[m].min()))
            mid.append(a + DECAY_BLOCK_S / 2)
    env_a = np.asarray(env)
    if env_a.size < 3 or np.any(env_a <= 0):
        return math.nan, math.nan
    slope = float(np.polyfit(np.asarray(mid), np.log(env_a), 1)[0])
    return -slope, float(np.exp(slope * (mid[-1] - mid[0])))


#: the steady window's spread that still counts as settled:
#: max(SETTLED_SHARE · F_ss, SETTLED_SIGMAS · σ, SETTLED_FLOOR_N)
SETTLED_SHARE, SETTLED_SIGMAS, SETTLED_FLOOR_N = 0.1, 5.0, 0.25


def settled_band_N(closed_form_N: float, sensor_noise_N: float) -> float:
    """How far the measured force may stray from its mean over the steady window for the contact to
    count as settled (the simulated stability verdict): 10 % of the closed-form force, 5 σ of the
    sensor's noise along the normal, at least 0.25 N."""
    return max(SETTLED_SHARE * abs(closed_form_N), SETTLED_SIGMAS * sensor_noise_N, SETTLED_FLOOR_N)
