"""Table I's detection metrics, defined once (numpy only): ``evaluate-vision``'s summary.csv, its
console summary and ``sdlrun report`` all call :func:`detection_summary`.

Over a set of frames (some showing the object, some negatives):

* precision = correct / detected (every detection, false ones on negative frames included);
* recall = correct / positives;
* both over the frames whose correctness can be *judged*: every negative frame, and every positive
  frame with its true pose (recorded frames may come without one); a positive frame without truth
  counts only in ``without_truth`` (and ``detected_without_truth`` when something was detected), so
  an unknown is never scored as a miss;
* pose error (position cm, rotation deg): over **every detected positive frame** (correct or not),
  mean, sample std (ddof = 1), p95, n — :func:`sdlrun.core.stats.describe`;
* latency: median and p95 over every timed frame; fps = 1000 / median latency (detection only).

A detection is *correct* when both pose errors are within the configured bounds.
"""

from __future__ import annotations

import math

import numpy as np

from sdlrun.core.stats import describe

__all__ = ["PAIR_RECOVERED_PX", "detection_summary", "pair_error_px"]

#: an image pair counts as recovered when its error (pair_error_px) is within this
PAIR_RECOVERED_PX = 5.0


def pair_error_px(transfer_error_px, corner_error_px) -> np.ndarray:
    """A pair's error (px): its transfer error where correspondences were given, else its corner error."""
    t, c = np.asarray(transfer_error_px, float), np.asarray(corner_error_px, float)
    return np.where(np.isfinite(t), t, c)


def detection_summary(present, detected, correct, pos_error_cm, rot_error_deg, latency_ms, judged=None) -> dict:
    """The metrics above from per-frame arrays (bool, bool, bool, float, float, float; NaN = none;
    ``judged`` bool, default every frame)."""
    present, detected, correct = (np.asarray(a, bool) for a in (present, detected, correct))
    judged = np.ones(present.shape, bool) if judged is None else np.asarray(judged, bool)
    pos, rot, lat = (np.asarray(a, float) for a in (pos_error_cm, rot_error_deg, latency_ms))
    det_pos = detected & present
    p, r = describe(pos[det_pos]), describe(rot[det_pos])
    lat = lat[np.isfinite(lat)]
    n_det, n_pos = int((detected & judged).sum()), int((present & judged).sum())
    n_ok = int((correct & judged).sum())
    unknown = present & ~judged
    med = float(np.median(lat)) if lat.size else math.nan
    return {
        "precision": n_ok / n_det if n_det else math.nan,
        "recall": n_ok / n_pos if n_pos else math.nan,
        "pos_error_cm_mean": p["mean"], "pos_error_cm_std": p["std"], "pos_error_cm_p95": p["p95"],
        "rot_error_deg_mean": r["mean"], "rot_error_deg_std": r["std"], "rot_error_deg_p95": r["p95"],
        "pose_errors_n": p["n"],
        "latency_ms_median": med, "latency_ms_p95": float(np.percentile(lat, 95)) if lat.size else math.nan,
        "fps": 1000.0 / med if lat.size and med > 0 else math.nan,
        "frames": int(present.size), "positives": n_pos, "negatives": int((~present).sum()),
        "detected": n_det, "correct": n_ok, "false_positives": int((detected & ~present).sum()),
        "without_truth": int(unknown.sum()), "detected_without_truth": int((unknown & detected).sum()),
    }
