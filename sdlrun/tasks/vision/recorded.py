"""``sdlrun evaluate-vision CONFIG --recorded DIR``: the detector and pose on recorded RGB-D frames
(:mod:`sdlrun.vision.recorded`) → frames.csv, summary.csv and overlays, as for rendered frames.

Pose errors where the directory gives the ground truth; detection, reasons and timing always. The
viewpoint columns come from the truth (distance, angle off the cover normal); ``occluded`` is not
known for recorded frames (False).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from sdlrun.experiment.schema import Experiment
from sdlrun.experiment.settings.vision import detector_settings
from sdlrun.metrics import METRIC
from sdlrun.rundir.directory import RunDir, write_atomic, write_csv_atomic
from sdlrun.sim.cover import cover_template
from sdlrun.tasks.vision.rendered import score_detection, stage_timings, summarise
from sdlrun.vision.features import Template
from sdlrun.vision.overlay import cover_quad_px, overlay_png
from sdlrun.vision.pipeline import Detector
from sdlrun.vision.recorded import RecordedSet, index_recorded

__all__ = ["is_bag", "run_recorded_eval"]


def is_bag(path: Path) -> bool:
    """A ROS bag (a .mcap, .db3 or .bag file, or a directory with metadata.yaml), not a frames directory."""
    from sdlrun.recordings.streams import BAG_SUFFIXES

    path = Path(path)
    return (path.is_dir() and (path / "metadata.yaml").is_file()) or \
        (not path.is_dir() and path.suffix.lower() in BAG_SUFFIXES)


def evaluate_recorded(exp: Experiment, frames: RecordedSet, overlay_dir: Path | None = None) -> pd.DataFrame:
    """Detection and pose on each frame of a checked set (:func:`index_recorded`), one frame in memory
    at a time; overlays for the first ``vision.overlays`` frames and every failed one."""
    v, o = exp.vision, exp.object
    detector = Detector(Template(cover_template(o.texture, o.size_m[1], o.size_m[2])), detector_settings(exp))
    rows = []
    for k, fr in enumerate(frames):
        det = detector(fr.rgb, fr.depth_m, fr.K)
        T = fr.T_cam_cover
        dist = float(np.linalg.norm(T[:3, 3])) if T is not None else float("nan")
        off = math.degrees(math.acos(min(1.0, abs(float(T[:3, 2] @ -T[:3, 3] / dist))))) if T is not None else \
            float("nan")
        rows.append({**score_detection(det, fr.frame, fr.present, T, v), "distance_m": dist, "off_normal_deg": off,
                     "occluded": False, "light_ambient": float("nan"), **stage_timings(det)})
        failed = (fr.present and T is not None and not rows[-1]["correct"]) or (not fr.present and det.found)
        if overlay_dir is not None and (k < v.overlays or failed):
            gt = cover_quad_px(fr.K, T, o.size_m[1], o.size_m[2]) if T is not None and fr.present else None
            r = rows[-1]
            tag = f"frame {fr.frame}: " + (f"{r['pos_error_cm']:.2f} cm, {r[METRIC.rot_error_deg.name]:.1f} deg"
                                           if det.found and T is not None else det.reason)
            write_atomic(overlay_dir / f"frame_{fr.frame:04d}.png",
                         overlay_png(fr.rgb, fr.K, det.quad_px, det.T_cam_obj, label=tag, gt_quad_px=gt))
    return pd.DataFrame(rows)


def run_recorded_eval(exp: Experiment, root: Path, out: Path, allow_absolute: bool = False, camera_topics=None
                      ) -> tuple[Path, pd.DataFrame]:
    """Evaluate a recorded-frames directory, or a ROS bag of RGB-D frames
    (:mod:`sdlrun.recordings.bag_frames`; ``camera_topics`` its topics). The input is checked whole
    before the run directory exists."""
    bag = is_bag(root)
    if bag:
        from sdlrun.recordings.bag_frames import CameraTopics, index_bag_frames

        frames = index_bag_frames(root, camera_topics or CameraTopics())
    else:
        frames = index_recorded(root, allow_absolute)
    run = RunDir(out, exp)
    table = evaluate_recorded(exp, frames, run.path / "overlays")
    write_csv_atomic(run.path / "frames.csv", table)
    summary = summarise(table)
    write_csv_atomic(run.path / "summary.csv", summary)
    extra = {"frames": len(table), "recorded_dir": str(root)}
    if bag:
        extra["recorded_bag"] = {"topics": vars(frames.topics), "unpaired_color_images": frames.unpaired}
    run.write_manifest(complete=True, extra=extra)
    return run.path, summary
