"""Table II metrics from logged signals: pure functions (numpy/scipy). Definitions: docs/metrics.md.

Notation (all in the robot base frame): x the actual tool position, x_d the nominal one,
Δ = x − x_d (m), F the external force (N), u the force axis (unit vector of ∫F dt), T the
sample period. Derivatives come from a Savitzky–Golay differentiator (:mod:`sdlrun.core.analysis.signals`).
The *interaction window* runs from the first pulse onset (‖F_applied‖ > threshold) to the
release of the last pulse plus the 2 % settling time (or the end of the log if it never settles).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

from sdlrun.core.analysis.identify import identify_integral, scaled_lstsq
from sdlrun.core.analysis.segments import piece_starts, piecewise_derivatives
from sdlrun.core.dynamics.model import predict_response, settling_time_after

__all__ = ["ClosedForm", "DeviationExtent", "InteractionMetrics", "MetricSettings", "damping_ratio_from_gains",
           "deviation_extent", "deviation_overshoot_pct", "energy_dissipated_J",
           "force_axis", "force_tracking_rmse_N", "force_work_J", "force_at_samples", "identify_second_order",
           "interaction_metrics",
           "log_decrement_zeta", "model_prediction", "pulse_window", "velocity_overshoot_pct"]

NAN = math.nan


@dataclass(frozen=True)
class MetricSettings:
    """Thresholds and filter of the metrics (config ``metrics``; defaults in docs/metrics.md)."""

    savgol_window_s: float
    savgol_polyorder: int
    recovery_band: float  # share of the peak deviation
    settling_band: float
    band_floor_m: float
    force_threshold_N: float
    noise_band_sigmas: float  # the settling band is at least this many σ of the deviation at rest
    final_window_s: float  # the final value: the median deviation over this last stretch of the window


def pulse_window(t_s: np.ndarray, F_N: np.ndarray, threshold_N: float) -> tuple[float, float] | None:
    """(onset, release) times (s): first sample with ‖F‖ > threshold, and the sample after the last one."""
    active = np.nonzero(np.linalg.norm(F_N, axis=1) > threshold_N)[0]
    if active.size == 0:
        return None
    last = active[-1]
    release = t_s[last + 1] if last + 1 < t_s.size else t_s[last]
    return float(t_s[active[0]]), float(release)


def force_axis(F_N: np.ndarray) -> np.ndarray:
    """u = ∫F dt / ‖∫F dt‖ (uniform sampling); zero vector when there is no net force."""
    s = np.asarray(F_N, float).sum(axis=0)
    n = float(np.linalg.norm(s))
    return s / n if n > 0 else np.zeros(3)


def force_tracking_rmse_N(F_N, dx_m, dv_m_s, da_m_s2, M, B, K) -> float:
    """RMSE (N) of F − (M Δẍ + B Δẋ + K Δx) over the samples given (3-D norm, diagonal gains)."""
    r = np.asarray(F_N) - (np.asarray(M) * da_m_s2 + np.asarray(B) * dv_m_s + np.asarray(K) * dx_m)
    return float(np.sqrt(np.mean(np.sum(r * r, axis=1)))) if len(r) else NAN


def identify_second_order(F_N, x_m, v_m_s, a_m_s2) -> tuple[float, float, float]:
    """Least-squares (M, B, K) of the scalar model F = M ẍ + B ẋ + K x over the given samples.

    Solves min ‖[ẍ ẋ x] θ − F‖₂ (columns scaled to unit norm for conditioning); nan when the
    regressors are rank-deficient (e.g. no motion).
    """
    A = np.column_stack([a_m_s2, v_m_s, x_m])
    f = np.asarray(F_N, float)
    if A.shape[0] < 3 or not np.all(np.isfinite(A)):
        return (NAN, NAN, NAN)
    theta = scaled_lstsq(A, f)
    if theta is None:
        return (NAN, NAN, NAN)
    M, B, K = theta
    return float(M), float(B), float(K)


def damping_ratio_from_gains(M: float, B: float, K: float) -> float:
    """ζ = B / (2 √(K M)); nan unless M > 0 and K > 0."""
    return B / (2.0 * math.sqrt(K * M)) if M > 0 and K > 0 else NAN


def log_decrement_zeta(t_s, x_m, v_m_s, t_release_s: float, floor_m: float) -> float:
    """ζ from the logarithmic decrement of the free response after release (nan if < 2 extrema).

    Extrema are where the smoothed velocity changes sign, |x| > floor; successive extrema are half
    a period apart and alternate in sign, so δ_½ = ln(|x_k| / |x_{k+1}|) = π ζ / √(1 − ζ²) and

        ζ = δ_½ / √(π² + δ_½²)

    averaged over the consecutive pairs found.
    """
    after = np.nonzero(np.asarray(t_s) > t_release_s)[0]
    if after.size < 3:
        return NAN
    v = np.asarray(v_m_s)[after]
    x = np.asarray(x_m)[after]
    idx = np.nonzero(np.sign(v[1:]) != np.sign(v[:-1]))[0] + 1
    ext = [x[i] for i in idx if abs(x[i]) > floor_m]
    # an oscillation: consecutive extrema on opposite sides of the equilibrium (noise around an
    # offset makes same-side extrema, which are no decrement)
    d = [math.log(abs(a) / abs(b)) for a, b in zip(ext[:-1], ext[1:], strict=True) if a * b < 0 and abs(a) > abs(b)]
    if not d:
        return NAN
    delta = float(np.mean(d))
    return delta / math.sqrt(math.pi**2 + delta**2)


def energy_dissipated_J(t_s, dv_m_s, B) -> float:
    """∫ Σ_i B_i Δẋ_i² dt (J), trapezoidal rule."""
    p = np.sum(np.asarray(B) * np.asarray(dv_m_s) ** 2, axis=1)
    return float(np.trapezoid(p, t_s)) if len(p) > 1 else NAN


def force_work_J(t_s, F_N, v_m_s) -> float:
    """∫ F · ẋ dt (J): work done by the force on the tool, trapezoidal rule."""
    p = np.sum(np.asarray(F_N) * np.asarray(v_m_s), axis=1)
    return float(np.trapezoid(p, t_s)) if len(p) > 1 else NAN


def velocity_overshoot_pct(peak_speed_m_s: float, model_peak_speed_m_s: float) -> float:
    """100 (v_peak / v_model − 1), signed: how much faster (> 0) or slower (< 0) than the closed-form
    model the tool moved (never clipped: a clip at zero turns noise scatter into a bias)."""
    if not model_peak_speed_m_s > 0 or not math.isfinite(peak_speed_m_s):
        return NAN
    return 100.0 * (peak_speed_m_s / model_peak_speed_m_s - 1.0)


def deviation_overshoot_pct(x_u_m, t_s, t_release_s: float) -> float:
    """100 (max Δ_u before release / Δ_u at release − 1), ≥ 0: the step overshoot when the pulse
    lasts long enough for the response to settle (nan if the deviation at release is ~0)."""
    before = np.asarray(t_s) < t_release_s
    if not before.any():
        return NAN
    xb = np.asarray(x_u_m)[before]
    level = xb[-1]
    if abs(level) < 1e-9:
        return NAN
    return max(0.0, 100.0 * (float(np.max(xb * np.sign(level))) / abs(level) - 1.0))


@dataclass
class InteractionMetrics:
    """The Table II per-trial metrics of one logged execution (docs/metrics.md; each field is a
    metric of :mod:`sdlrun.metrics.definitions`, in ``metrics.csv`` order). nan: undefined for this
    log (no pulse; a time never reached is censored)."""

    force_tracking_rmse_N: float = NAN
    recovery_time_s: float = NAN
    settling_time_s: float = NAN
    damping_ratio: float = NAN
    damping_ratio_method: str = "n/a"
    damping_ratio_fit: float = NAN
    damping_ratio_design: float = NAN
    identified_M_kg: float = NAN
    identified_B_Ns_m: float = NAN
    identified_K_N_m: float = NAN
    deviation_overshoot_pct: float = NAN
    energy_dissipated_J: float = NAN
    force_work_J: float = NAN
    peak_speed_m_s: float = NAN
    model_peak_speed_m_s: float = NAN
    velocity_overshoot_pct: float = NAN
    peak_jerk_m_s3: float = NAN
    jerk_noise_floor_m_s3: float = NAN
    tool_tracking_error_mm: float = NAN
    settling_band_mm: float = NAN

    def row(self) -> dict:
        """The metrics as {name: value}, in field order."""
        return asdict(self)


@dataclass
class ClosedForm(InteractionMetrics):
    """:class:`InteractionMetrics` of the ideal target model's response, with the model's own peak
    ‖Δx_model‖ (cm) and static deflection F_max / K along the force axis (cm)."""

    max_deviation_cm: float = NAN
    static_deflection_cm: float = NAN


@dataclass
class DeviationExtent:
    """Peak and final ‖x − x_d‖ (cm) over the selected samples (nan when none is selected)."""

    max_deviation_cm: float = NAN
    final_deviation_cm: float = NAN

    def row(self) -> dict:
        return asdict(self)


def deviation_extent(dev_m: np.ndarray, mask: np.ndarray | None = None) -> DeviationExtent:
    """max and last of ‖Δ‖ (cm) over the rows where ``mask`` holds (every row without one); Δ (n, 3) m."""
    norm = np.linalg.norm(np.asarray(dev_m, float).reshape(-1, 3), axis=1)
    sel = norm if mask is None else norm[np.asarray(mask, bool)]
    if sel.size == 0:
        return DeviationExtent()
    return DeviationExtent(100 * float(sel.max()), 100 * float(sel[-1]))


def force_at_samples(F_N: np.ndarray) -> np.ndarray:
    """The force at the sample instants, (F[k−1] + F[k]) / 2 (F[−1] = 0).

    A logged force sample F[k] acts over the period after t_k (zero-order hold), so the state at
    t_k has seen F up to t_k⁻; the smooth force that a differentiator pairs with it is the mean of
    the held values on either side (without this a half-period lag biases the identified mass).
    """
    F = np.asarray(F_N, float)
    prev = np.vstack([np.zeros((1,) + F.shape[1:]), F[:-1]])
    return 0.5 * (prev + F)


def _contiguous_span(mask: np.ndarray) -> slice:
    idx = np.nonzero(mask)[0]
    return slice(int(idx[0]), int(idx[-1]) + 1) if idx.size else slice(0, 0)


def settling_from_final(t_s, dev_m, valid, t_release_s: float, band_m: float, final_window_s: float) -> float:
    """Settling time after release relative to the final value (python-control's ``step_info`` and
    MATLAB's convention): with Δ_f the median of the (filtered) deviation Δ (n, 3) over the last
    ``final_window_s`` of the valid samples, the time from release after which ‖Δ − Δ_f‖ ≤ band
    holds to the end (s). nan (censored: not settled within the log) when the final stretch itself
    spreads beyond the band, or when the last valid sample is outside it."""
    t, d = np.asarray(t_s, float), np.asarray(dev_m, float)
    ok = np.asarray(valid, bool) & np.all(np.isfinite(d), axis=1)
    idx = np.nonzero(ok)[0]
    if idx.size < 2:
        return NAN
    tail = idx[t[idx] >= t[idx[-1]] - final_window_s]
    final = np.median(d[tail], axis=0)
    e = np.linalg.norm(d - final, axis=1)
    if float(np.max(e[tail])) > band_m:
        return NAN
    outside = idx[(t[idx] >= t_release_s) & (e[idx] > band_m)]
    if outside.size == 0:
        return 0.0
    nxt = idx[idx > outside[-1]]
    return float(t[nxt[0]] - t_release_s) if nxt.size else NAN


def rest_spread_m(dev_m: np.ndarray) -> float:
    """σ of the deviation at rest: the RMS distance √(mean ‖Δ − Δ̄‖²) of the samples (n, 3) from their mean
    (m); for isotropic noise of σ per axis, √3 σ."""
    d = np.asarray(dev_m, float)
    return float(np.sqrt(np.mean(np.sum((d - d.mean(axis=0)) ** 2, axis=1)))) if len(d) else 0.0


def window_mean_factor(window_s: float, correlation_s: float) -> float:
    """The share of a stationary process's variance that its sample variance about the window mean
    keeps, for an exponential autocorrelation ρ(τ) = e^{−|τ|/τ_c} sampled densely over a window L:

        E[s²] / σ² = 1 − g(L/τ_c),   g(r) = (2/r) (1 − (1 − e^{−r}) / r)

    (1 for white noise, τ_c → 0; → 0 as the window shrinks to a correlation time). Clamped to
    [0.2, 1] so a short window never inflates an estimate more than √5 times."""
    if not correlation_s > 0 or not math.isfinite(correlation_s):
        return 1.0
    r = window_s / correlation_s
    if r <= 0:
        return 0.2
    g = (2.0 / r) * (1.0 - (1.0 - math.exp(-r)) / r)
    return min(1.0, max(0.2, 1.0 - g))


def pooled_spread_m(groups: list[np.ndarray], dt_s: float = 0.0, correlation_s: float = 0.0) -> float:
    """:func:`rest_spread_m` pooled over groups of samples (each about its own mean; groups of ≤ 10
    samples ignored): √(Σ nᵢ σᵢ² / cᵢ / Σ nᵢ), cᵢ = :func:`window_mean_factor` of the group's
    duration nᵢ·dt_s and the motion's correlation time (1: no correction); 0 without any group."""
    groups = [g for g in groups if len(g) > 10]
    n = sum(len(g) for g in groups)
    if not n:
        return 0.0
    var = sum(len(g) * rest_spread_m(g) ** 2 / window_mean_factor(len(g) * dt_s, correlation_s) for g in groups)
    return math.sqrt(var / n)


def slow_time_constant_s(M: float, B: float, K: float) -> float:
    """1 / the slowest decay rate of M s² + B s + K (s): the correlation time of the noise-driven
    motion of the target dynamics (the slow real pole when overdamped, 1/(ζ ω_n) when not); inf
    without a spring."""
    if not (M > 0 and K > 0):
        return math.inf
    rate = min(abs(r.real) for r in np.roots([M, B, K]))
    return 1.0 / rate if rate > 0 else math.inf


def _rms(r: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum(r * r, axis=1)))) if len(r) else NAN


