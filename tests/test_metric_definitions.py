"""Table II definitions that hold under realistic conditions: noise, reference jumps, ζ ≫ 1.

Each test drives an estimator with a closed-form signal, once clean and once with what a real log
adds (white noise, a replan's jump of the reference), and asserts the answer does not move.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from sdlrun.core.analysis.estimators import pooled_spread_m, rest_spread_m, settling_from_final
from sdlrun.core.analysis.identify import identify_integral
from sdlrun.core.analysis.metrics import interaction_metrics
from sdlrun.core.analysis.segments import piece_starts, piecewise_derivatives
from sdlrun.core.dynamics.admittance import AdmittanceGains
from sdlrun.core.dynamics.model import predict_response
from sdlrun.experiment.settings import defaults
from sdlrun.experiment.settings.dynamics import metric_settings

T = 0.002
SETTINGS = metric_settings(defaults())


def ramp_pulse(t: np.ndarray, F_N: float = 12.0, start_s: float = 1.0, duration_s: float = 2.0,
               ramp_s: float = 0.05) -> np.ndarray:
    """A ramped pulse along −y (n, 3) N."""
    tau = t - start_s
    mag = F_N * np.clip(np.minimum(tau / ramp_s, (duration_s - tau) / ramp_s), 0.0, 1.0)
    mag[(tau < 0) | (tau >= duration_s)] = 0.0
    F = np.zeros((t.size, 3))
    F[:, 1] = -mag
    return F


def model_run(zeta: float, t_end: float = 9.0, M: float = 5.0, K: float = 100.0):
    B = 2 * zeta * math.sqrt(K * M)
    g = AdmittanceGains.from_diagonal(M, B, K)
    t = np.arange(0.0, t_end, T)
    F = ramp_pulse(t)
    return t, predict_response(g.M, g.B, g.K, t, F)[0], F, g


@pytest.mark.parametrize("zeta", [0.3, 1.0, 4.0])
def test_identification_recovers_a_known_model_at_any_damping(zeta):
    t, x, F, g = model_run(zeta)
    fit = identify_integral(t, F[:, 1], x[:, 1])
    assert fit.M_kg == pytest.approx(5.0, rel=0.02) and fit.B_Ns_m == pytest.approx(float(g.B[1]), rel=0.02)
    assert fit.K_N_m == pytest.approx(100.0, rel=0.02) and not fit.problems
    m = interaction_metrics(t, x, np.zeros_like(x), F, F, g, SETTINGS)  # the trial's path, same answer
    assert m.apparent_M_kg == pytest.approx(5.0, rel=0.02) and m.damping_ratio_fit == pytest.approx(zeta, rel=0.02)
    # the exact model has no lag: the apparent and controller-side fits agree (the latter paired a period on)
    assert abs(m.apparent_lag_ms) < 1000 * T


def test_identification_under_noise_stays_close_where_a_differentiator_fails():
    rng = np.random.default_rng(4)
    t, x, F, g = model_run(4.0, t_end=6.0)
    xn = x[:, 1] + rng.normal(0.0, 2e-4, t.size)
    Fn = F[:, 1] + rng.normal(0.0, 0.3, t.size)
    fit = identify_integral(t, Fn, xn)
    assert fit.M_kg == pytest.approx(5.0, rel=0.06) and fit.B_Ns_m == pytest.approx(float(g.B[1]), rel=0.01)
    assert fit.K_N_m == pytest.approx(100.0, rel=0.01)


def test_identification_refuses_too_few_or_degenerate_samples():
    few = identify_integral(np.arange(5) * T, np.ones(5), np.ones(5))
    assert all(math.isnan(v) for v in (few.M_kg, few.B_Ns_m, few.K_N_m))
    assert few.problem("M") == "too few samples to fit"
    t = np.arange(100) * T
    still = identify_integral(t, np.zeros(100), np.zeros(100))
    assert math.isnan(still.M_kg) and still.problem("K") == "degenerate regressors (no motion)"


def test_settling_under_white_noise_within_two_samples_of_the_clean_truth():
    t, x, F, g = model_run(1.118)
    clean = interaction_metrics(t, x, np.zeros_like(x), F, F, g, SETTINGS)
    rng = np.random.default_rng(7)
    noisy = interaction_metrics(t, x + rng.normal(0.0, 5e-5, x.shape), np.zeros_like(x), F, F, g, SETTINGS)
    # NOTES.md: an ideal 12 N step is within 2 % 1.59 s after its release; the ramp's end is the release here
    assert 1.5 < clean.settling_time_s < 1.62
    assert abs(noisy.settling_time_s - clean.settling_time_s) <= 2 * T + 1e-9
    assert noisy.settling_band_mm == pytest.approx(clean.settling_band_mm, rel=1e-3)  # 2 % of the peak rules


def test_settling_is_relative_to_the_final_value_and_widens_for_noise_at_rest():
    t, x, F, g = model_run(1.118)
    offset = x + np.array([0.0, 0.004, 0.0]) * (t > 3.5)[:, None] * np.clip((t - 3.5) / 0.5, 0, 1)[:, None]
    m = interaction_metrics(t, offset, np.zeros_like(x), F, F, g, SETTINGS)  # comes to rest 4 mm off the plan
    assert math.isfinite(m.settling_time_s) and m.settling_time_s < 2.0
    rng = np.random.default_rng(3)
    loud = interaction_metrics(t, x + rng.normal(0.0, 2e-3, x.shape), np.zeros_like(x), F, F, g, SETTINGS)
    assert loud.settling_band_mm > 2.5  # max(2 % of the peak, 3 σ at rest): the noise's, not the peak's


def test_settling_censored_when_the_log_ends_moving():
    t = np.arange(0.0, 3.0, T)
    d = np.zeros((t.size, 3))
    d[:, 1] = 0.05 * np.exp(-0.3 * t)  # still decaying at the end
    assert math.isnan(settling_from_final(t, d, np.ones(t.size, bool), 0.0, 0.002, 2.0))


def test_spread_of_isotropic_noise_is_root3_sigma_and_pools():
    rng = np.random.default_rng(0)
    a, b = rng.normal(0, 1e-3, (20000, 3)), rng.normal(5.0, 1e-3, (20000, 3))
    assert rest_spread_m(a) == pytest.approx(math.sqrt(3) * 1e-3, rel=0.02)
    assert pooled_spread_m([a, b, a[:5]]) == pytest.approx(math.sqrt(3) * 1e-3, rel=0.02)  # own means; tiny ignored


def test_a_reference_jump_creates_no_jerk_or_speed():
    t, x, F, g = model_run(1.118)
    clean = interaction_metrics(t, x, np.zeros_like(x), F, F, g, SETTINGS)
    jump = np.zeros_like(x)
    jump[t >= 3.3, 0] = 0.228  # a replan restarts the nominal 22.8 cm away; the tool follows it exactly
    m = interaction_metrics(t, x + jump, jump, F, F, g, SETTINGS)
    assert m.peak_jerk_m_s3 == pytest.approx(clean.peak_jerk_m_s3, rel=0.05)
    assert m.peak_speed_m_s == pytest.approx(clean.peak_speed_m_s, rel=0.01)
    assert m.force_tracking_rmse_N < 2 * clean.force_tracking_rmse_N + 0.05
    assert abs(m.velocity_overshoot_pct) < 5.0


def test_piece_cuts_at_jumps_and_breaks_and_no_derivative_spans_one():
    xd = np.zeros((200, 3))
    xd[120:, 2] = 0.1
    breaks = np.zeros(200, bool)
    breaks[60] = True
    assert piece_starts(xd, breaks).tolist() == [60, 120]
    y = np.where(np.arange(200) < 120, 0.0, 1.0)[:, None] * np.ones((1, 3))
    (d1,), ok = piecewise_derivatives(y, T, 0.05, 3, (1,), np.array([120]))
    assert np.all(np.abs(d1[ok]) < 1e-9) and not ok[110:130].any() and ok[:90].all()


def test_force_metric_filters_the_measured_force_like_the_derivatives():
    t, x, F, g = model_run(1.118)
    rng = np.random.default_rng(11)
    Fm = F + rng.normal(0.0, 1.0, F.shape)  # 1 N of white sensor noise
    clean = interaction_metrics(t, x, np.zeros_like(x), F, F, g, SETTINGS)
    noisy = interaction_metrics(t, x, np.zeros_like(x), F, Fm, g, SETTINGS)
    # a filter of w = 25 samples leaves ≈ √3 · 1 N / √w ≈ 0.35 N·(SG gain) of the noise, not 1.7 N
    assert noisy.force_tracking_rmse_N < clean.force_tracking_rmse_N + 0.6
    raw = float(np.sqrt(np.mean(np.sum((Fm - F) ** 2, axis=1))))
    assert noisy.force_tracking_rmse_N < 0.5 * raw


def test_jerk_noise_floor_is_zero_at_a_clean_rest_and_velocity_overshoot_is_signed():
    t, x, F, g = model_run(1.118)
    m = interaction_metrics(t, x, np.zeros_like(x), F, F, g, SETTINGS)
    assert m.jerk_noise_floor_m_s3 < 1e-6
    slow = interaction_metrics(t, 0.9 * x, np.zeros_like(x), F, F, g, replace(SETTINGS))
    assert slow.velocity_overshoot_pct == pytest.approx(-10.0, abs=0.5)


def test_window_mean_factor_corrects_the_spread_of_correlated_motion():
    from sdlrun.core.analysis.estimators import slow_time_constant_s, window_mean_factor

    assert window_mean_factor(1.0, 0.0) == 1.0 and window_mean_factor(1.0, math.inf) == 1.0
    assert window_mean_factor(100.0, 0.36) == pytest.approx(1 - 2 * 0.36 / 100, rel=1e-3)  # long window: 1 − 2τ/L
    assert slow_time_constant_s(5.0, 50.0, 100.0) == pytest.approx(1 / 2.7639, rel=1e-3)  # poles −2.764, −7.236
    assert slow_time_constant_s(5.0, 10.0, 100.0) == pytest.approx(1 / 1.0, rel=1e-6)  # ζω_n = B/2M
    # an AR(1) process of σ = 1 mm and τ_c = 0.36 s seen through 1 s windows: s² keeps ~52 %; corrected, ~σ
    rng = np.random.default_rng(2)
    a = math.exp(-T / 0.36)
    n, reps = int(1.0 / T), 400
    e = rng.normal(0.0, 1e-3 * math.sqrt(1 - a * a), (reps, n + 2000, 3))
    x = np.zeros_like(e)
    for k in range(1, x.shape[1]):
        x[:, k] = a * x[:, k - 1] + e[:, k]
    windows = x[:, -n:]
    raw = math.sqrt(np.mean([rest_spread_m(w) ** 2 for w in windows]))
    fixed = math.sqrt(np.mean([pooled_spread_m([w], T, 0.36) ** 2 for w in windows]))
    assert raw < 0.8 * math.sqrt(3) * 1e-3
    assert fixed == pytest.approx(math.sqrt(3) * 1e-3, rel=0.1)
