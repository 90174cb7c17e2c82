"""``sdlrun export RUN_DIR --mcap FILE``: one trial of a simulated run as a ROS 2 MCAP, so that Foxglove
(or ``ros2 bag play`` into rviz2, or PlotJuggler) shows it as it happened.

Stamps are the run's start (``started_utc`` of its manifest) plus the log's execution clock t_s.
Topics (docs/ros2.md):

* ``/tf``: base → tool0 at every control period (pinocchio FK of the logged joints; its
  translation carries the logged TCP x through the static tool0 → tcp);
  ``/tf_static``: tool0 → tcp, tool0 → camera_color_optical_frame (eye-in-hand), base → book_true;
* ``/joint_states`` (``sensor_msgs/msg/JointState``: q, q̇, commanded τ);
* ``/force_torque_sensor_broadcaster/wrench`` (``WrenchStamped`` in tool0): the force the controller
  saw (the F/T estimate, eq10's F_ext as measured; torques 0: not logged), the ur_robot_driver's topic;
* ``/sdlrun/applied_wrench`` (base): the push applied in simulation (the ground truth);
* ``/sdlrun/admittance`` (``Vector3Stamped``, base): Δx_adm; ``/sdlrun/reference`` and
  ``/sdlrun/command`` (``PointStamped``, base): x_d and x_cmd = x_d + Δx_adm; ``/sdlrun/phase`` (``UInt8``);
* grasp runs: ``/sdlrun/scene`` (``MarkerArray``: the true boxes), and with ``output.camera_frames``
  each look's ``/camera/color/image_raw`` (rgb8), ``/camera/aligned_depth_to_color/image_raw``
  (16UC1, mm) and ``/camera/color/camera_info``.

``sdlrun import FILE --tf base:tcp`` reads such a file back (the round trip of the tests).
"""

from __future__ import annotations

import datetime as _dt
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sdlrun.core.geometry.planar_pose import quaternion_wxyz
from sdlrun.recordings.streams import RecordingError

__all__ = ["ExportResult", "export_mcap"]

TOPIC_WRENCH = "/force_torque_sensor_broadcaster/wrench"
CAMERA_FRAME = "camera_color_optical_frame"


@dataclass(frozen=True)
class ExportResult:
    path: Path
    trial: int
    counts: dict[str, int]
    note: str  #: what was left out and why ('' when nothing)


def _inputs(run_dir: Path, trial: int):
    from sdlrun.control.log import LogFormatError
    from sdlrun.experiment.loader import ConfigError, load_experiment
    from sdlrun.rundir.checks import read_manifest_checked
    from sdlrun.rundir.timeseries import find_log, read_log
    from sdlrun.rundir.trials import trial_dir

    problems: list[str] = []
    manifest = read_manifest_checked(run_dir, problems)
    if manifest is None:
        raise RecordingError(problems)
    if "recording" in manifest:
        raise RecordingError([f"{run_dir}: an imported recording (export writes simulated runs; the recording "
                              "itself is the file to open)"])
    try:
        exp = load_experiment(run_dir / "config.resolved.yaml")
    except ConfigError as e:
        raise RecordingError(e.problems) from None
    n = manifest.get("trials")
    if isinstance(n, int) and not 0 <= trial < n:
        raise RecordingError([f"--trial {trial}: the run has trials 0..{n - 1}"])
    tdir = trial_dir(run_dir, trial)
    f = find_log(tdir) if tdir.is_dir() and not tdir.is_symlink() else None
    if f is None:
        raise RecordingError([f"{tdir}: no timeseries.csv (trial {trial} not run, or not a simulate run)"])
    try:
        log = read_log(f)
    except (LogFormatError, ValueError, OSError) as e:
        raise RecordingError([f"{f}: not a readable control log ({str(e)[:120]})"]) from None
    try:
        start = _dt.datetime.fromisoformat(str(manifest.get("started_utc")))
    except ValueError:
        start = _dt.datetime(2000, 1, 1, tzinfo=_dt.UTC)
    return exp, log, tdir, int(start.timestamp()) * 1_000_000_000


def _camera(tdir: Path):
    """Each look's (execution clock t_s, :class:`~sdlrun.vision.recorded.RecordedFrame`) from
    trials/NNNN/camera, [] without one."""
    from sdlrun.vision.recorded import RecordedInputError, read_recorded

    root = tdir / "camera"
    if not (root / "stamps.csv").is_file():
        return []
    try:
        frames = read_recorded(root)
        stamps = np.loadtxt(root / "stamps.csv", delimiter=",", skiprows=1, ndmin=2)
    except (RecordedInputError, ValueError, OSError) as e:
        raise RecordingError([f"{root}: unreadable camera frames ({str(e)[:160]})"]) from None
    t_of = {int(r[0]): float(r[1]) for r in stamps}
    return [(t_of.get(f.frame, 0.0), f) for f in frames]