@dataclass
class _Execution:
    """One logged execution cut to its live span, its deviation and the Savitzky–Golay estimates
    (base frame, SI units): what each part of :func:`interaction_metrics` reads."""

    t: np.ndarray  # (n,) s
    x: np.ndarray  # (n, 3) m
    xd: np.ndarray  # (n, 3) m
    Fa: np.ndarray  # (n, 3) N, applied
    Fm: np.ndarray  # (n, 3) N, measured
    dev: np.ndarray  # (n, 3) m, x − x_d
    dx_s: np.ndarray  # (n, 3) smoothed deviation
    dv: np.ndarray  # (n, 3) its velocity
    da: np.ndarray  # (n, 3) its acceleration
    dj: np.ndarray  # (n, 3) its jerk
    Fm_s: np.ndarray  # (n, 3) smoothed measured force at the samples
    ok: np.ndarray  # (n,) bool: the derivatives are defined (no segment start or jump inside the fit)
    starts: np.ndarray  # segment starts
    dt: float  # median sample period (s)
    onset: float  # s
    release: float  # s


def interaction_metrics(t_s, x_m, xd_m, F_applied_N, F_meas_N, gains, settings: MetricSettings,
                        *, mask=None, breaks=None, xcmd_m=None) -> InteractionMetrics:
    """The Table II per-trial metrics of one logged execution (:class:`InteractionMetrics`;
    definitions in docs/metrics.md).

    Inputs are the timeseries.csv columns: t_s (n,), x_m, xd_m, F_applied_N (ground-truth push),
    F_meas_N (sensor estimate, what the controller saw), xcmd_m (the commanded position, optional),
    each (n, 3), base frame; ``gains`` has diagonal M, B, K (3,). ``mask`` (n,) bool selects the
    samples where the admittance was live (their contiguous span is used); ``breaks`` (n,) bool marks
    samples that start a new segment. Derivatives never cross a segment start or a jump of x_d
    (:mod:`sdlrun.core.analysis.segments`). Without a pulse every value is nan except the design ζ.
    """
    M, B, K = (np.asarray(v, float) for v in (gains.M, gains.B, gains.K))
    out = InteractionMetrics()
    t = np.asarray(t_s, float)
    span = _contiguous_span(np.ones(t.size, bool) if mask is None else np.asarray(mask, bool))
    t, x, xd = t[span], np.asarray(x_m, float)[span], np.asarray(xd_m, float)[span]
    Fa, Fm = np.asarray(F_applied_N, float)[span], np.asarray(F_meas_N, float)[span]
    s = settings
    win = pulse_window(t, Fa, s.force_threshold_N) if t.size > s.savgol_polyorder + 2 else None
    u0 = force_axis(Fa) if win else np.zeros(3)
    if not u0.any():
        u0 = np.array([0.0, -1.0, 0.0])
    out.damping_ratio_design = damping_ratio_from_gains(*(float(u0**2 @ g) for g in (M, B, K)))
    if win is None:
        return out
    e = _execution(t, x, xd, Fa, Fm, breaks=None if breaks is None else np.asarray(breaks, bool)[span], win=win, s=s)
    rest, W = _settling(out, e, s, slow_time_constant_s(*(float(u0**2 @ g) for g in (M, B, K))))
    Wok = W & e.ok
    u = force_axis(Fa[W])
    out.force_tracking_rmse_N = force_tracking_rmse_N(e.Fm_s[Wok], e.dx_s[Wok], e.dv[Wok], e.da[Wok], M, B, K)
    if xcmd_m is not None:
        out.tool_tracking_error_mm = 1000 * _rms((x - np.asarray(xcmd_m, float)[span])[W])
    _identification(out, e, W, u, s)
    _energy_speed_jerk(out, e, (M, B, K), W, rest, u, s)
    return out


