"""``sdlrun evaluate-vision``: seeded rendered frames with simulator ground truth → frames.csv, summary.csv.

Each frame places the camera at a random distance and angle off the cover normal (within the
config's ranges, seeded by (run seed, frame id)). A share of frames are negatives: the target book
is replaced by a distractor book with another cover. A detection is *correct* when its position
error ≤ ``vision.correct_position_cm`` and its geodesic rotation error ≤ ``vision.correct_rotation_deg``.
precision = correct / detected; recall = correct / frames with the object present.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from sdlrun.core.geometry.frames import geodesic_angle_rad, inverse
from sdlrun.errors import InputProblems
from sdlrun.experiment.schema import Experiment
from sdlrun.experiment.settings.sim import camera_spec
from sdlrun.experiment.settings.vision import detector_settings
from sdlrun.metrics import METRIC
from sdlrun.rundir.directory import RunDir, write_atomic, write_csv_atomic
from sdlrun.sim.cover import cover_template
from sdlrun.sim.engines import engine_problem, open_vision_scene, renderer_engine, renderer_label
from sdlrun.sim.spec import Frame, Light, look_at
from sdlrun.tasks.common import trial_seed
from sdlrun.tasks.scoring import frames_summary
from sdlrun.vision.features import Template
from sdlrun.vision.overlay import cover_quad_px, overlay_png
from sdlrun.vision.pipeline import Detection, Detector


@dataclass
class SampledFrame:
    """A rendered frame with its ground truth and the sampled conditions."""

    frame: int
    present: bool
    image: Frame
    T_cam_cover: np.ndarray  # (4, 4) simulator truth, camera frame
    distance_m: float
    off_normal_deg: float
    occluded: bool
    light: Light
    render_ms: float


def sample_frames(exp: Experiment, frames: int) -> Iterator[SampledFrame]:
    """Seeded frames: viewpoint (distance, angle off the cover normal), lighting, an occluding bar
    in a share of positive frames, and negatives showing the distractor cover (seed: (run seed, frame))."""
    v, o = exp.vision, exp.object
    spec = camera_spec(exp)
    covers = (cover_template(o.texture, o.size_m[1], o.size_m[2]),
              cover_template(v.distractor_texture, o.size_m[1], o.size_m[2]))
    with open_vision_scene(exp.camera.renderer, size_m=o.size_m, yaw_rad=math.radians(o.yaw_deg),
                           target_cover=covers[0], distractor_cover=covers[1], camera=spec) as scene:
        T_cov = scene.T_W_cover
        for f in range(frames):
            rng = np.random.default_rng(trial_seed(exp.seed, f))
            present = bool(rng.random() >= v.negative_share)
            scene.show(present)  # a negative frame: the distractor in the same place, same viewpoints
            dist = rng.uniform(*v.distance_range_m)
            ang = math.radians(rng.uniform(*v.off_normal_range_deg)) * rng.choice([-1.0, 1.0])
            eye = T_cov[:3, 3] + dist * (math.cos(ang) * T_cov[:3, 2] + math.sin(ang) * T_cov[:3, 0])
            eye = eye + np.array([0.0, 0.0, rng.uniform(-0.05, 0.1)])
            T_cam = look_at(eye, T_cov[:3, 3] + rng.uniform(-0.03, 0.03, 3))
            light = Light(tuple(rng.normal(size=3) * [1, 1, 0.3] + [0, 0, 1]), rng.uniform(*v.light_ambient_range),
                          rng.uniform(*v.light_diffuse_range))
            occluded = present and bool(rng.random() < v.occlusion_share)
            if occluded:  # a finger over a random share of the cover's width
                width = rng.uniform(*v.occlusion_width_range) * o.size_m[1]
                scene.occlude(width, rng.uniform(-o.size_m[1] / 3, o.size_m[1] / 3))
            t0 = time.perf_counter()
            fr = scene.render(spec, T_cam, rng, light)
            render_ms = 1e3 * (time.perf_counter() - t0)
            scene.clear_occlusion()
            yield SampledFrame(f, present, fr, inverse(T_cam) @ T_cov, dist, math.degrees(abs(ang)), occluded, light,
                               render_ms)


def score_detection(det: Detection, frame: int, present: bool, truth: np.ndarray | None, v) -> dict:
    """The frames.csv row of one detection against the truth (camera frame; None: not known, so
    detection and timing only). A detection is *correct* when the cover is present and the pose is
    within vision.correct_position_cm and vision.correct_rotation_deg; ``judged`` says whether that
    could be decided (a negative frame, or a positive one with its truth)."""
    pos_err = rot_err = float("nan")
    if det.found and present and truth is not None:
        pos_err = 100 * float(np.linalg.norm(det.T_cam_obj[:3, 3] - truth[:3, 3]))
        rot_err = math.degrees(geodesic_angle_rad(det.T_cam_obj[:3, :3], truth[:3, :3]))
    correct = bool(det.found and present and pos_err <= v.correct_position_cm and rot_err <= v.correct_rotation_deg)
    t = det.timings_ms
    return {"frame": frame, "object_present": present, "detected": det.found, "correct": correct,
            "pos_error_cm": pos_err, METRIC.rot_error_deg.name: rot_err, "latency_ms": t.get("total", float("nan")),
            METRIC.inliers.name: det.inliers, METRIC.reason.name: det.reason,
            "judged": bool(not present or truth is not None)}


def stage_timings(det: Detection) -> dict:
    """frames.csv's per-stage wall-clock columns (ms) of one detection."""
    return {f"{k}_ms": det.timings_ms.get(k, float("nan")) for k in ("features", "matching", "homography", "pose")}


