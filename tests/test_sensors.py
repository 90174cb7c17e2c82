"""Sensor models against their parameters: F/T noise, bias, drift, sampling, latency, range,
resolution; the depth camera's z² error and invalid pixels; each profile's figures; the noisy
admittance response against the closed form."""

from __future__ import annotations

import numpy as np
import pytest

from sdlrun.choices import DepthProfile, SensorProfile
from sdlrun.core.sensors.depth_sensor import DepthSensorSpec, degrade_depth, depth_rms_m
from sdlrun.core.sensors.ft_sensor import FTSensorModel, FTSensorSpec
from sdlrun.experiment.loader import load_experiment
from sdlrun.experiment.profiles import DEPTH_PROFILES, FT_PROFILES
from sdlrun.experiment.settings.dynamics import ft_sensor_spec
from sdlrun.experiment.settings.sim import camera_spec
from tests.conftest import ROOT

T = 0.002


def _spec(**kw) -> FTSensorSpec:
    base = dict(noise_std_N=(0.0, 0.0, 0.0), bias_N=(0.0, 0.0, 0.0), drift_N_s=0.0, rate_hz=1e4, latency_s=0.0,
                quantum_N=0.0, range_N=(1e9, 1e9, 1e9))
    return FTSensorSpec(**{**base, **kw})


def _run(spec: FTSensorSpec, f_true, n: int, seed: int = 0) -> np.ndarray:
    m = FTSensorModel(spec, T, np.random.default_rng(seed))
    return np.array([m.read(np.asarray(f_true(k), float)) for k in range(n)])


@pytest.mark.parametrize("profile", list(SensorProfile))
def test_each_profile_noise_statistics_match_its_parameters(profile):
    exp = load_experiment(ROOT / "configs" / "smoke" / "hold_step.yaml", [f"sensor.profile={profile}"])
    spec = ft_sensor_spec(exp)
    want = np.broadcast_to(np.asarray(FT_PROFILES[profile]["noise_std_N"], float), (3,))
    assert spec.noise_std_N == pytest.approx(tuple(want))
    y = _run(spec, lambda k: [0.0, 0.0, 0.0], 20000, seed=3)
    m = FTSensorModel(spec, T, np.random.default_rng(3))
    bias = m.bias
    drift = m.drift * (np.arange(20000) * T)[:, None]
    resid = y - bias - drift
    if spec.rate_hz < 1 / T:  # a slower sensor holds its samples
        resid = resid[:: m.every]
    np.testing.assert_allclose(resid.std(axis=0), want, rtol=0.05, atol=1e-6)
    assert np.all(np.abs(bias) <= np.asarray(spec.bias_N) + 1e-12)


def test_bias_drift_latency_sampling_range_and_resolution_each_do_what_they_say():
    ramp = lambda k: [0.01 * k, 0.0, 0.0]  # noqa: E731  (a known true signal: 5 N/s)
    y = _run(_spec(latency_s=0.006), ramp, 50)
    assert y[10, 0] == pytest.approx(0.01 * 7) and y[0, 0] == 0.0  # three periods late, first reading before
    y = _run(_spec(rate_hz=125.0), ramp, 50)  # a new sample every 4 periods, held
    assert y[5, 0] == pytest.approx(0.04) and y[7, 0] == pytest.approx(0.04) and y[8, 0] == pytest.approx(0.08)
    y = _run(_spec(range_N=(0.2, 1e9, 1e9)), ramp, 50)
    assert y[:, 0].max() == pytest.approx(0.2)
    y = _run(_spec(quantum_N=0.05), ramp, 50)
    assert y[13, 0] == pytest.approx(0.15) and np.allclose(np.round(y[:, 0] / 0.05) * 0.05, y[:, 0])
    m = FTSensorModel(_spec(bias_N=(1.0, 2.0, 3.0), drift_N_s=0.5), T, np.random.default_rng(1))
    y = np.array([m.read(np.zeros(3)) for _ in range(1001)])
    assert np.linalg.norm(m.drift) == pytest.approx(0.5)
    np.testing.assert_allclose(y[1000] - y[0], m.drift * 1000 * T, atol=1e-12)  # linear drift
    np.testing.assert_allclose(y[0], m.bias)
    assert _spec().passes_through(T) and not _spec(latency_s=0.002).passes_through(T)
    # a slower sensor or a finite range is an error too, even with every other figure zero
    assert not _spec(rate_hz=100.0).passes_through(T) and not _spec(range_N=(30.0, 30.0, 30.0)).passes_through(T)
    assert _spec(rate_hz=500.0).passes_through(T)  # one fresh sample every 2 ms period


