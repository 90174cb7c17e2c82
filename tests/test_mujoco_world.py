"""The MuJoCo world behind the engine boundary (issue 25, part 1): the same arm reads the same
wrist force as in PyBullet, hold_step agrees with the closed form and with PyBullet, runs are
deterministic across executors, and a report puts the engines side by side."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from sdlrun.cli import app
from tests.conftest import ROOT, report_markdown

mujoco = pytest.importorskip("mujoco")

HOLD = str(ROOT / "configs" / "smoke" / "hold_step.yaml")
FAST = ["--quiet", "--set", "output.plots=none", "--set", "effort.enabled=false"]


def _worlds():
    from sdlrun.experiment.loader import load_experiment
    from sdlrun.experiment.settings.sim import world_spec
    from sdlrun.sim.bullet.world import World
    from sdlrun.sim.mujoco.world import MujocoWorld

    spec = world_spec(load_experiment(HOLD))
    return spec, World(spec), MujocoWorld(spec)


def test_the_mujoco_world_has_every_member_of_the_engine_boundary():
    from sdlrun.sim.protocol import WorldLike

    _, pb_world, mj_world = _worlds()
    with pb_world, mj_world:
        assert isinstance(mj_world, WorldLike)
        assert [b[0] for b in mj_world.static_boxes] == [b[0] for b in pb_world.static_boxes]
        assert mj_world.table_top_z_world_m == pb_world.table_top_z_world_m


def test_both_engines_read_the_same_wrist_force_at_rest_and_under_a_push():
    """Same arm, same torques (gravity and Coriolis from pinocchio), 20 steps at rest then 50 steps
    with 10 N along the TCP's z: the raw flange readings and the TCP poses agree."""
    from sdlrun.robot.model import ArmModel

    spec, pb_world, mj_world = _worlds()
    readings, poses = [], []
    for w in (pb_world, mj_world):
        with w:
            arm = ArmModel(w.urdf)
            out = []
            for k in range(70):
                r = w.read_arm()
                w.command_torques(arm.state(r.q, r.qd).nle.copy())
                if k >= 20:
                    w.apply_tcp_force_local(np.array([0.0, 0.0, 10.0]))
                w.step()
                if k == 19:
                    out.append(w.read_arm().ft_raw)
            out.append(w.read_arm().ft_raw)
            readings.append(out)
            p, _ = w.tcp_pose_base()
            np.testing.assert_allclose(p, arm.fk(w.read_arm().q)[0], atol=1e-9)  # the engine's FK is pinocchio's
            poses.append(p)
    (pb_rest, pb_push), (mj_rest, mj_push) = readings
    assert abs(pb_rest[0]) > 10  # the distal weight along the flange's x at this pose
    np.testing.assert_allclose(mj_rest[:3], pb_rest[:3], atol=0.01)
    np.testing.assert_allclose(mj_push[:3], pb_push[:3], atol=0.05 + 0.01 * np.abs(pb_push[:3]).max())
    np.testing.assert_allclose(mj_push[3:], pb_push[3:], atol=0.005)
    np.testing.assert_allclose(poses[1], poses[0], atol=5e-4)  # 0.1 s of the same push moves both alike


@pytest.fixture(scope="module")
def hold_pair(tmp_path_factory):
    from typer.testing import CliRunner

    base = tmp_path_factory.mktemp("engines")
    r = CliRunner()
    for engine in ("pybullet", "mujoco"):
        res = r.invoke(app, ["simulate", HOLD, "--trials", "2", "--out", str(base / engine), *FAST,
                             "--set", f"sim.engine={engine}"])
        assert res.exit_code == 0, res.output
    return base