def export_mcap(run_dir: Path, out: Path, trial: int = 0) -> ExportResult:
    """Write trial ``trial`` of ``run_dir`` as a ROS 2 MCAP at ``out`` (module docstring)."""
    from sdlrun.experiment.settings.sim import gripper_spec
    from sdlrun.recordings.bag import require_rosbags
    from sdlrun.recordings.bag_writer import McapWriter
    from sdlrun.robot.description import build_robot_urdf
    from sdlrun.robot.model import ArmModel
    from sdlrun.robot.ur5e import ARM_JOINTS, TCP_LINK, TOOL0_LINK
    from sdlrun.tasks.grasp.setup import T_tool0_cam
    from sdlrun.tasks.registry import task_spec

    require_rosbags()
    run_dir, out = Path(run_dir), Path(out)
    exp, log, tdir, t0 = _inputs(run_dir, trial)  # the run first: a file that is not one is named before the target
    if out.suffix != ".mcap":
        raise RecordingError([f"--mcap {out}: the file name must end in .mcap"])
    if out.is_dir() or not out.parent.is_dir():
        raise RecordingError([f"--mcap {out}: {'a directory' if out.is_dir() else 'its directory does not exist'}"])
    if out.resolve().is_relative_to(run_dir.resolve()):
        raise RecordingError([f"--mcap {out}: inside the run directory (export never writes into a run)"])
    if not np.all(np.isfinite(log.q)):
        raise RecordingError([f"{tdir}: the log has no joint positions in some rows (cannot compute /tf)"])
    arm = ArmModel(build_robot_urdf(gripper_spec(exp)))
    T_tool0_tcp = arm.T_tool0_frame(TCP_LINK)
    cams = _camera(tdir)
    grasps = task_spec(exp.task).grasps
    note = "" if cams or not grasps else \
        "no camera images: the run kept no frames (output.camera_frames: true keeps them)"
    stamps = t0 + np.round(log.t_s * 1e9).astype(np.int64)
    with McapWriter(out) as w:
        static = [(TOOL0_LINK, TCP_LINK, T_tool0_tcp[:3, 3], quaternion_wxyz(T_tool0_tcp[:3, :3]))]
        if grasps:
            Tc = T_tool0_cam(exp)
            static.append((TOOL0_LINK, CAMERA_FRAME, Tc[:3, 3], quaternion_wxyz(Tc[:3, :3])))
        _scene(w, tdir, int(stamps[0]) if stamps.size else t0, static)
        w.write("/tf_static", w.tf(t0, static), t0)
        for k in range(len(log)):
            ns = int(stamps[k])
            p, R = arm.fk(log.q[k], TOOL0_LINK)
            w.write("/tf", w.tf(ns, [("base", TOOL0_LINK, p, quaternion_wxyz(R))]), ns)
            w.write("/joint_states", w.joint_state(ns, ARM_JOINTS, log.q[k], log.qd[k], log.tau[k]), ns)
            w.write(TOPIC_WRENCH, w.wrench(ns, TOOL0_LINK, R.T @ log.f_meas[k]), ns)
            w.write("/sdlrun/applied_wrench", w.wrench(ns, "base", log.f_ext[k]), ns)
            w.write("/sdlrun/admittance", w.vector(ns, "base", log.dx_adm[k]), ns)
            w.write("/sdlrun/reference", w.point(ns, "base", log.x_d[k]), ns)
            w.write("/sdlrun/command", w.point(ns, "base", log.x_cmd[k]), ns)
            w.write("/sdlrun/phase", w.uint8(int(log.phase[k])), ns)
        for t_s, f in cams:
            ns = t0 + int(round(t_s * 1e9))
            h, wd = f.rgb.shape[:2]
            depth_mm = np.where(np.isfinite(f.depth_m), np.round(f.depth_m * 1000.0), 0).clip(0, 65535)
            w.write("/camera/color/image_raw", w.image(ns, CAMERA_FRAME, f.rgb[..., :3].astype(np.uint8), "rgb8"), ns)
            w.write("/camera/aligned_depth_to_color/image_raw",
                    w.image(ns, CAMERA_FRAME, depth_mm.astype(np.uint16), "16UC1"), ns)
            w.write("/camera/color/camera_info", w.camera_info(ns, CAMERA_FRAME, f.K, wd, h), ns)
    return ExportResult(out, trial, dict(w.counts), note)


def _scene(w, tdir: Path, ns: int, static: list) -> None:
    """The true boxes of scene.json as markers (and the book's true pose as a static frame)."""
    from sdlrun.rundir.safe_files import loads_bounded

    f = tdir / "scene.json"
    if not f.is_file():
        return
    try:
        boxes = loads_bounded(f.read_text(encoding="utf-8"))["boxes"]
        parsed = [(str(b["name"]), np.asarray(b["half_m"], float).reshape(3), np.asarray(b["T_base"], float
                                                                                           ).reshape(4, 4))
                  for b in boxes]
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise RecordingError([f"{f}: not a scene record ({type(e).__name__}: {str(e)[:100]})"]) from None
    if not all(math.isfinite(v) for _, h, T in parsed for v in (*h, *T.ravel())):
        raise RecordingError([f"{f}: a non-finite box"])
    w.write("/sdlrun/scene", w.box_markers(ns, "base", parsed), ns)
    for name, _, T in parsed:
        if name == "book":
            static.append(("base", "book_true", T[:3, 3], quaternion_wxyz(T[:3, :3])))
