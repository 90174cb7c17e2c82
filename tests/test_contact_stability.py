"""The sampled contact loop's stability (sdlrun.core.stability.contact_stability) against cases known in closed
form, and against what the simulated hold measured in free space."""

from dataclasses import replace

import numpy as np
import pytest

from sdlrun.core.dynamics.wrench import lowpass_alpha
from sdlrun.core.stability.contact_stability import ContactLoop, analyse

T = 0.002
#: the hold's loop at 500 Hz: the 40 Hz filter, K_task 30, the joint PI, the UR5e's mass along z and
#: the 1.1 kg beyond the wrist sensor
LOOP = ContactLoop(M_d=5.0, B_d=50.0, K_d=100.0, K_e=0.0, D_e=0.0, period_s=T, filter_alpha=lowpass_alpha(40.0, T),
                   arm_mass_kg=3.70, sensor_mass_kg=1.1)


def test_delay_free_near_continuous_admittance_on_a_spring_is_stable_for_any_positive_gains():
    """M s² + (B + D_e) s + K + K_e has roots in the left half-plane for all positive coefficients."""
    rng = np.random.default_rng(3)
    for _ in range(25):
        M, B, K, Ke, De = np.exp(rng.uniform(np.log([0.1, 1.0, 1.0, 10.0, 0.1]), np.log([20, 500, 5000, 1e5, 100])))
        loop = ContactLoop(M, B, K, Ke, De, period_s=1e-5, ideal_tracking=True)
        assert loop.spectral_radius() < 1.0, (M, B, K, Ke, De)


def test_critical_delay_matches_the_hand_computed_one():
    """M s² + B s + K + K_e e^{−sτ} = 0 on the imaginary axis: (K − Mω²)² + (Bω)² = K_e² gives ω, and
    ωτ* = atan2(Bω, Mω² − K) the critical delay. M=1, B=10, K=100, K_e=2000: ω = 45.256 rad/s,
    τ* = 5.044 ms. The sampled loop (T = 50 µs, delay n T) turns unstable at the first n past it."""
    M, B, K, Ke = 1.0, 10.0, 100.0, 2000.0
    u = ((2 * K * M - B * B) + np.sqrt((2 * K * M - B * B) ** 2 - 4 * M * M * (K * K - Ke * Ke))) / (2 * M * M)
    w = np.sqrt(u)
    tau = np.arctan2(B * w, M * w * w - K) / w
    assert w == pytest.approx(45.256, abs=1e-3) and tau == pytest.approx(5.0437e-3, rel=1e-4)
    Ts = 5e-5
    verdicts = {n: ContactLoop(M, B, K, Ke, 0.0, Ts, sensor_delay_periods=n, ideal_tracking=True).stable()
                for n in range(95, 106)}
    first_unstable = min(n for n, ok in verdicts.items() if not ok)
    assert all(verdicts[n] for n in range(95, first_unstable))
    assert abs(first_unstable * Ts - tau) <= 2 * Ts  # within two periods (the reading's own half-period lags)


def test_free_space_verdicts_match_the_simulated_hold():
    """Measured on the PyBullet hold (K_e = 0): M_d 0.5 kg is unstable at 10 ms of sensor delay and stable at
    2 ms; 1 kg unstable at 10 ms; 2 kg unstable at 20 ms; 5 kg stable at 10, 20 and 50 ms. The model
    carries the cause: the delayed reading leaves m_s (a_k − a_{k−n}) of inertia in the force."""
    cases = [(0.5, 10, False), (0.5, 2, True), (1.0, 10, False), (2.0, 20, False), (5.0, 10, True), (5.0, 20, True),
             (5.0, 50, True)]
    for M, ms, stable in cases:
        assert replace(LOOP, M_d=M, sensor_delay_periods=ms // 2).stable() is stable, (M, ms)
    # without the mass beyond the sensor the delay alone does not destabilise free space
    assert replace(LOOP, M_d=0.5, sensor_delay_periods=5, sensor_mass_kg=0.0).stable()


def test_without_delay_the_inertia_compensation_cancels_exactly():
    a = replace(LOOP, K_e=5000.0).closed_loop_matrix()
    b = replace(LOOP, K_e=5000.0, sensor_mass_kg=0.0).closed_loop_matrix()
    assert np.allclose(np.sort(np.abs(np.linalg.eigvals(a))), np.sort(np.abs(np.linalg.eigvals(b))), atol=1e-9)


def test_characteristic_polynomial_roots_are_the_closed_loop_poles():
    loop = replace(LOOP, K_e=2e4, sensor_delay_periods=2)
    roots = np.roots(loop.characteristic_polynomial())
    assert np.max(np.abs(roots)) == pytest.approx(loop.spectral_radius(), rel=1e-6)
    assert len(roots) == loop.closed_loop_matrix().shape[0]


def test_margin_is_the_signed_relative_distance_to_the_nearest_boundary():
    stable = analyse(replace(LOOP, K_e=3000.0, sensor_delay_periods=5))
    k = stable.critical_stiffness_N_m
    assert stable.stable and 3000.0 < k < 1e6
    assert stable.margin == pytest.approx((k - 3000.0) / k)
    assert replace(LOOP, K_e=k * 0.99, sensor_delay_periods=5).stable()
    assert not replace(LOOP, K_e=k * 1.01, sensor_delay_periods=5).stable()
    unstable = analyse(replace(LOOP, K_e=3e4, sensor_delay_periods=5))
    assert not unstable.stable and unstable.margin == pytest.approx((k - 3e4) / 3e4, rel=2e-3)
    # unstable for every stiffness (free space already is): no boundary, margin −1
    hopeless = analyse(replace(LOOP, M_d=0.5, K_e=1e3, sensor_delay_periods=5))
    assert not hopeless.stable and np.isnan(hopeless.critical_stiffness_N_m) and hopeless.margin == -1.0
