"""sdlrun import: recordings of the closed-form target model with known truth, in every format and
convention, scored by the code that scores a simulated hold; and bad recordings refused in one line."""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from sdlrun.cli import app
from sdlrun.recordings.bag import Topics
from sdlrun.recordings.importer import ImportOptions, import_recordings
from sdlrun.recordings.streams import RecordingError, Series, check_stamps
from sdlrun.recordings.to_log import push_estimate
from tests.ros_recordings import GAINS, closed_form_push, write_push_bag, write_rtde_csv

CONFIG = Path(__file__).resolve().parent.parent / "configs" / "hold_step.yaml"
TOPICS = Topics(wrench="/ft/wrench", joint_states="/arm/joint_states", joint_states_required=True)


@pytest.fixture(scope="module")
def truth():
    return closed_form_push()


def _metrics(run_dir: Path) -> pd.Series:
    return pd.read_csv(Path(run_dir) / "metrics.csv").iloc[0]


def test_a_noisy_bag_with_rotated_frames_gives_the_truth(tmp_path, truth):
    """The push in a turned sensor frame (tool0 → ft_sensor static, base → tool0 in /tf), 0.3 N of
    force noise, 50 µm of position noise, non-default topics: M, B, K within 5 %, the peak
    deviation within 2 %."""
    bag = write_push_bag(tmp_path / "push.mcap", truth)
    import_recordings(CONFIG, [], [bag], ImportOptions(TOPICS), tmp_path / "run")
    m = _metrics(tmp_path / "run")
    assert m.outcome == "ok"
    for name, true in zip(("apparent_M_kg", "apparent_B_Ns_m", "apparent_K_N_m"), GAINS, strict=True):
        assert m[name] == pytest.approx(true, rel=0.05), name
    assert m.max_deviation_cm == pytest.approx(truth.peak_cm, rel=0.02)
    # the closed-form's own times (NOTES: 12 N for 2 s, back within 5 % in 1.26 s, 2 % in 1.59 s), noise and all
    assert m.recovery_time_s == pytest.approx(1.26, abs=0.1)
    assert m.settling_time_s == pytest.approx(1.59, abs=0.15)
    log = pd.read_csv(tmp_path / "run" / "trials" / "0000" / "timeseries.csv")
    assert np.isfinite(log["q1_rad"]).mean() > 0.99  # the joints, reordered by name, interpolated
    assert log["q1_rad"].iloc[100] == pytest.approx(0.0 + 0.01 * log["t_s"].iloc[100], abs=1e-3)
    assert log["xcmd_x_m"].isna().all() and log["dxadm_x_m"].isna().all()  # not in the recording


def test_a_reaction_sensor_is_flipped_by_the_flag(tmp_path, truth):
    bag = write_push_bag(tmp_path / "reaction.mcap", truth, reaction=True)
    import_recordings(CONFIG, [], [bag], ImportOptions(TOPICS, reaction=True), tmp_path / "flipped")
    import_recordings(CONFIG, [], [bag], ImportOptions(TOPICS), tmp_path / "as_is")
    assert _metrics(tmp_path / "flipped").apparent_K_N_m == pytest.approx(GAINS[2], rel=0.05)
    as_is = _metrics(tmp_path / "as_is")  # the force opposes the motion: a negative stiffness, not published
    assert math.isnan(as_is.apparent_K_N_m) and math.isnan(as_is.apparent_M_kg)
    assert any(n.startswith("apparent_K_N_m: non-physical fit: K̂ = -") for n in as_is.undefined_metrics.split("; "))


def test_a_ur_rtde_csv_gives_the_truth(tmp_path, truth):
    csv = write_rtde_csv(tmp_path / "robot_data.csv", truth)
    import_recordings(CONFIG, [], [csv], ImportOptions(), tmp_path / "run")
    m = _metrics(tmp_path / "run")
    for name, true in zip(("apparent_M_kg", "apparent_B_Ns_m", "apparent_K_N_m"), GAINS, strict=True):
        assert m[name] == pytest.approx(true, rel=0.05), name
    assert m.max_deviation_cm == pytest.approx(truth.peak_cm, rel=0.02)


