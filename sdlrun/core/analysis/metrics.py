"""Table II metrics from logged signals: pure functions (numpy/scipy). Definitions: docs/metrics.md.

Notation (all in the robot base frame): x the actual tool position, x_d the nominal one,
Δ = x − x_d (m), F the external force (N), u the force axis (unit vector of ∫F dt), T the
sample period. Derivatives come from a Savitzky–Golay differentiator (:mod:`sdlrun.core.analysis.signals`).
The *interaction window* runs from the first pulse onset (‖F_applied‖ > threshold) to the
release of the last pulse plus the 2 % settling time (or the end of the log if it never settles).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields

import numpy as np

from sdlrun.core.analysis.estimators import (
    _contiguous_span,
    _rms,
    damping_ratio_from_gains,
    energy_dissipated_J,
    force_axis,
    force_tracking_rmse_N,
    force_work_J,
    pooled_spread_m,
    pulse_window,
    settling_from_final,
    slow_time_constant_s,
    velocity_overshoot_pct,
)
from sdlrun.core.analysis.execution import Execution, execution
from sdlrun.core.analysis.interaction_fit import identification
from sdlrun.core.analysis.segments import piecewise_derivatives
from sdlrun.core.dynamics.model import predict_response, settling_time_after

__all__ = ["ClosedForm", "DeviationExtent", "InteractionMetrics", "MetricSettings", "deviation_extent",
           "interaction_metrics", "model_prediction"]

NAN = math.nan
METRIC_PEAK_JERK = "peak_jerk_m_s3"
#: a metric within this factor of its noise floor is flagged ``at_noise_floor``
NOISE_FLOOR_FACTOR = 2.0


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
    apparent_M_kg: float = NAN
    apparent_M_se_kg: float = NAN
    apparent_B_Ns_m: float = NAN
    apparent_B_se_Ns_m: float = NAN
    apparent_K_N_m: float = NAN
    apparent_K_se_N_m: float = NAN
    apparent_lag_ms: float = NAN
    apparent_lag_se_ms: float = NAN
    controller_M_kg: float = NAN
    controller_M_se_kg: float = NAN
    controller_B_Ns_m: float = NAN
    controller_B_se_Ns_m: float = NAN
    controller_K_N_m: float = NAN
    controller_K_se_N_m: float = NAN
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
    #: the metrics at their noise floor (value ≤ NOISE_FLOOR_FACTOR × the floor measured at rest)
    at_noise_floor: list = field(default_factory=list)
    #: "metric: why" for each metric left empty for a reason of this trial (no stiffness, non-physical fit, ...)
    undefined_metrics: list = field(default_factory=list)

    def undefine(self, name: str, why: str) -> None:
        """Leave metric ``name`` empty, saying why (in ``undefined_metrics``)."""
        setattr(self, name, NAN)
        self.undefined_metrics.append(f"{name}: {why}")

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
    gains_u = tuple(float(u0**2 @ g) for g in (M, B, K))  # M_d, B_d, K_d along the push
    out.damping_ratio_design = damping_ratio_from_gains(*gains_u)
    if not math.isfinite(out.damping_ratio_design):
        out.undefine("damping_ratio_design", "no stiffness (K_d = 0 along the push): ζ needs a spring")
    if win is None:
        return out
    e = execution(t, x, xd, Fa, Fm, breaks=None if breaks is None else np.asarray(breaks, bool)[span], win=win, s=s)
    tau_c = slow_time_constant_s(*gains_u)
    rest, W = _settling(out, e, s, tau_c)
    if math.isinf(tau_c):
        out.undefine("recovery_time_s", "no stiffness (K_d = 0 along the push): nothing returns the tool to x_d")
    elif not math.isfinite(out.recovery_time_s):
        out.undefine("recovery_time_s", "not recovered: outside the recovery band at the end of the window")
    if not math.isfinite(out.settling_time_s):
        out.undefine("settling_time_s", "not settled: still moving beyond the settling band at the end of the log")
    Wok = W & e.ok
    u = force_axis(Fa[W])
    out.force_tracking_rmse_N = force_tracking_rmse_N(e.Fm_s[Wok], e.dx_s[Wok], e.dv[Wok], e.da[Wok], M, B, K)
    if xcmd_m is not None:
        out.tool_tracking_error_mm = 1000 * _rms((x - np.asarray(xcmd_m, float)[span])[W])
    identification(out, e, window=W, axis=u, settings=s, tau_c_s=tau_c)
    _energy_speed_jerk(out, e, (M, B, K), W, rest, u, s)
    return out


def _settling(out: InteractionMetrics, e: Execution, s: MetricSettings, tau_c: float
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


def _energy_speed_jerk(out: InteractionMetrics, e: Execution, gains_MBK, W: np.ndarray, rest: np.ndarray,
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
    if out.peak_jerk_m_s3 <= NOISE_FLOOR_FACTOR * out.jerk_noise_floor_m_s3:  # False when either is nan
        out.at_noise_floor.append(METRIC_PEAK_JERK)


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