def test_hold_step_in_mujoco_matches_the_closed_form_and_pybullet(hold_pair):
    mj = pd.read_csv(hold_pair / "mujoco" / "metrics.csv")
    pb = pd.read_csv(hold_pair / "pybullet" / "metrics.csv")
    assert (mj.outcome == "ok").all()
    assert mj.model_rmse_pct_of_peak.max() < 1.0  # issue 25: within 1 % RMSE of peak from the closed form
    assert abs(mj.max_deviation_cm.mean() / pb.max_deviation_cm.mean() - 1) < 0.03  # within 3 % of PyBullet's
    m = json.loads((hold_pair / "mujoco" / "manifest.json").read_text())
    assert m["engine"] == "mujoco" and m["versions"]["mujoco"] == mujoco.__version__


def test_a_mujoco_run_is_the_same_serially_in_a_pool_and_twice(hold_pair, runner, tmp_path):
    res = runner.invoke(app, ["simulate", HOLD, "--trials", "2", "--workers", "2", "--out", str(tmp_path / "pool"),
                              *FAST, "--set", "sim.engine=mujoco"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "pool" / "metrics.csv").read_bytes() == (hold_pair / "mujoco" / "metrics.csv").read_bytes()


def test_a_report_puts_the_engines_side_by_side(hold_pair, runner, tmp_path):
    md = report_markdown(runner, [hold_pair / "pybullet", hold_pair / "mujoco"], tmp_path / "rep")
    assert "## Table II by engine: smoke_hold_step" in md
    assert f"mujoco {mujoco.__version__} (n=2)" in md and "pybullet 3." in md
    assert "smoke_hold_step (sim.engine=mujoco)" in md and "smoke_hold_step (sim.engine=pybullet)" in md


def test_what_the_mujoco_world_does_not_have_is_refused_at_validation(runner):
    res = runner.invoke(app, ["validate", HOLD, "--set", "sim.engine=mujoco", "--set", "sim.gui=true"])
    assert res.exit_code == 2 and "sim.gui: sim.engine: mujoco has no viewer here (run without sim.gui)" in res.output


def test_the_ideal_velocity_servo_in_mujoco_matches_the_closed_form_and_pybullet(runner, tmp_path):
    """controller.mode: ideal (a velocity servo reaching q̇* each step within the torque limits)."""
    rows = {}
    for engine in ("pybullet", "mujoco"):
        res = runner.invoke(app, ["simulate", HOLD, "--out", str(tmp_path / engine), *FAST, "--set",
                                  f"sim.engine={engine}", "--set", "controller.mode=ideal"])
        assert res.exit_code == 0, res.output
        rows[engine] = pd.read_csv(tmp_path / engine / "metrics.csv").iloc[0]
    mj, pb = rows["mujoco"], rows["pybullet"]
    assert mj.outcome == "ok" and mj.model_rmse_pct_of_peak < 1.0
    assert mj.max_deviation_cm == pytest.approx(pb.max_deviation_cm, rel=0.01)
    assert mj.force_tracking_rmse_N == pytest.approx(pb.force_tracking_rmse_N, rel=0.05)


def test_a_mujoco_run_is_the_same_on_ray_and_after_a_killed_run_is_resumed(hold_pair, runner, tmp_path):
    """Issue 25 item 3: the executors and resume give MuJoCo runs the same bytes as a serial run."""
    import shutil

    ref = (hold_pair / "mujoco" / "metrics.csv").read_bytes()
    cut = tmp_path / "cut"  # a run killed after trial 0: complete false, trial 1 and the tables absent
    shutil.copytree(hold_pair / "mujoco", cut)
    m = json.loads((cut / "manifest.json").read_text())
    m["complete"] = False
    (cut / "manifest.json").write_text(json.dumps(m))
    shutil.rmtree(cut / "trials" / "0001")
    (cut / "metrics.csv").unlink()
    res = runner.invoke(app, ["simulate", "--resume", str(cut), "--quiet"])
    assert res.exit_code == 0, res.output
    assert (cut / "metrics.csv").read_bytes() == ref
    pytest.importorskip("ray")
    res = runner.invoke(app, ["simulate", HOLD, "--trials", "2", "--executor", "ray", "--out", str(tmp_path / "ray"),
                              *FAST, "--set", "sim.engine=mujoco"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "ray" / "metrics.csv").read_bytes() == ref