def _execution(t, x, xd, Fa, Fm, *, breaks, win: tuple[float, float], s: MetricSettings) -> _Execution:
    """The deviation and its Savitzky–Golay estimates, piecewise between segment starts and jumps."""
    dt = float(np.median(np.diff(t)))
    dev = x - xd
    starts = piece_starts(xd, breaks)
    (dx_s, dv, da, dj), ok = piecewise_derivatives(dev, dt, s.savgol_window_s, s.savgol_polyorder, (0, 1, 2, 3),
                                                   starts)
    (Fm_s,), _ = piecewise_derivatives(force_at_samples(Fm), dt, s.savgol_window_s, s.savgol_polyorder, (0,),
                                       starts)
    return _Execution(t, x, xd, Fa, Fm, dev, dx_s, dv, da, dj, Fm_s, ok, starts, dt, *win)


def _settling(out: InteractionMetrics, e: _Execution, s: MetricSettings, tau_c: float
              ) -> tuple[np.ndarray, np.ndarray]:
    """Recovery and settling times and the settling band into ``out``; (the at-rest samples, the
    scoring window W from the onset to the settling, or to the log's end when it never settles).
    ``tau_c`` is the target's slow time constant (s): σ from stretches of a few correlation times is
    biased low and corrected with it."""
    t, ok, release = e.t, e.ok, e.release
    out.recovery_time_s = settling_time_after(t, np.linalg.norm(e.dev, axis=1), release, s.recovery_band,
                                              s.band_floor_m)
    # at rest: before the push, less a filter window (whose fits already see the push's start), and the
    # final stretch when it lies after the release (pooled: each about its own mean)
    rest = ok & (t < e.onset - s.savgol_window_s)
    # the final stretch: final_window_s, at most the last third of what follows the release (a log that
    # ends soon after the push keeps a stretch that has settled)
    tail_s = min(s.final_window_s, (t[-1] - release) / 3.0)
    tail = ok & (t >= t[-1] - tail_s) & (t > release)
    sigma = pooled_spread_m([e.dx_s[rest], e.dx_s[tail]], e.dt, tau_c)
    peak = float(np.nanmax(np.linalg.norm(e.dx_s[ok], axis=1))) if ok.any() else 0.0
    band = max(s.settling_band * peak, s.noise_band_sigmas * sigma, s.band_floor_m)
    out.settling_band_mm = 1000 * band
    settle = settling_from_final(t, e.dx_s, ok, release, band, tail_s)
    out.settling_time_s = settle
    end = release + settle if math.isfinite(settle) else t[-1]
    return rest, (t >= e.onset) & (t <= end + 1e-12)


