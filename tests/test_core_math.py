"""numpy core: admittance discretisation, closed-form model, forces, frames, wrench estimate."""

from __future__ import annotations

import numpy as np
import pytest

from sdlrun.core.dynamics.admittance import (
    AdmittanceFilter,
    AdmittanceGains,
    check_discrete_stability,
    discrete_matrices,
)
from sdlrun.core.dynamics.forces import ForceProfile, Pulse
from sdlrun.core.dynamics.model import response_to_force, settling_time_after, static_deflection_m, step_response
from sdlrun.core.dynamics.wrench import WristForceEstimator, lowpass_alpha
from sdlrun.core.geometry.frames import (
    geodesic_angle_rad,
    matrix_to_rpy,
    orientation_error,
    rotation_log,
    rpy_to_matrix,
)


def test_paper_gains_worked_out():
    g = AdmittanceGains.from_diagonal(5, 50, 100)
    assert g.damping_ratio[0] == pytest.approx(1.118034, abs=1e-6)
    assert g.natural_frequency_rad_s[0] == pytest.approx(4.472136, abs=1e-6)
    assert sorted(g.poles(0).real) == pytest.approx([-7.236068, -2.763932], abs=1e-6)
    assert static_deflection_m(12, 100) == pytest.approx(0.12)


@pytest.mark.parametrize("M,B,K", [(5, 50, 100), (2, 8, 200), (1, 2 * np.sqrt(50), 50), (3, 30, 0)])
def test_zoh_filter_matches_closed_form_step(M, B, K):
    dt = 0.002
    f = AdmittanceFilter(AdmittanceGains.from_diagonal(M, B, K), dt, "zoh")
    t = np.arange(1, 1501) * dt
    xs = np.array([f.step(np.array([12.0, 0, 0]))[0] for _ in t])
    assert np.max(np.abs(xs - step_response(M, B, K, 12.0, t))) < 1e-10


def test_response_to_force_matches_step_and_settling():
    t = np.arange(0, 6, 0.002)
    F = np.where(t < 2.0, 12.0, 0.0)
    x, v = response_to_force(5, 50, 100, t, F)
    assert x.max() == pytest.approx(0.11923, abs=2e-5)
    assert np.allclose(x[: t.searchsorted(2.0) + 1], step_response(5, 50, 100, 12.0, t[: t.searchsorted(2.0) + 1]),
                       atol=1e-12)
    assert settling_time_after(t, x, 2.0, 0.02) == pytest.approx(1.59, abs=0.01)
    assert settling_time_after(t, x, 2.0, 0.05) == pytest.approx(1.26, abs=0.01)


@pytest.mark.parametrize("m", [1, 2, 3, 7, 64, 1000, 1025])
def test_zoh_prefix_scan_equals_the_sequential_recurrence(m):
    from sdlrun.core.dynamics.model import _zoh_scan

    rng = np.random.default_rng(m)
    Phi = np.array([[0.99, 0.0019], [-0.2, 0.9]]) + rng.normal(0, 1e-3, (2, 2))
    u = rng.normal(0, 1, (m, 2))
    s, want = np.zeros(2), np.zeros((m, 2))
    for k in range(m):
        s = Phi @ s + u[k]
        want[k] = s
    np.testing.assert_allclose(_zoh_scan(Phi, u), want, rtol=1e-11, atol=1e-13)


def test_non_uniform_sampling_uses_each_interval():
    t = np.concatenate([np.arange(0, 1, 0.002), 1 + np.arange(1, 201) * 0.005])  # 2 ms, then 5 ms
    F = np.full(t.size, 12.0)
    x, _ = response_to_force(5, 50, 100, t, F)
    assert np.max(np.abs(x - step_response(5, 50, 100, 12.0, t))) < 1e-10


def test_semi_implicit_instability_detected_and_zoh_always_stable():
    g = AdmittanceGains.from_diagonal(0.01, 1.0, 1e5)
    ok, why = check_discrete_stability(g, 0.1, "semi_implicit")
    assert not ok and "spectral radius" in why
    Ad, _ = discrete_matrices(g, 0.1, "zoh")
    assert np.max(np.abs(np.linalg.eigvals(Ad[0]))) < 1.0
    assert check_discrete_stability(AdmittanceGains.from_diagonal(5, 50, 100), 0.002, "semi_implicit", 30)[0]


