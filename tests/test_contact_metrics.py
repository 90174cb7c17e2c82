"""The contact task's closed form and metrics (sdlrun.core.dynamics.contact) on closed-form signals with noise,
and the guards that name a contact's instability (sdlrun.core.analysis.oscillation)."""

import numpy as np
import pytest

from sdlrun.choices import ContactSurface
from sdlrun.core.analysis.oscillation import BounceGuard, OscillationGuard
from sdlrun.core.dynamics.contact import closed_form_contact_force_N, contact_geometry, contact_metrics, settled_band_N

T = 0.002


def test_closed_form_is_two_springs_in_series():
    assert closed_form_contact_force_N(100.0, 5000.0, 0.05) == pytest.approx(100 * 5000 / 5100 * 0.05)
    assert closed_form_contact_force_N(100.0, 1e12, 0.05) == pytest.approx(5.0)  # a rigid wall: K_d depth
    assert closed_form_contact_force_N(100.0, 100.0, 0.05) == pytest.approx(2.5)  # equal springs share the depth
    assert closed_form_contact_force_N(0.0, 5000.0, 0.05) == 0.0  # free floating yields completely


def test_geometry_puts_the_surface_gap_from_the_probe_and_the_reference_beyond_it():
    p0 = np.array([0.35, 0.13, 0.33])
    table = contact_geometry(p0, ContactSurface.TABLE, 0.04, 0.05, 0.02)
    assert np.allclose(table.surface_point_B_m, [0.35, 0.13, 0.27]) and np.allclose(table.normal_B, [0, 0, 1])
    assert np.allclose(table.reference_B_m, [0.35, 0.13, 0.24])  # probe tip (TCP − r) 5 cm below the face
    wall = contact_geometry(p0, ContactSurface.WALL, 0.04, 0.05, 0.02)
    assert np.allclose(wall.surface_point_B_m, [0.41, 0.13, 0.33])
    assert np.allclose(wall.reference_B_m, [0.44, 0.13, 0.33])


def _signal(noise_N: float, seed: int = 0):
    """0 until contact at 0.5 s, then F_ss + A e^{−(t − 0.5)/τ}: F_ss = 5 N, A = 10 N, τ = 0.1 s."""
    t = np.arange(0, 3.0, T)
    f = np.where(t >= 0.5, 5.0 + 10.0 * np.exp(-(t - 0.5) / 0.1), 0.0)
    return t, f + np.random.default_rng(seed).normal(0, noise_N, t.size)


def test_contact_metrics_on_a_decaying_impact_with_noise():
    t, f = _signal(0.01)
    m = contact_metrics(t, f, f, approach_start_s=0.0, window=(2.5, 3.0), closed_form_N=5.0, threshold_N=0.5,
                        band_share=0.02, noise_sigmas=3.0, band_floor_N=0.05)
    assert m.contact_force_N == pytest.approx(5.0, abs=0.005)
    assert m.contact_force_error_pct == pytest.approx(0.0, abs=0.1)
    assert m.peak_impact_force_N == pytest.approx(15.0, abs=0.05)
    assert m.contact_force_overshoot_pct == pytest.approx(200.0, abs=1.0)
    assert m.time_to_contact_s == pytest.approx(0.5, abs=T)
    assert m.contact_band_N == pytest.approx(0.1, rel=1e-3)  # 2 % of 5 N beats 3 σ = 0.03 N
    # 10 e^{−Δ/0.1} = 0.1 N at Δ = 0.1 ln 100 = 0.461 s; the noise moves the last exit by a few periods
    assert m.time_to_steady_contact_s == pytest.approx(0.1 * np.log(100), abs=0.02)
    assert m.contact_force_spread_N < 0.05


def test_contact_metrics_when_the_probe_never_touches():
    t = np.arange(0, 2.0, T)
    m = contact_metrics(t, np.zeros_like(t), np.zeros_like(t), approach_start_s=0.0, window=(1.5, 2.0),
                        closed_form_N=5.0, threshold_N=0.5, band_share=0.02, noise_sigmas=3.0, band_floor_N=0.05)
    assert m.contact_force_N == 0.0 and m.contact_force_error_pct == pytest.approx(-100.0)
    assert np.isnan(m.peak_impact_force_N) and np.isnan(m.time_to_steady_contact_s)


def test_settled_band():
    assert settled_band_N(4.9, 0.0) == pytest.approx(0.49)
    assert settled_band_N(4.9, 0.2) == pytest.approx(1.0)
    assert settled_band_N(0.0, 0.0) == 0.25


def _bounces(peaks, period_s=0.5, contact_s=0.03):
    """Half-sine impacts of the given peaks, one every period_s, the tool in the air in between."""
    t = np.arange(0, period_s * len(peaks), T)
    f = np.zeros_like(t)
    for i, p in enumerate(peaks):
        s = (t >= i * period_s) & (t < i * period_s + contact_s)
        f[s] = p * np.sin(np.pi * (t[s] - i * period_s) / contact_s)
    return t, f


def _first_alarm(guard, t, f):
    for tk, fk in zip(t, f, strict=True):
        why = guard.update(tk, fk)
        if why:
            return why
    return None


def test_bounce_guard_names_a_non_decaying_series_of_impacts():
    t, f = _bounces([150, 160, 155, 158, 162, 160])
    why = _first_alarm(BounceGuard(5.0, 0.5, 3), t, f)
    assert why is not None and why.startswith("unstable: the tool bounced 5 times on the surface without decaying")


def test_bounce_guard_names_a_limit_cycle_that_alternates_a_hard_and_a_light_strike():
    """Measured in contact (M_d 1.5 kg, K_e 2·10⁴ N/m, τ 6 ms): 20 N then 5.8 N, again and again; a
    comparison with the strike just before reads it as decay, with the one two before it is none."""
    t, f = _bounces([20.1, 5.86, 20.1, 5.84, 20.12, 5.81, 20.16, 5.77])
    why = _first_alarm(BounceGuard(5.0, 0.5, 3), t, f)
    assert why is not None and why.startswith("unstable: the tool bounced 5 times on the surface without decaying")
    t, f = _bounces([20 * 0.8**k if k % 2 == 0 else 6 * 0.8**k for k in range(10)])  # the same, decaying
    assert _first_alarm(BounceGuard(5.0, 0.5, 3), t, f) is None


def test_bounce_guard_lets_a_decaying_series_and_a_held_contact_pass():
    t, f = _bounces([100 * 0.7**k for k in range(10)])  # a stable loop after a hard impact
    assert _first_alarm(BounceGuard(5.0, 0.5, 3), t, f) is None
    t = np.arange(0, 3, T)
    assert _first_alarm(BounceGuard(5.0, 0.5, 3), t, 5.0 + 0.2 * np.sin(2 * np.pi * 3 * t)) is None


def test_oscillation_guard_names_an_asymmetric_oscillation():
    """A tool chattering on a stiff surface at 20 Hz: 10 ms pressed (to 25 N), 40 ms in the air. Its
    half-cycles differ (short and strong, long and weak), its full cycles do not."""
    t, f = _bounces([25.0] * 40, period_s=0.05, contact_s=0.01)
    guard = OscillationGuard(T, 5.0, 5.0)
    fs = np.stack([np.zeros_like(f), np.zeros_like(f), f], axis=1)
    why = next((w for tk, fk in zip(t, fs, strict=True) if (w := guard.update(tk, fk))), None)
    assert why is not None and "oscillation of the measured force along z" in why
    assert "20.0 Hz" in why
