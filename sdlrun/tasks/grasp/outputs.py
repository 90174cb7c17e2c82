"""Per-trial files of ``task: grasp`` and its metrics row (whatever the outcome).

timeseries.csv (every executed segment, one clock), plan.csv (the planned joint waypoints of every
plan), vision.json (the detection and the simulator's truth beside it), force / displacement /
3-D path plots. Deterministic values go to the metrics row; wall-clock ones stay in ``timing``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from sdlrun.control.log import INTERACTION_PHASES, ControlLog
from sdlrun.core.analysis.metrics import MetricSettings, deviation_extent
from sdlrun.core.dynamics.model import predict_deviation
from sdlrun.metrics import METRIC
from sdlrun.rundir.directory import write_array_csv_atomic, write_atomic
from sdlrun.tasks.common import write_log
from sdlrun.tasks.grasp.record import GraspFiles, GraspRecord
from sdlrun.tasks.scoring import log_interaction_metrics

PLAN_COLUMNS = ("plan", "waypoint", *(f"q{j}_rad" for j in range(1, 7)))


def plan_metrics(plans, timings=()) -> dict:
    """The first plan's figures (and how it was timed), counts over all plans."""
    if not plans:
        return {}
    first = plans[0]
    out = {
        METRIC.planner.name: first.planner,
        "plan_solved": first.solved,
        "path_length_rad": first.length_rad,
        "path_length_first_rad": first.length_first_rad,
        "path_length_raw_rad": first.length_raw_rad,
        "plan_iterations": first.iterations,
        "plan_iterations_to_first_solution": first.iterations_to_first_solution,
        "plan_states": first.states,
        "plan_collision_checks": first.collision_checks,
        "plan_hit_time_limit": any(p.hit_time_limit for p in plans),
        "path_clearance_m": first.clearance_m,
        METRIC.plans.name: len(plans),
        "plan_attempts": sum(p.attempts for p in plans),
    }
    if timings:
        out.update(plan_timing=timings[0]["method"], planned_duration_s=timings[0]["duration_s"],
                   planned_jerk_rad_s3=timings[0]["jerk_rad_s3"])
    return out


def write_camera_frames(root: Path, looks, T_base_cover_true) -> None:
    """Every look's frame in the recorded-frames format (``evaluate-vision --recorded root`` reads it;
    the truth is the cover's pose in each look's camera frame), and ``stamps.csv``: frame, the
    execution clock t_s at the look, T_base_cam (row-major 16)."""
    from sdlrun.core.geometry.frames import inverse
    from sdlrun.vision.recorded import write_recorded

    T_true = None if T_base_cover_true is None else np.asarray(T_base_cover_true, float)
    first = looks[0][2]
    write_recorded(root, first.K, first.rgb.shape[1], first.rgb.shape[0],
                   [(k, f.rgb, f.depth_m, True, None if T_true is None else inverse(T_B_cam) @ T_true)
                    for k, _, f, T_B_cam in looks])
    rows = [[k, t, *np.ravel(T_B_cam)] for k, t, _, T_B_cam in looks]
    write_array_csv_atomic(root / "stamps.csv", ("frame", "t_s", *(f"T_base_cam_{i}{j}" for i in range(4)
                                                                     for j in range(4))), np.asarray(rows, float))


def write_grasp_outputs(trial_dir: Path, record: GraspRecord, files: GraspFiles, *, gains, timeseries_format,
                        plots: bool, metric_settings: MetricSettings, targets=None,
                        camera_frames: bool = False) -> dict:
    """Write the trial's files; return its metrics row (``trial``/``seed``/``outcome`` added by the caller):
    the stages' ``record``, the first plan's figures, the deviation extent and Table II over the
    interaction phases. ``targets`` the trial's :class:`~sdlrun.tasks.grasp.targets.GraspTargets`,
    None when the trial ended before them; ``camera_frames``: every look's RGB-D frame too
    (:func:`write_camera_frames`)."""
    log = ControlLog.concat(files.logs)
    write_log(trial_dir / "timeseries.csv", log, timeseries_format)
    rows = [[i, k, *q] for i, p in enumerate(files.plans) for k, q in enumerate(p.waypoints)]
    write_array_csv_atomic(trial_dir / "plan.csv", PLAN_COLUMNS, np.asarray(rows, float).reshape(-1, 8))
    write_atomic(trial_dir / "vision.json", json.dumps(files.vision, indent=2, default=float) + "\n")
    if files.scene:
        write_atomic(trial_dir / "scene.json", json.dumps({"boxes": files.scene}, indent=1) + "\n")
    if camera_frames and files.camera:
        write_camera_frames(trial_dir / "camera", files.camera, files.vision.get("T_base_cover_true"))
    m = {**record.row(), **plan_metrics(files.plans, files.timings)}
    dev = log.deviation
    m.update(deviation_extent(dev, log.in_phases(INTERACTION_PHASES)).row())
    m.update(log_interaction_metrics(log, gains, metric_settings).row())
    m[METRIC.steps.name] = len(log)
    if plots and len(log) > 1:
        from sdlrun.figures.trial_plots import displacement_plot, force_plot, path3d_plot

        model = predict_deviation(gains.M, gains.B, gains.K, log.t_s, log.f_ext)
        force_plot(log.t_s, log.f_ext, log.f_meas, trial_dir / "force.png", log.phase)
        displacement_plot(log.t_s, dev, model, trial_dir / "displacement.png", log.phase)
        marks = {} if targets is None else {"pre-grasp": targets.T_pre[:3, 3], "grasp": targets.T_grasp[:3, 3]}
        path3d_plot(log.x, log.x_d, trial_dir / "path3d.png", marks, files.scene, log.f_ext)
    return m