def _identification(out: InteractionMetrics, e: _Execution, W: np.ndarray, u: np.ndarray, s: MetricSettings
                    ) -> None:
    """M̂, B̂, K̂ over the window, on the stretch between reference jumps that holds the onset (no
    derivative: :mod:`sdlrun.core.analysis.identify`), and the damping ratio (log decrement where it
    is defined, else from the fit) into ``out``."""
    t = e.t
    bounds = np.r_[0, piece_starts(e.xd), t.size]  # the model holds across a segment change, not across a jump
    j = int(np.searchsorted(bounds, int(np.argmax(t >= e.onset)), side="right")) - 1
    k = np.arange(t.size)
    P = W & (k >= bounds[j]) & (k < bounds[j + 1])
    Mi, Bi, Ki = identify_integral(t[P], (e.Fm @ u)[P], (e.dev @ u)[P])
    out.identified_M_kg, out.identified_B_Ns_m, out.identified_K_N_m = Mi, Bi, Ki
    z_fit = damping_ratio_from_gains(Mi, Bi, Ki)
    Wok = W & e.ok
    z_log = log_decrement_zeta(t[Wok], (e.dx_s @ u)[Wok], (e.dv @ u)[Wok], e.release, s.band_floor_m)
    out.damping_ratio_fit = z_fit
    out.damping_ratio, out.damping_ratio_method = (z_log, "log_decrement") if math.isfinite(z_log) \
        else (z_fit, "fit")
    out.deviation_overshoot_pct = deviation_overshoot_pct((e.dev @ u)[W], t[W], e.release)


