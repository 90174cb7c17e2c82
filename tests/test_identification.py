"""Identification with standard errors, its undefined cases, the apparent lag, the plateau test and
the voiding of an aborted trial's timings (sdlrun.core.analysis.identify / apparent,
sdlrun.metrics.aborted): closed forms and seeded noise, no simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sdlrun.choices import Outcome
from sdlrun.core.analysis.apparent import apparent_lag_s, delayed_apparent_mass_kg, plateau_s, sensing_offset_N
from sdlrun.core.analysis.identify import Fit, identify_integral
from sdlrun.core.analysis.metrics import interaction_metrics
from sdlrun.core.dynamics.admittance import AdmittanceGains
from sdlrun.core.dynamics.model import predict_response
from sdlrun.experiment.settings import defaults
from sdlrun.experiment.settings.dynamics import metric_settings
from sdlrun.metrics.aborted import void_aborted

T = 0.002
SETTINGS = metric_settings(defaults())


def _ramp(t, F_N=12.0, start_s=1.0, duration_s=2.0, ramp_s=0.05):
    up = np.clip((t - start_s) / ramp_s, 0, 1)
    down = np.clip((start_s + duration_s - t) / ramp_s, 0, 1)
    return F_N * np.minimum(up, down)


def _response(M, B, K, f, t):
    F = np.zeros((t.size, 3))
    F[:, 1] = -f
    return F, predict_response(np.full(3, M), np.full(3, B), np.full(3, K), t, F)[0]


@pytest.mark.parametrize("position_noise_m", [0.0, 2e-4])
def test_the_standard_error_covers_the_scatter_over_noise_seeds(position_noise_m):
    """Over 30 seeds of 0.3 N force noise (and 0.2 mm of position noise) the spread of M̂, B̂, K̂ is
    of the order of the reported SE (within a factor 1.6 either way; measured 0.81–1.36 over three
    gain sets, white and 40 Hz-filtered force noise, 0–0.2 mm position noise): the sandwich
    estimator neither hides nor invents the noise."""
    t = np.arange(0.0, 6.0, T)
    F, x = _response(5.0, 44.7, 100.0, _ramp(t), t)
    fits = []
    for seed in range(30):
        rng = np.random.default_rng(seed)
        fits.append(identify_integral(t, -F[:, 1] + rng.normal(0, 0.3, t.size),
                                      -x[:, 1] + rng.normal(0, 1.0, t.size) * position_noise_m))
    for value, se in (("M_kg", "M_se_kg"), ("B_Ns_m", "B_se_Ns_m"), ("K_N_m", "K_se_N_m")):
        spread = float(np.std([getattr(f, value) for f in fits], ddof=1))
        median_se = float(np.median([getattr(f, se) for f in fits]))
        assert spread / 1.6 < median_se < 1.6 * spread, (value, spread, median_se)


def test_no_stiffness_refits_without_a_spring_and_leaves_k_and_zeta_empty():
    t = np.arange(0.0, 5.0, T)
    F, x = _response(5.0, 50.0, 0.0, _ramp(t), t)
    fit = identify_integral(t, -F[:, 1], -x[:, 1])
    assert math.isnan(fit.K_N_m) and fit.problem("K").startswith("no stiffness: K̂ = ")
    assert fit.M_kg == pytest.approx(5.0, rel=0.01) and fit.B_Ns_m == pytest.approx(50.0, rel=0.01)
    assert math.isnan(fit.damping_ratio)
    m = interaction_metrics(t, x, np.zeros_like(x), F, F, AdmittanceGains.from_diagonal(5, 50, 0), SETTINGS)
    for name in ("damping_ratio", "damping_ratio_fit", "damping_ratio_design", "recovery_time_s",
                 "deviation_overshoot_pct", "apparent_K_N_m"):
        assert math.isnan(getattr(m, name)), name
        assert any(n.startswith(f"{name}: no stiffness") for n in m.undefined_metrics), name


def test_a_force_that_opposes_the_motion_is_non_physical_and_nothing_is_published():
    t = np.arange(0.0, 6.0, T)
    F, x = _response(5.0, 44.7, 100.0, _ramp(t), t)
    fit = identify_integral(t, F[:, 1], -x[:, 1])  # the sign flipped: K̂ comes out negative
    assert all(math.isnan(v) for v in (fit.M_kg, fit.B_Ns_m, fit.K_N_m))
    assert fit.problem("M").startswith("non-physical fit: K̂ = -")


def test_a_parameter_lost_in_the_noise_is_not_identified():
    """M of a heavily damped push under strong noise: its SE exceeds half its value → empty, B and K kept."""
    t = np.arange(0.0, 6.0, T)
    F, x = _response(0.2, 200.0, 100.0, _ramp(t), t)
    fit = identify_integral(t, -F[:, 1] + np.random.default_rng(1).normal(0, 1.0, t.size), -x[:, 1])
    assert math.isnan(fit.M_kg) and fit.problem("M").startswith("not identified: M̂ = ")
    assert fit.B_Ns_m == pytest.approx(200.0, rel=0.05) and fit.K_N_m == pytest.approx(100.0, rel=0.05)


def test_the_force_lead_pairs_a_force_logged_one_period_late():
    t = np.arange(0.0, 6.0, T)
    F, x = _response(2.0, 160.0, 200.0, _ramp(t), t)
    late = np.r_[0.0, -F[:-1, 1]]  # the force logged one sample after it acted
    assert identify_integral(t, late, -x[:, 1]).M_kg < 0.9 * 2.0  # paired as logged: −B T of mass
    assert identify_integral(t, late, -x[:, 1], force_lead=1).M_kg == pytest.approx(2.0, rel=0.01)


def test_the_apparent_fit_adds_the_sensing_offset_the_push_does_not_carry():
    """The loop followed F_m = F_a + 0.5 N + 0.02 N/s · t (a residual bias and drift); fitted against
    F_a alone the stiffness is off, with the offset taken from the rest around the push it is not."""
    t = np.arange(0.0, 8.0, T)
    f = _ramp(t)
    Fm, x = _response(5.0, 44.7, 100.0, f + 0.5 + 0.02 * t, t)
    Fa = np.zeros_like(Fm)
    Fa[:, 1] = -f
    plain = identify_integral(t, f, -x[:, 1])
    assert plain.problems or abs(plain.K_N_m / 100 - 1) > 0.02  # wrong, or refused
    offset = sensing_offset_N(t, f, -Fm[:, 1], 1.0, 3.0)
    assert offset == pytest.approx(0.5 + 0.02 * t, abs=1e-9)
    m = interaction_metrics(t, x, np.zeros_like(x), Fa, Fm, AdmittanceGains.from_diagonal(5, 44.7, 100), SETTINGS)
    assert m.apparent_K_N_m == pytest.approx(100.0, rel=0.01) and m.apparent_M_kg == pytest.approx(5.0, rel=0.02)


def test_the_apparent_lag_inverts_the_delayed_loop_model():
    ctrl = Fit(5.0, 50.0, 100.0)
    for tau in (0.0, 0.004, 0.012):
        app = Fit(delayed_apparent_mass_kg(M_kg=5.0, B_Ns_m=50.0, K_N_m=100.0, lag_s=tau), 50.0 + 100 * tau, 100.0)
        assert apparent_lag_s(apparent=app, controller=ctrl) == pytest.approx(tau, abs=1e-12)
    free = Fit(5.0, 50.0, math.nan)
    assert apparent_lag_s(apparent=Fit(5.5, 50.0, math.nan), controller=free) == pytest.approx(0.01)
    assert math.isnan(apparent_lag_s(apparent=Fit(), controller=ctrl))


def test_a_plateau_is_the_hold_of_a_ramp_and_nothing_of_a_half_sine():
    t = np.arange(0.0, 4.0, T)
    assert plateau_s(t, _ramp(t)) == pytest.approx(2.0 - 2 * 0.05 * 0.95, abs=2 * T)
    half_sine = np.where((t > 1) & (t < 3), 12 * np.sin(np.pi * (t - 1) / 2), 0.0)
    assert plateau_s(t, half_sine) == pytest.approx(2 * math.acos(0.95) / math.pi * 2, abs=2 * T)
    F, x = _response(5.0, 50.0, 100.0, half_sine, t)
    m = interaction_metrics(t, x, np.zeros_like(x), F, F, AdmittanceGains.from_diagonal(5, 50, 100), SETTINGS)
    assert math.isnan(m.deviation_overshoot_pct)
    assert any(n.startswith("deviation_overshoot_pct: no plateau: ") for n in m.undefined_metrics)


def test_an_aborted_trial_has_no_response_time_and_says_why_once():
    row = {"settling_time_s": 0.0, "recovery_time_s": 0.0, "max_deviation_cm": 1.0, "undefined_metrics": []}
    out = void_aborted(void_aborted(row, Outcome.UNSTABLE), Outcome.UNSTABLE)
    assert math.isnan(out["settling_time_s"]) and math.isnan(out["recovery_time_s"]) and out["max_deviation_cm"] == 1.0
    assert out["undefined_metrics"] == [
        "settling_time_s: unstable trial (an aborted execution has no response time)",
        "recovery_time_s: unstable trial (an aborted execution has no response time)"]
    assert void_aborted(row, Outcome.OK) is row
    assert void_aborted({}, Outcome.ERROR) == {}  # an error with no metrics gains no column


def test_no_metric_is_ever_infinite():
    from sdlrun.metrics.aborted import finite_only
    from sdlrun.rundir.trials import TrialResult

    r = TrialResult(0, 1, Outcome.OK, "completed", {"velocity_overshoot_pct": math.inf, "max_deviation_cm": 1.0})
    assert math.isnan(r.metrics["velocity_overshoot_pct"]) and r.metrics["max_deviation_cm"] == 1.0
    assert r.metrics["undefined_metrics"] == ["velocity_overshoot_pct: infinite (a division by zero: no value)"]
    row = {"max_deviation_cm": 1.0}
    assert finite_only(row) is row