def test_depth_error_grows_with_the_square_of_distance_and_matches_the_formula():
    spec = DepthSensorSpec(**{**DEPTH_PROFILES[DepthProfile.REALSENSE_D435], "edge_invalid_px": 0,
                              "dark_threshold": 0, "specular_threshold": 256, "min_z_m": 0.0})
    rng = np.random.default_rng(0)
    gray = np.full((200, 200), 128, np.uint8)
    sig = {}
    for z in (0.5, 1.0, 2.0):
        d = degrade_depth(np.full((200, 200), z), gray, spec, rng)
        sig[z] = float(np.std(d - z))
        assert sig[z] == pytest.approx(float(depth_rms_m(z, spec)), rel=0.03)
    assert sig[1.0] / sig[0.5] == pytest.approx(4.0, rel=0.05) and sig[2.0] / sig[1.0] == pytest.approx(4.0, rel=0.05)
    assert float(depth_rms_m(0.5, spec)) == pytest.approx(0.25 * 0.08 / (424 * 0.05))  # 0.94 mm


def test_depth_invalid_pixels_at_edges_dark_bright_and_too_near():
    spec = DepthSensorSpec(**DEPTH_PROFILES[DepthProfile.REALSENSE_D435])
    z = np.full((60, 60), 0.6)
    z[:, 30:] = 1.2  # a depth step at column 30
    z[:5, :5] = 0.1  # nearer than MinZ
    gray = np.full((60, 60), 128, np.uint8)
    gray[40:45, 5:10] = 5  # IR-dark
    gray[40:45, 40:45] = 255  # specular
    d = degrade_depth(z, gray, spec, np.random.default_rng(0))
    bad = np.isnan(d)
    assert bad[:5, :5].all() and bad[40:45, 5:10].all() and bad[40:45, 40:45].all()
    assert bad[20, 27:33].all() and not bad[20, 26] and not bad[20, 34]  # ±2 px around the jump at 29|30
    assert bad.mean() < 0.2


def test_camera_spec_takes_the_depth_profile_and_overrides():
    exp = load_experiment(ROOT / "configs" / "smoke" / "vision.yaml", ["camera.depth.profile=realsense_d435",
                                                                      "camera.depth.subpixel=0.2"])
    d = camera_spec(exp).depth
    assert d.baseline_m == 0.05 and d.subpixel == pytest.approx(0.2) and d.min_z_m == 0.28 and not d.ideal
    assert camera_spec(load_experiment(ROOT / "configs" / "smoke" / "vision.yaml")).depth.ideal


def test_noisiest_sensor_still_matches_the_closed_form_within_5pct():
    from sdlrun.control.loop import AdmittanceExecutor
    from sdlrun.core.motion.trajectory import HoldPose
    from sdlrun.experiment.settings.control import control_settings
    from sdlrun.experiment.settings.dynamics import force_profile
    from sdlrun.experiment.settings.sim import world_spec
    from sdlrun.robot.model import ArmModel
    from sdlrun.sim.bullet.world import World
    from sdlrun.tasks.hold import deviation_metrics

    exp = load_experiment(ROOT / "configs" / "smoke" / "hold_step.yaml", [
        "sensor.profile=ur5e_builtin", "controller.latency_s=0.002", "forces.0.start_s=0.5",
        "forces.0.duration_s=2.0", "sim.max_duration_s=5.0"])
    with World(world_spec(exp)) as world:
        arm = ArmModel(world.urdf)
        p0, R0 = arm.fk(np.asarray(exp.robot.start_joints_rad, float))
        res = AdmittanceExecutor(world, arm, control_settings(exp), seed=4).run(
            HoldPose(p0, R0), force_profile(exp), exp.sim.max_duration_s)
    assert res.outcome == "ok"
    m, dev, model = deviation_metrics(res.log, exp.controller.admittance.gains())
    assert m.model.model_rmse_pct_of_peak <= 5.0
    assert 0.1 < np.std(res.log.f_meas[res.log.t_s < 0.4, 0]) < 1.75  # noisy, and low-passed


def test_a_sensor_range_set_on_the_ideal_profile_saturates_the_reading(runner, tmp_path):
    """An override on the ideal profile is not skipped: a 5 N range holds the 12 N push's reading to
    5 N, so the deviation stays under the 5 cm static deflection of 5 N at K_d = 100 N/m."""
    import pandas as pd

    from sdlrun.cli import app

    res = runner.invoke(app, ["simulate", str(ROOT / "configs" / "smoke" / "hold_step.yaml"), "--set",
                              "sensor.range_N=[5,5,5]", "--out", str(tmp_path / "r"), "--quiet"])
    assert res.exit_code == 0, res.output
    assert pd.read_csv(tmp_path / "r" / "metrics.csv").max_deviation_cm[0] < 5.0