def score(det: Detection, sf: SampledFrame, v) -> dict:
    """The frames.csv row of one rendered frame's detection against the simulator's truth."""
    return {**score_detection(det, sf.frame, sf.present, sf.T_cam_cover, v), "distance_m": sf.distance_m,
            "off_normal_deg": sf.off_normal_deg, "occluded": sf.occluded, "light_ambient": sf.light.ambient,
            **stage_timings(det)}


#: at most this many overlays of failed or occluded frames (beside the first vision.overlays frames)
MAX_PROBLEM_OVERLAYS = 40


def evaluate_frames(exp: Experiment, frames: int, overlay_dir: Path | None = None, keep=None) -> pd.DataFrame:
    """One row per rendered frame. Overlay PNGs (cropped to the cover, truth beside detection) go to
    the first ``vision.overlays`` frames and to every failed (missed, false or incorrect) or occluded
    frame, up to MAX_PROBLEM_OVERLAYS of those."""
    v, o = exp.vision, exp.object
    detector = Detector(Template(cover_template(o.texture, o.size_m[1], o.size_m[2])), detector_settings(exp))
    rows, problems = [], 0
    for sf in sample_frames(exp, frames):
        fr = sf.image
        det = detector(fr.rgb, fr.depth_m, fr.K)
        row = score(det, sf, v)
        rows.append(row)
        if keep is not None:  # --save-frames: the frame as a recorded one (sdlrun/vision/recorded.py)
            keep.append((sf.frame, fr.rgb, fr.depth_m, sf.present, sf.T_cam_cover if sf.present else None))
        failed = (sf.present and not row["correct"]) or (not sf.present and det.found)
        problem = (failed or sf.occluded) and problems < MAX_PROBLEM_OVERLAYS
        if overlay_dir is not None and (sf.frame < v.overlays or problem):
            problems += problem and sf.frame >= v.overlays
            tag = f"frame {sf.frame}{' (occluded)' if sf.occluded else ''}: " + (
                f"{row['pos_error_cm']:.2f} cm, {row[METRIC.rot_error_deg.name]:.1f} deg"
                if det.found and sf.present else
                (("FALSE DETECTION on a negative" if det.found else "negative: nothing found") if not sf.present
                 else f"missed: {det.reason}"))
            gt = cover_quad_px(fr.K, sf.T_cam_cover, o.size_m[1], o.size_m[2]) if sf.present else None
            write_atomic(overlay_dir / f"frame_{sf.frame:04d}.png",
                         overlay_png(fr.rgb, fr.K, det.quad_px, det.T_cam_obj, label=tag, gt_quad_px=gt))
    return pd.DataFrame(rows)


def summarise(frames: pd.DataFrame) -> pd.DataFrame:
    """summary.csv: :func:`~sdlrun.core.detection_metrics.detection_summary` of the frames."""
    return pd.DataFrame([frames_summary(frames)])


def run_vision_eval(exp: Experiment, out: Path, frames: int, save_frames: Path | None = None
                    ) -> tuple[Path, pd.DataFrame]:
    """Rendered frames → frames.csv, summary.csv, overlays; with ``save_frames`` the frames too, in
    the recorded-frames format (``--recorded`` reads them back)."""
    # before anything is written: where a renderer cannot start, it may abort the process (MuJoCo without EGL)
    why = engine_problem(renderer_engine(exp.camera.renderer), renders=True)
    if why:
        raise InputProblems([f"camera.renderer: {exp.camera.renderer}: {why}"])
    if save_frames is not None:
        from sdlrun.rundir.directory import prepare_output_dir

        prepare_output_dir(save_frames)
    run = RunDir(out, exp)
    keep: list | None = [] if save_frames is not None else None
    table = evaluate_frames(exp, frames, run.path / "overlays", keep)
    if keep is not None:
        from sdlrun.vision.recorded import write_recorded

        spec = camera_spec(exp)
        write_recorded(save_frames, spec.K, spec.width, spec.height, keep)
    write_csv_atomic(run.path / "frames.csv", table)
    summary = summarise(table)
    write_csv_atomic(run.path / "summary.csv", summary)
    run.write_manifest(complete=True, extra={"frames": frames, "renderer": renderer_label(exp.camera.renderer)})
    return run.path, summary