def test_free_axis_k_zero_is_allowed():
    assert check_discrete_stability(AdmittanceGains.from_diagonal(5, 50, 0), 0.002, "zoh")[0]


@pytest.mark.parametrize("bad", [(0, 1, 1), (1, 0, 1), (1, 1, -1), (-1, 1, 1), ((1, 1), 1, 1)])
def test_eq14_refused(bad):
    with pytest.raises(ValueError):
        AdmittanceGains.from_diagonal(*bad)


def test_pulse_shapes():
    d = np.array([0.0, -1.0, 0.0])
    ramp = Pulse(d, 12.0, 1.0, 2.0, "ramp", 0.1)  # magnitude_at takes the pulse's own time t − t0
    assert ramp.magnitude_at(-0.01) == 0 and ramp.magnitude_at(0.05) == pytest.approx(6.0)
    assert ramp.magnitude_at(1.0) == 12.0 and ramp.magnitude_at(1.95) == pytest.approx(6.0)
    assert ramp.magnitude_at(2.0) == 0.0
    hs = Pulse(d, 10.0, 0.0, 1.0, "half_sine", 0.0)
    assert hs.magnitude_at(0.5) == pytest.approx(10.0)
    prof = ForceProfile([ramp, Pulse(-d, 10.0, 1.5, 1.0, "step", 0.0)])
    assert prof.at(0.99) == pytest.approx([0.0, 0.0, 0.0]) and prof.at(1.05)[1] == pytest.approx(-6.0)
    assert prof.at(2.0) == pytest.approx([0.0, -2.0, 0.0])
    assert prof.last_release_s == 3.0 and prof.first_onset_s == 1.0


def test_phase_tied_pulse_starts_with_its_phase_and_reports_outlasting_it():
    d = np.array([0.0, -1.0, 0.0])
    prof = ForceProfile([Pulse(d, 12.0, 0.5, 2.0, "step", 0.0, phase="transit"),
                         Pulse(-d, 5.0, 0.2, 0.5, "step", 0.0, phase="descent")])
    assert prof.at(0.6) == pytest.approx([0, 0, 0])  # the transit has not started
    prof.start_phase("transit", 3.0)
    prof.start_phase("transit", 7.0)  # a second start (a replan) does not move the pulse
    assert prof.at(3.49)[1] == 0.0 and prof.at(3.5)[1] == -12.0 and prof.at(5.49)[1] == -12.0
    assert prof.at(5.5)[1] == 0.0
    assert prof.outlasting({"transit": 6.0}) == []
    (line,) = prof.outlasting({"transit": 5.0})
    assert line == ("forces.0 (12 N, transit + 0.5 s for 2 s) outlasted its phase by 0.50 s "
                    "(the transit ended at 5.00 s)")
    assert prof.outlasting({"descent": 1.0}) == []  # the descent never started: the pulse never acted


def test_rotation_helpers_round_trip():
    rng = np.random.default_rng(0)
    for _ in range(50):
        rpy = rng.uniform([-3, -1.5, -3], [3, 1.5, 3])
        R = rpy_to_matrix(*rpy)
        assert np.allclose(matrix_to_rpy(R), rpy, atol=1e-9)
        w = rotation_log(R)
        assert np.linalg.norm(w) == pytest.approx(geodesic_angle_rad(np.eye(3), R), abs=1e-9)
    R1, R2 = rpy_to_matrix(0.1, 0.2, 0.3), rpy_to_matrix(0.1, 0.25, 0.3)
    e = orientation_error(R2, R1)
    assert np.linalg.norm(e) == pytest.approx(geodesic_angle_rad(R1, R2), abs=1e-9)


def test_wrench_estimator_removes_weight_and_inertia():
    g = np.array([0.0, 0.0, -9.81])
    est = WristForceEstimator(1.1, g, 0.002, 1e6, 0.0)
    R = rpy_to_matrix(0.3, -0.2, 1.0)
    f_ext, a = np.array([1.0, -12.0, 3.0]), np.array([0.5, 0.0, -2.0])
    # parent force on the distal body: m a = F_parent + F_ext + m g
    r_S = R.T @ (1.1 * a - f_ext - 1.1 * g)
    assert est.compensated(r_S, R, a) == pytest.approx(f_ext)
    assert lowpass_alpha(40.0, 0.002) == pytest.approx(1 - np.exp(-2 * np.pi * 0.08))