def test_recordings_are_trials_and_the_manifest_records_their_provenance(tmp_path, truth):
    import json

    bag = write_push_bag(tmp_path / "a.mcap", truth)
    csv = write_rtde_csv(tmp_path / "b.csv", truth, seed=1)
    import_recordings(CONFIG, [], [bag, csv], ImportOptions(TOPICS), tmp_path / "run")
    man = json.loads((tmp_path / "run" / "manifest.json").read_text())
    files = man["recording"]["files"]
    assert [Path(f["file"]).name for f in files] == ["a.mcap", "b.csv"]
    assert [f["format"] for f in files] == ["ros bag", "ur_rtde csv"]
    assert len(files[0]["sha256"]) == 64 and man["recording"]["topics"]["wrench"] == "/ft/wrench"
    assert man["trials"] == 2 and man["complete"] is True
    assert list(pd.read_csv(tmp_path / "run" / "metrics.csv").trial) == [0, 1]


def test_the_push_estimate_is_zero_phase():
    """A symmetric pulse low-passed forward and backward keeps its centre and its area."""
    dt = 0.002
    t = np.arange(0, 4, dt)
    F = np.zeros((t.size, 3))
    F[(t > 1.0) & (t < 2.0), 1] = 10.0
    est = push_estimate(F, dt, 10.0)
    centre = np.sum(t * est[:, 1]) / np.sum(est[:, 1])
    assert centre == pytest.approx(1.5, abs=dt)
    assert np.sum(est[:, 1]) == pytest.approx(np.sum(F[:, 1]), rel=1e-6)  # DC gain 1


def test_stamp_checks_name_the_topic_and_the_place():
    t = np.r_[np.arange(0, 1, 0.002), np.arange(1.5, 2, 0.002)]
    s = Series("/ft/wrench", t, np.zeros((t.size, 3)))
    assert check_stamps(s, "x.mcap") == ["x.mcap: /ft/wrench: a gap of 0.502 s at t = 0.998 s (more than 5 periods "
                                         "of 2 ms)"]
    t2 = np.array([0.0, 0.002, 0.001, 0.003])
    assert check_stamps(Series("/w", t2, np.zeros((4, 3))), "x.mcap") == [
        "x.mcap: /w: stamps go backwards at message 2 (t = 0.001000 s after 0.002000 s)"]


# --- bad recordings: one line, exit 2, nothing written ------------------------------------------

