"""Table II metrics on synthetic signals with known answers (closed forms, python-control)."""

from __future__ import annotations

import math
from dataclasses import replace

import control
import numpy as np
import pytest

from sdlrun.core.analysis.estimators import (
    deviation_overshoot_pct,
    energy_dissipated_J,
    force_tracking_rmse_N,
    identify_second_order,
    log_decrement_zeta,
    velocity_overshoot_pct,
)
from sdlrun.core.analysis.metrics import interaction_metrics, model_prediction
from sdlrun.core.analysis.signals import savgol_derivatives
from sdlrun.core.dynamics.admittance import AdmittanceGains
from sdlrun.core.dynamics.model import response_to_force, step_response
from sdlrun.core.stats import describe, wilson_interval
from sdlrun.experiment.settings import defaults
from sdlrun.experiment.settings.dynamics import metric_settings

DT = 0.002
SETTINGS = metric_settings(defaults())  # the schema's defaults (docs/metrics.md)


def pulse_run(M, B, K, F=12.0, t_on=0.5, t_off=6.0, t_end=12.0):
    """Exact response (closed form, superposed steps) of the target model to a step pulse along −y."""
    t = np.arange(0, t_end + DT / 2, DT)
    y = step_response(M, B, K, F, np.clip(t - t_on, 0, None)) - step_response(M, B, K, F, np.clip(t - t_off, 0, None))
    x = np.zeros((t.size, 3))
    x[:, 1] = -y
    Fv = np.zeros((t.size, 3))
    Fv[(t >= t_on) & (t < t_off), 1] = -F
    return t, x, Fv


@pytest.mark.parametrize("zeta", [0.3, 1.118])
def test_settling_overshoot_and_zeta_of_a_closed_form_step(zeta):
    M, K = 5.0, 100.0
    B = 2 * zeta * math.sqrt(K * M)
    t, x, F = pulse_run(M, B, K)
    g = AdmittanceGains.from_diagonal(M, B, K)
    m = interaction_metrics(t, x, np.zeros_like(x), F, F, g, replace(SETTINGS, band_floor_m=0.0))
    # python-control, on the same system, is the independent oracle for the step figures
    sys = control.tf([1.0], [M, B, K])
    tt = np.arange(0, 6.0, 1e-4)
    r = control.step_response(sys, T=tt)
    info = control.step_info(r.outputs, r.time, SettlingTimeThreshold=0.02)
    overshoot = info["Overshoot"]
    if zeta >= 1:  # peak = static deflection: the peak-relative band is the classic one
        assert m.settling_time_s == pytest.approx(info["SettlingTime"], rel=0.02)
    else:  # band relative to the peak (overshoot included): compare with the dense closed form
        y = step_response(M, B, K, 1.0, tt) * K  # unit static deflection
        dense = 1.0 - y  # free response after release from steady state
        band = 0.02 * (1 + overshoot / 100)
        ts = tt[np.nonzero(np.abs(dense) > band)[0][-1] + 1]
        assert m.settling_time_s == pytest.approx(ts, rel=0.02)
        assert m.damping_ratio_method == "log_decrement"
        assert m.deviation_overshoot_pct == pytest.approx(overshoot, rel=0.02)
        assert overshoot == pytest.approx(100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)), rel=5e-3)
    assert m.damping_ratio == pytest.approx(zeta, rel=0.02)
    assert m.damping_ratio_fit == pytest.approx(zeta, rel=0.02)
    assert m.damping_ratio_design == pytest.approx(zeta, rel=1e-9)
    # the model's own signal: only the two force jumps, smeared by the differentiator, leave a residual
    assert m.force_tracking_rmse_N < 0.05 * 12


def test_rmse_zero_and_overshoot_zero_for_the_models_own_smooth_response():
    g = AdmittanceGains.from_diagonal(5, 50, 100)
    t = np.arange(0, 6, DT)
    f = np.where((t > 0.5) & (t < 2.5), 12 * np.sin(np.pi * (t - 0.5) / 2.0) ** 2, 0.0)
    F = np.zeros((t.size, 3))
    F[:, 1] = -f
    x = np.zeros_like(F)
    x[:, 1] = response_to_force(5, 50, 100, t, F[:, 1])[0]
    m = interaction_metrics(t, x, np.zeros_like(x), F, F, g, SETTINGS)
    assert m.force_tracking_rmse_N < 1e-3 * 12
    assert m.velocity_overshoot_pct == pytest.approx(0.0, abs=0.1)
    assert m.apparent_K_N_m == pytest.approx(100, rel=1e-3)
    assert m.apparent_M_kg == pytest.approx(5, rel=1e-2)
    # a less damped realised system moves faster than the configured model: positive overshoot
    x2 = np.zeros_like(F)
    x2[:, 1], v2 = response_to_force(5, 25, 100, t, F[:, 1])
    m2 = interaction_metrics(t, x2, np.zeros_like(x2), F, F, g, SETTINGS)
    v1 = response_to_force(5, 50, 100, t, F[:, 1])[1]
    expected = 100 * (np.abs(v2).max() / np.abs(v1).max() - 1)
    assert expected > 1
    assert m2.velocity_overshoot_pct == pytest.approx(expected, rel=0.02)
    assert m2.force_tracking_rmse_N > 0.1


