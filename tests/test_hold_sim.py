"""Admittance execution in PyBullet against the closed-form mass-spring-damper (not timed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sdlrun.control.loop import AdmittanceExecutor
from sdlrun.core.dynamics.model import settling_time_after
from sdlrun.core.motion.trajectory import MinJerkLine
from sdlrun.experiment.loader import load_experiment
from sdlrun.experiment.settings.control import control_settings
from sdlrun.experiment.settings.dynamics import force_profile
from sdlrun.experiment.settings.sim import world_spec
from sdlrun.robot.model import ArmModel
from sdlrun.sim.bullet.world import World
from sdlrun.tasks.hold import deviation_metrics

ROOT = Path(__file__).resolve().parent.parent

BASE = ROOT / "configs" / "smoke" / "hold_step.yaml"


def run(overrides: list[str], move_m=(0.0, 0.0, 0.0), seed: int = 0):
    exp = load_experiment(BASE, overrides)
    with World(world_spec(exp)) as world:
        arm = ArmModel(world.urdf)
        p0, R0 = arm.fk(np.asarray(exp.robot.start_joints_rad, float))
        ref = MinJerkLine(p0, R0, np.asarray(move_m), 1.0, 2.0)
        res = AdmittanceExecutor(world, arm, control_settings(exp), seed=seed).run(
            ref, force_profile(exp), exp.sim.max_duration_s)
    return exp, res


@pytest.fixture(scope="module")
def paper():
    return run(["forces.0.start_s=0.5", "forces.0.duration_s=2.0", "sim.max_duration_s=5.0"])


def test_paper_gains_match_closed_form(paper):
    exp, res = paper
    assert res.outcome == "ok"
    m, dev, model = deviation_metrics(res.log, exp.controller.admittance.gains())
    peak = np.abs(model[:, 1]).max()
    assert peak == pytest.approx(0.1192, abs=0.001)  # ramped 12 N, 2 s
    assert m.model.model_rmse_pct_of_peak <= 5.0
    assert np.abs(dev[:, 1]).max() == pytest.approx(peak, rel=0.05)
    t = res.log.t_s
    release = 2.5
    ts_sim = settling_time_after(t, dev[:, 1], release, 0.02)
    ts_model = settling_time_after(t, model[:, 1], release, 0.02)
    assert ts_model == pytest.approx(1.59, abs=0.05)
    assert ts_sim == pytest.approx(ts_model, rel=0.05)


def test_sensor_matches_applied_force_after_settling(paper):
    _, res = paper
    t = res.log.t_s
    window = (t > 1.5) & (t < 2.4)  # the ramp is done, the arm moves slowly
    err = np.abs(res.log.f_meas[window] - res.log.f_ext[window])
    assert err.max() < 0.5
    assert np.mean(res.log.f_meas[window, 1]) == pytest.approx(-12.0, abs=0.1)


def _peaks(x: np.ndarray) -> np.ndarray:
    return np.nonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]))[0] + 1


def test_underdamped_overshoot_and_period():
    exp, res = run(["controller.admittance.M_d=2", "controller.admittance.B_d=8", "controller.admittance.K_d=200",
                    "forces.0.direction=+x", "forces.0.magnitude_N=10", "forces.0.ramp_s=0.02",
                    "forces.0.start_s=0.5", "forces.0.duration_s=1.5"])
    assert res.outcome == "ok"
    g = exp.controller.admittance.gains()
    assert g.damping_ratio[0] == pytest.approx(0.2)
    m, dev, model = deviation_metrics(res.log, g)
    assert m.model.model_rmse_pct_of_peak <= 5.0
    t, x, xm = res.log.t_s, dev[:, 0], model[:, 0]
    static = 10.0 / 200.0
    during = (t > 0.5) & (t < 2.0)
    over_sim = (x[during].max() - static) / static
    over_model = (xm[during].max() - static) / static
    assert over_model > 0.3
    assert over_sim == pytest.approx(over_model, rel=0.05)
    after = t > 2.0
    pk = _peaks(np.where(after, x, -np.inf))
    period_sim = np.median(np.diff(t[pk][:4]))
    wd = np.sqrt(200 / 2) * np.sqrt(1 - 0.2**2)
    assert period_sim == pytest.approx(2 * np.pi / wd, rel=0.05)


def test_no_force_holds_within_1mm_for_10s():
    _, res = run(["forces=[]", "sim.max_duration_s=10"])
    dev = res.log.deviation
    assert res.outcome == "ok" and res.log.t_s[-1] == pytest.approx(10.0)
    assert np.linalg.norm(dev, axis=1).max() < 1e-3


def test_tracks_moving_reference_within_2mm():
    _, res = run(["forces=[]", "sim.max_duration_s=4"], move_m=(0.0, 0.15, -0.1))
    dev = res.log.deviation
    moved = np.linalg.norm(res.log.x_d[-1] - res.log.x_d[0])
    assert moved == pytest.approx(np.hypot(0.15, 0.1), abs=1e-6)
    assert np.linalg.norm(dev, axis=1).max() < 2e-3


@pytest.mark.parametrize("axis,sign", [(0, 1.0), (1, -1.0), (2, 1.0), (2, -1.0)])
def test_sensor_sign_and_frame_each_axis(axis, sign):
    d = [0.0, 0.0, 0.0]
    d[axis] = sign
    _, res = run([f"forces.0.direction=[{d[0]}, {d[1]}, {d[2]}]", "forces.0.magnitude_N=8", "forces.0.start_s=0.2",
                  "forces.0.duration_s=1.0", "sim.max_duration_s=1.3"])
    t = res.log.t_s
    w = (t > 0.6) & (t < 1.15)
    f = res.log.f_meas[w].mean(axis=0)
    assert f[axis] == pytest.approx(8.0 * sign, abs=0.3)
    assert np.abs(np.delete(f, axis)).max() < 0.3
    dev = res.log.deviation[:, axis]
    assert np.sign(dev[w][-1]) == sign  # the arm yields along the push


def test_protective_stop_on_large_force():
    _, res = run(["forces.0.magnitude_N=80", "controller.protective_stop_N=60"])
    assert res.outcome == "protective_stop"
    assert "> 60 N" in res.reason
    assert res.log.t_s[-1] < 1.0  # stopped during the ramp of the pulse (onset 0.5 s)