def _bad_cases(tmp_path: Path, truth) -> dict[str, tuple[list[str], str]]:
    good = write_push_bag(tmp_path / "good.mcap", truth)
    data = good.read_bytes()
    (tmp_path / "truncated.mcap").write_bytes(data[: len(data) // 2])
    write_push_bag(tmp_path / "no_tf_path.mcap", truth, tf_parent="odom")
    write_push_bag(tmp_path / "gap.mcap", truth, drop=slice(1000, 1200))
    write_push_bag(tmp_path / "two_trees.mcap", truth, sensor_parent="flange")
    write_rtde_csv(tmp_path / "short.csv", truth, columns=("timestamp", "actual_TCP_pose_0", "actual_TCP_pose_1",
                                                           "actual_TCP_pose_2"))
    from sdlrun.recordings.bag_writer import McapWriter

    with McapWriter(tmp_path / "wrong_type.mcap") as w:
        w.write("/ft/wrench", w.vector(1, "tool0", [0, 0, 0]), 1)
    (tmp_path / "notes.txt").write_text("hello")
    (tmp_path / "plain_dir").mkdir()
    os.mkfifo(tmp_path / "fifo.mcap")
    wrench = ["--wrench-topic", "/ft/wrench"]
    return {
        "truncated": (["truncated.mcap", *wrench], "truncated.mcap: not a readable bag, or truncated (AnyReaderError: "
                                                   "File end magic is invalid.)"),
        "missing topic": (["good.mcap"], "good.mcap: no topic /force_torque_sensor_broadcaster/wrench (topics in "
                                         "the recording: /arm/joint_states, /ft/wrench, /tf, /tf_static)"),
        "wrong type": (["wrong_type.mcap", *wrench], "wrong_type.mcap: /ft/wrench is "
                                                     "geometry_msgs/msg/Vector3Stamped, expected "
                                                     "geometry_msgs/msg/WrenchStamped"),
        "no tf path": (["no_tf_path.mcap", *wrench], "no_tf_path.mcap: /tf: no frame 'base' (frames in the "
                                                     "recording: ft_sensor, odom, tool0)"),
        "frames without a tf path": (["two_trees.mcap", *wrench], "two_trees.mcap: /ft/wrench: frame 'ft_sensor': no "
                                     "transform path between 'base' and 'ft_sensor' (their trees have roots 'base' "
                                     "and 'flange')"),
        "gap": (["gap.mcap", *wrench], "gap.mcap: /ft/wrench: a gap of 0.402 s at t = 1.998 s"),
        "missing columns": (["short.csv"], "short.csv: line 1: missing column(s) actual_TCP_force_0, "
                                           "actual_TCP_force_1, actual_TCP_force_2"),
        "unknown type": (["notes.txt"], "notes.txt: unknown recording type '.txt'"),
        "directory": (["plain_dir"], "plain_dir: a directory without metadata.yaml (not a ROS 2 bag)"),
        "fifo": (["fifo.mcap"], "fifo.mcap: not a regular file (a FIFO, device or socket is never read)"),
        "missing file": (["nowhere.mcap"], "nowhere.mcap: no such file or directory"),
        "named joints topic absent": (["good.mcap", *wrench, "--joint-states-topic", "/js"],
                                      "good.mcap: no topic /js"),
        "bad --tf": (["good.mcap", *wrench, "--tf", "base"], "--tf 'base': expected PARENT:CHILD, e.g. base:tool0"),
    }


def test_bad_recordings_give_one_line_and_exit_2(tmp_path, truth, runner, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for case, (args, expected) in _bad_cases(tmp_path, truth).items():
        out = tmp_path / f"out_{case.replace(' ', '_')}"
        r = runner.invoke(app, ["import", *args, "--config", str(CONFIG), "--out", str(out)])
        lines = r.output.strip().splitlines()
        assert r.exit_code == 2, (case, r.output)
        assert len(lines) == 1 and expected in lines[0], (case, r.output)
        assert not out.exists(), case  # nothing written


def test_a_grasp_config_is_refused(tmp_path, truth, runner):
    bag = write_push_bag(tmp_path / "p.mcap", truth)
    r = runner.invoke(app, ["import", str(bag), "--config", str(CONFIG.parent / "paper_sim.yaml"),
                            "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and "task: grasp: import scores a hold under pushes" in r.output
    assert not (tmp_path / "o").exists()


def test_recording_error_is_input_problems():
    from sdlrun.errors import InputProblems

    assert issubclass(RecordingError, InputProblems)


@pytest.mark.parametrize("kind, name", [("db3", "push_db3"), ("ros1", "push.bag")])
def test_sqlite_and_ros1_bags_read_alike(tmp_path, truth, kind, name):
    """A ROS 2 SQLite 3 bag directory and a ROS 1 bag of the same push give the same figures."""
    from tests.ros_recordings import write_push_bag_other

    bag = write_push_bag_other(tmp_path / name, truth, kind)
    import_recordings(CONFIG, [], [bag], ImportOptions(Topics(wrench="/ft/wrench")), tmp_path / "run")
    m = _metrics(tmp_path / "run")
    assert m.max_deviation_cm == pytest.approx(truth.peak_cm, rel=1e-3)
    assert m.apparent_K_N_m == pytest.approx(GAINS[2], rel=0.01)


def test_a_biased_sensor_is_tared_and_a_push_inside_the_tare_window_is_refused(tmp_path, runner):
    """The shipped sample (0.3 N of bias, 0.2 N of noise, 125 Hz): tared, the gains and times of the
    closed form; untared, the bias keeps the push "on" to the end and recovery collapses to 0."""
    sample = Path(__file__).resolve().parent.parent / "data/sample_recordings/ur_rtde_push.csv"
    import_recordings(CONFIG, [], [sample], ImportOptions(), tmp_path / "tared")
    import_recordings(CONFIG, [], [sample], ImportOptions(tare_s=0.0), tmp_path / "raw")
    m, raw = _metrics(tmp_path / "tared"), _metrics(tmp_path / "raw")
    for name, true in zip(("apparent_M_kg", "apparent_B_Ns_m", "apparent_K_N_m"), GAINS, strict=True):
        assert m[name] == pytest.approx(true, rel=0.05), name
    assert m.recovery_time_s == pytest.approx(1.26, abs=0.1) and raw.recovery_time_s < 0.1
    late = write_rtde_csv(tmp_path / "early.csv", closed_form_push(start_s=0.1))
    r = runner.invoke(app, ["import", str(late), "--config", str(CONFIG), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and re.search(
        r"early\.csv: actual_TCP_force_\*: the force varies by 1[12]\.\d\d N \(peak to peak\) within the tare window "
        r"\(the first 0\.25 s, whose mean is taken as zero\): a push there\? give --tare-s 0 or a shorter one\n$",
        r.output)
    r = runner.invoke(app, ["import", str(late), "--config", str(CONFIG), "--out", str(tmp_path / "o"),
                            "--tare-s", "0.05"])
    assert r.exit_code == 0, r.output


def test_a_pose_topic_and_a_reference_topic_replace_tf_and_the_rest_pose(tmp_path, truth):
    """The tool pose as PoseStamped in the base frame (no /tf at all) and a moving nominal x_d(t)
    (1 cm/s along x) as PointStamped, the tool at x_d(t) + Δx(t): with the reference topic the
    deviation is Δx and the gains come out; from the rest pose, the reference's drift is taken for
    deviation."""
    from sdlrun.recordings.bag_writer import McapWriter

    x_d = truth.x_m[0] + np.outer(truth.t_s, [0.01, 0.0, 0.0])
    x = x_d + truth.dev_m
    with McapWriter(tmp_path / "pose.mcap") as w:
        for k in range(truth.t_s.size):
            ns = 10**18 + int(round(truth.t_s[k] * 1e9))
            w.write("/wrench", w.wrench(ns, "base", truth.F_base_N[k]), ns)
            w.write("/tool_pose", w.pose(ns, "base", x[k]), ns)
            w.write("/reference", w.point(ns, "base", x_d[k]), ns)
    with_ref = Topics(wrench="/wrench", pose="/tool_pose", reference="/reference")
    import_recordings(CONFIG, [], [tmp_path / "pose.mcap"], ImportOptions(with_ref), tmp_path / "ref")
    import_recordings(CONFIG, [], [tmp_path / "pose.mcap"], ImportOptions(Topics(wrench="/wrench", pose="/tool_pose")),
                      tmp_path / "rest")
    log = pd.read_csv(tmp_path / "ref/trials/0000/timeseries.csv")
    np.testing.assert_allclose(log[["xd_x_m", "xd_y_m", "xd_z_m"]], np.interp(
        log.t_s, truth.t_s - truth.t_s[0], x_d[:, 0])[:, None] * [1, 0, 0] + [0, *x_d[0, 1:]], atol=1e-9)
    m, rest = _metrics(tmp_path / "ref"), _metrics(tmp_path / "rest")
    assert m.max_deviation_cm == pytest.approx(truth.peak_cm, rel=1e-3)
    assert m.apparent_K_N_m == pytest.approx(GAINS[2], rel=0.01)
    assert rest.final_deviation_cm > 5  # the drift of x_d (8 cm over the recording) taken for deviation