def _energy_speed_jerk(out: InteractionMetrics, e: _Execution, gains_MBK, W: np.ndarray, rest: np.ndarray,
                       u: np.ndarray, s: MetricSettings) -> None:
    """Dissipated energy, the push's work, peak speed against the model's (driven by the measured
    force), and peak jerk with its noise floor before the push, into ``out``."""
    M, B, K = gains_MBK
    t, ok = e.t, e.ok
    Wok = W & ok
    out.energy_dissipated_J = energy_dissipated_J(t[W], np.where(ok[:, None], e.dv, 0.0)[W], B)
    (v_x,), _ = piecewise_derivatives(e.x, e.dt, s.savgol_window_s, s.savgol_polyorder, (1,), e.starts)
    out.force_work_J = force_work_J(t[W], e.Fa[W], np.where(ok[:, None], v_x, 0.0)[W])
    v_model = predict_response(M, B, K, t, e.Fm)[1]  # the target driven by what the controller felt
    vu = e.dv @ u
    out.peak_speed_m_s = float(np.max(np.abs(vu[Wok]))) if Wok.any() else NAN
    out.model_peak_speed_m_s = float(np.max(np.abs((v_model @ u)[W])))
    out.velocity_overshoot_pct = velocity_overshoot_pct(out.peak_speed_m_s, out.model_peak_speed_m_s)
    jn = np.linalg.norm(e.dj, axis=1)
    out.peak_jerk_m_s3 = float(np.max(jn[Wok])) if Wok.any() else NAN
    out.jerk_noise_floor_m_s3 = float(np.max(jn[rest])) if rest.sum() > 10 else NAN  # before the push