def test_jerk_of_a_cubic_is_exact():
    t = np.arange(0, 1, DT)
    a = np.array([0.3, -0.2, 0.05])
    x = np.outer(t**3, a) + np.outer(t, [0.1, 0, 0])
    j, = savgol_derivatives(x, DT, 0.05, 3, (3,))
    assert np.allclose(j, 6 * a, atol=1e-6)
    F = np.zeros_like(x)
    F[100:300, 0] = 5.0
    m = interaction_metrics(t, x, np.zeros_like(x), F, F, AdmittanceGains.from_diagonal(5, 50, 100), SETTINGS)
    assert m.peak_jerk_m_s3 == pytest.approx(6 * np.linalg.norm(a), rel=1e-6)


def test_energy_of_a_known_velocity_profile():
    T, A, B = 2.0, 0.1, 50.0
    t = np.linspace(0, T, 20001)
    v = np.zeros((t.size, 3))
    v[:, 2] = A * np.sin(2 * np.pi * t / T)
    assert energy_dissipated_J(t, v, [B, B, B]) == pytest.approx(B * A**2 * T / 2, rel=1e-6)


def test_identification_and_rmse_on_exact_regressors():
    rng = np.random.default_rng(0)
    x, v, a = rng.normal(size=(3, 500))
    f = 4.0 * a + 30.0 * v + 80.0 * x
    assert identify_second_order(f, x, v, a) == pytest.approx((4.0, 30.0, 80.0))
    assert math.isnan(identify_second_order(f, x, v, np.zeros(500))[0])
    X, V, A = (np.stack([c, c, c], 1) for c in (x, v, a))
    F = np.stack([f, f, f], 1)
    assert force_tracking_rmse_N(F, X, V, A, 4.0, 30.0, 80.0) == pytest.approx(0.0, abs=1e-9)
    assert force_tracking_rmse_N(F + [0.3, 0.0, -0.4], X, V, A, 4.0, 30.0, 80.0) == pytest.approx(0.5)


def test_log_decrement_and_overshoot_helpers():
    zeta, wn = 0.2, 6.0
    t = np.arange(0, 5, 1e-3)
    wd = wn * math.sqrt(1 - zeta**2)
    x = 0.05 * np.exp(-zeta * wn * t) * np.cos(wd * t)
    v = np.gradient(x, t)
    assert log_decrement_zeta(t, x, v, 0.0, 1e-4) == pytest.approx(zeta, rel=0.02)
    assert math.isnan(log_decrement_zeta(t, np.exp(-t), -np.exp(-t), 0.0, 1e-4))  # no oscillation
    assert deviation_overshoot_pct(np.array([0, 1.2, 1.0]), np.array([0, 1, 2]), 2.5) == pytest.approx(20)
    assert velocity_overshoot_pct(0.9, 1.0) == pytest.approx(-10.0)  # signed: slower than the model


def test_no_pulse_gives_nan_with_design_zeta():
    t = np.arange(0, 2, DT)
    z = np.zeros((t.size, 3))
    m = interaction_metrics(t, z, z, z, z, AdmittanceGains.from_diagonal(5, 50, 100), SETTINGS)
    assert math.isnan(m.settling_time_s) and m.damping_ratio_method == "n/a"
    assert m.damping_ratio_design == pytest.approx(1.118034, abs=1e-6)


def test_model_prediction_paper_gains():
    g = AdmittanceGains.from_diagonal(5, 50, 100)
    t = np.arange(0, 8, DT)
    F = np.zeros((t.size, 3))
    F[(t >= 1) & (t < 3), 1] = -12
    p = model_prediction(g, t, F, SETTINGS)
    assert p.static_deflection_cm == pytest.approx(12.0)
    assert p.damping_ratio_design == pytest.approx(1.118034, abs=1e-6)
    assert p.damping_ratio == pytest.approx(1.118034, rel=0.03)  # the same estimator on the ideal response
    # the estimator's floor: a step force has infinite jerk and an RMSE residual at the corners,
    # which the closed-form column now shows instead of 0
    assert p.force_tracking_rmse_N > 0.1 and p.velocity_overshoot_pct < 0.1
    assert p.max_deviation_cm == pytest.approx(11.9, abs=0.05)
    assert p.settling_time_s == pytest.approx(1.59, abs=0.01)


def test_wilson_interval_and_describe():
    lo, hi = wilson_interval(19, 20)  # textbook value: 0.7639 – 0.9911
    assert (lo, hi) == pytest.approx((0.7639, 0.9911), abs=1e-4)
    assert wilson_interval(0, 10)[0] == 0.0 and wilson_interval(10, 10)[1] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="successes must be in"):
        wilson_interval(3, 2)
    d = describe([1.0, 2.0, 3.0, float("nan")])
    assert d["n"] == 3 and d["mean"] == 2.0 and d["std"] == 1.0 and d["p95"] == pytest.approx(2.9)
    assert describe([])["n"] == 0


def test_savitzky_golay_matches_scipy_interior_and_edges():
    from scipy.signal import savgol_filter

    rng = np.random.default_rng(0)
    for n, w, p, d in ((100, 25, 3, 0), (500, 25, 3, 2), (500, 25, 3, 3), (60, 11, 5, 1), (25, 25, 3, 1)):
        y = rng.normal(size=(n, 3)).cumsum(axis=0)
        ref = savgol_filter(y, w, p, deriv=d, delta=DT, axis=0, mode="interp")
        (ours,) = savgol_derivatives(y, DT, w * DT, p, (d,))
        assert np.abs(ours - ref).max() <= 1e-9 * np.abs(ref).max()
