"""sdlrun export: simulated runs as ROS 2 MCAP, read back with the mcap reader and by sdlrun import
(the round trip), and evaluate-vision --recorded on an exported bag."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from mcap.reader import make_reader

from sdlrun.api import evaluate_vision, export_mcap, import_recordings, report, simulate
from sdlrun.cli import app

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def hold_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("hold") / "run"
    simulate(config=ROOT / "configs/smoke/hold_step.yaml", overrides=["effort.enabled=false", "output.plots=none"],
             out=out)
    return out


@pytest.fixture(scope="module")
def grasp_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("grasp") / "run"
    simulate(config=ROOT / "configs/smoke/grasp.yaml", overrides=["output.camera_frames=true", "output.plots=none"],
             out=out)
    return out


def _channels(path: Path) -> dict[str, str]:
    with path.open("rb") as f:
        s = make_reader(f).get_summary()
    return {c.topic: s.schemas[c.schema_id].name for c in s.channels.values()}


def test_a_hold_run_round_trips_through_mcap(hold_run, tmp_path):
    """Exported, then imported back with the exported TCP frame: the same outcome, the same peak
    deviation within 1 % (the acceptance), and the controller-side gains alike: the exported wrench is
    the force the controller used, so the import's fits see what the run's controller-side fit saw."""
    mcap = tmp_path / "hold.mcap"
    res = export_mcap(run_dir=hold_run, mcap=mcap)
    assert res.counts["/tf"] == res.counts["/force_torque_sensor_broadcaster/wrench"] > 1000
    back = import_recordings(recordings=[mcap], config=hold_run / "config.resolved.yaml", tf="base:tcp",
                             out=tmp_path / "back")
    a, b = pd.read_csv(hold_run / "metrics.csv").iloc[0], back.metrics.iloc[0]
    assert a.outcome == b.outcome == "ok"
    assert b.max_deviation_cm == pytest.approx(a.max_deviation_cm, rel=0.01)
    for k in ("controller_M_kg", "controller_B_Ns_m", "controller_K_N_m"):
        assert b[k] == pytest.approx(a[k], rel=0.02), k


def test_the_wrench_is_in_tool0_and_tf_carries_the_tcp(hold_run, tmp_path):
    """Read back raw: rotating the wrench by /tf's base → tool0 gives the logged force; base → tool0 →
    tcp gives the logged TCP position."""
    from rosbags.highlevel import AnyReader

    from sdlrun.recordings.tf_tree import quat_wxyz_to_matrices

    mcap = tmp_path / "h.mcap"
    export_mcap(run_dir=hold_run, mcap=mcap)
    log = pd.read_csv(hold_run / "trials/0000/timeseries.csv")
    k = 600  # mid-push
    with AnyReader([mcap]) as r:
        msgs = {}
        for c, _, raw in r.messages(connections=[c for c in r.connections if c.topic in (
                "/tf", "/tf_static", "/force_torque_sensor_broadcaster/wrench")]):
            msgs.setdefault(c.topic, []).append(r.deserialize(raw, c.msgtype))
    tf = msgs["/tf"][k].transforms[0]
    q = tf.transform.rotation
    R = quat_wxyz_to_matrices(np.array([[q.w, q.x, q.y, q.z]]))[0]
    p = np.array([tf.transform.translation.x, tf.transform.translation.y, tf.transform.translation.z])
    f = msgs["/force_torque_sensor_broadcaster/wrench"][k].wrench.force
    np.testing.assert_allclose(R @ [f.x, f.y, f.z], log.loc[k, ["fmeas_x_N", "fmeas_y_N", "fmeas_z_N"]], atol=1e-9)
    tcp = msgs["/tf_static"][0].transforms[0]
    assert (tf.header.frame_id, tf.child_frame_id, tcp.child_frame_id) == ("base", "tool0", "tcp")
    off = np.array([tcp.transform.translation.x, tcp.transform.translation.y, tcp.transform.translation.z])
    np.testing.assert_allclose(p + R @ off, log.loc[k, ["x_m", "y_m", "z_m"]], atol=1e-9)


def test_an_exported_grasp_has_the_channels_foxglove_needs(grasp_run, tmp_path):
    mcap = tmp_path / "grasp.mcap"
    res = export_mcap(run_dir=grasp_run, mcap=mcap)
    ch = _channels(mcap)
    assert ch["/tf"] == "tf2_msgs/msg/TFMessage" and ch["/tf_static"] == "tf2_msgs/msg/TFMessage"
    assert ch["/joint_states"] == "sensor_msgs/msg/JointState"
    assert ch["/force_torque_sensor_broadcaster/wrench"] == "geometry_msgs/msg/WrenchStamped"
    assert ch["/camera/color/image_raw"] == ch["/camera/aligned_depth_to_color/image_raw"] == "sensor_msgs/msg/Image"
    assert ch["/camera/color/camera_info"] == "sensor_msgs/msg/CameraInfo"
    assert ch["/sdlrun/scene"] == "visualization_msgs/msg/MarkerArray"
    assert res.note == "" and res.counts["/camera/color/image_raw"] >= 1
    assert not list(tmp_path.glob(".sdlrun-export-*"))  # the writer's scratch is gone


def test_the_exported_camera_frames_evaluate_like_the_trial(grasp_run, tmp_path):
    """evaluate-vision --recorded on the trial's camera/ directory gives the trial's own pose error
    (the frame is the one the detector saw); on the exported bag the cover is detected again (no
    truth in a bag: detection only)."""
    trial = pd.read_csv(grasp_run / "metrics.csv").iloc[0]
    cfg = grasp_run / "config.resolved.yaml"
    from_dir = evaluate_vision(config=cfg, recorded=grasp_run / "trials/0000/camera", out=tmp_path / "dir")
    assert from_dir.frames.pos_error_cm.iloc[-1] == pytest.approx(trial.pose_error_cm, abs=1e-6)
    mcap = tmp_path / "g.mcap"
    export_mcap(run_dir=grasp_run, mcap=mcap)
    from_bag = evaluate_vision(config=cfg, recorded=mcap, out=tmp_path / "bag")
    assert bool(from_bag.frames.detected.iloc[-1]) and len(from_bag.frames) == trial.looks
    manifest = json.loads((tmp_path / "bag" / "manifest.json").read_text())
    assert manifest["recorded_bag"]["topics"]["color"] == "/camera/color/image_raw"


def test_a_grasp_without_frames_exports_without_images_and_says_so(tmp_path):
    out = tmp_path / "g"
    simulate(config=ROOT / "configs/smoke/grasp.yaml", overrides=["output.plots=none", "forces.0.start_s=0.1",
             "forces.0.duration_s=0.5",
                                                 "sim.max_duration_s=2.0"], out=out)  # cut short: any trial exports
    res = export_mcap(run_dir=out, mcap=tmp_path / "g.mcap")
    assert "/camera/color/image_raw" not in _channels(tmp_path / "g.mcap")
    assert res.note == "no camera images: the run kept no frames (output.camera_frames: true keeps them)"


def test_report_puts_a_recording_beside_the_simulation(hold_run, tmp_path):
    mcap = tmp_path / "hold.mcap"
    export_mcap(run_dir=hold_run, mcap=mcap)
    back = import_recordings(recordings=[mcap], config=hold_run / "config.resolved.yaml", tf="base:tcp",
                             out=tmp_path / "rec")
    rep = report(run_dirs=[hold_run, back.run_dir], out=tmp_path / "report")
    md = (rep.out / "report.md").read_text()
    assert "## Table II: compliant interaction (smoke_hold_step)" in md
    assert "## Table II: compliant interaction (smoke_hold_step (recorded: hold.mcap))" in md
    assert "import (recorded: hold.mcap)" in md
    assert "## Table II, simulation beside the robot: smoke_hold_step" in md


def test_export_refuses_bad_targets_in_one_line(hold_run, tmp_path, runner):
    cases = {
        "no suffix": (["--mcap", str(tmp_path / "x.bag")], "the file name must end in .mcap"),
        "into the run": (["--mcap", str(hold_run / "x.mcap")], "inside the run directory"),
        "no trial": (["--mcap", str(tmp_path / "x.mcap"), "--trial", "3"], "--trial 3: the run has trials 0..0"),
        "missing dir": (["--mcap", str(tmp_path / "nowhere" / "x.mcap")], "its directory does not exist"),
    }
    for case, (args, expected) in cases.items():
        r = runner.invoke(app, ["export", str(hold_run), *args])
        assert r.exit_code == 2 and expected in r.output and len(r.output.strip().splitlines()) == 1, (case, r.output)
    r = runner.invoke(app, ["export", str(tmp_path), "--mcap", str(tmp_path / "y.mcap")])
    assert r.exit_code == 2 and "manifest.json" in r.output
    assert not (tmp_path / "x.mcap").exists() and not (tmp_path / "y.mcap").exists()


def test_evaluate_vision_refuses_a_bag_without_the_camera_topics(hold_run, tmp_path, runner):
    mcap = tmp_path / "hold.mcap"
    export_mcap(run_dir=hold_run, mcap=mcap)
    r = runner.invoke(app, ["evaluate-vision", str(ROOT / "configs/smoke/vision.yaml"), "--recorded", str(mcap),
                            "--out", str(tmp_path / "ev")])
    assert r.exit_code == 2
    lines = r.output.strip().splitlines()
    assert len(lines) == 3 and "no topic /camera/color/image_raw" in lines[0]
    assert not (tmp_path / "ev").exists()