def model_prediction(gains, t_s, F_N, settings: MetricSettings) -> ClosedForm | None:
    """The closed-form column of Table II: the ideal target model (eq10, x_d fixed) driven by the
    force history F (n, 3), scored by the *same* estimator as a trial, :func:`interaction_metrics`
    applied to the model's exact response (so that estimator effects — the differentiator at the
    ramp corners in the force-tracking RMSE, jerk — appear in both columns alike).

    Adds the model's peak ‖Δx_model‖ and static deflection F_max / K along the force axis
    (:class:`ClosedForm`); None without a pulse."""
    t = np.asarray(t_s, float)
    F = np.asarray(F_N, float)
    if pulse_window(t, F, settings.force_threshold_N) is None:
        return None
    M, B, K = (np.asarray(v, float) for v in (gains.M, gains.B, gains.K))
    dev = predict_response(M, B, K, t, F)[0]
    scored = interaction_metrics(t, dev, np.zeros_like(dev), F, F, gains, settings)
    u = force_axis(F)
    k_u = float(u**2 @ K)
    fmax = float(np.max(np.linalg.norm(F, axis=1)))
    return ClosedForm(**{f.name: getattr(scored, f.name) for f in fields(InteractionMetrics)},
                      max_deviation_cm=100 * float(np.linalg.norm(dev, axis=1).max()),
                      static_deflection_cm=100 * fmax / k_u if k_u > 0 else math.inf)
