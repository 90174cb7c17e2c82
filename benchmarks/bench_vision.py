"""Per-frame detection latency on one core: the OpenCV-tutorial baseline vs sdlrun's detector variants,
on the same seeded rendered frames (640×480), with precision, recall and pose error beside each.

Baseline (OpenCV "Feature Matching + Homography" tutorial): full-frame SIFT with default settings,
a FLANN matcher built afresh for every frame, ratio 0.7, findHomography(RANSAC, 5 px); the pose is
then computed by sdlrun's plane fit so that accuracy is comparable.

Run:  .venv/bin/python benchmarks/bench_vision.py [--frames 60] [--config configs/smoke/vision.yaml]
      .venv/bin/python benchmarks/bench_vision.py --pairs DIR   # image pairs (pairs.csv): the tutorial's
      homography vs sdlrun's pair mode (SIFT, ASIFT), pairs within 5 px (transfer error, else corner)
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from sdlrun.core.geometry.planar_pose import pose_plane_fit  # noqa: E402
from sdlrun.experiment.loader import load_experiment  # noqa: E402
from sdlrun.experiment.settings.vision import detector_settings  # noqa: E402
from sdlrun.sim.cover import cover_template  # noqa: E402
from sdlrun.tasks.vision.rendered import sample_frames, score  # noqa: E402
from sdlrun.vision.features import Template, to_gray  # noqa: E402
from sdlrun.vision.homography import gate  # noqa: E402
from sdlrun.vision.pipeline import Detection, Detector  # noqa: E402


class TutorialBaseline:
    """cv2 tutorial pipeline, timed like Detector (features, matching, homography, pose)."""

    def __init__(self, template: Template):
        self.t = template
        self.sift = cv2.SIFT_create()
        self.kp_t, self.des_t = self.sift.detectAndCompute(template.gray, None)

    def __call__(self, rgb, depth, K) -> Detection:
        t0 = time.perf_counter()
        gray = to_gray(rgb)
        kp, des = self.sift.detectAndCompute(gray, None)
        t1 = time.perf_counter()
        flann = cv2.FlannBasedMatcher({"algorithm": 1, "trees": 5}, {"checks": 50})
        good = []
        if des is not None and len(des) >= 2:
            good = [m for m, n in (p for p in flann.knnMatch(self.des_t, des, k=2) if len(p) == 2)
                    if m.distance < 0.7 * n.distance]
        t2 = time.perf_counter()
        H = None
        if len(good) >= 10:
            src = np.float32([self.kp_t[m.queryIdx].pt for m in good])
            dst = np.float32([kp[m.trainIdx].pt for m in good])
            H, _ = cv2.findHomography(src, dst, cv2.RANSAC, 5.0)
        t3 = time.perf_counter()
        timings = {"features": 1e3 * (t1 - t0), "matching": 1e3 * (t2 - t1), "homography": 1e3 * (t3 - t2)}
        if H is None or gate(H, self.t.corners_px, (gray.shape[1], gray.shape[0])):
            timings["total"] = 1e3 * (t3 - t0)
            return Detection(False, "no homography", timings_ms=timings)
        pose = pose_plane_fit(H, np.asarray(depth, float), K, self.t.width_px, self.t.height_px)
        timings["pose"] = 1e3 * (time.perf_counter() - t3)
        timings["total"] = 1e3 * (time.perf_counter() - t0)
        if not pose.ok:
            return Detection(False, pose.reason, timings_ms=timings)
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = pose.R_cam_obj, pose.p_cam_obj
        return Detection(True, "ok", T, timings_ms=timings)


def _tutorial_H(tpl_gray: np.ndarray, gray: np.ndarray) -> np.ndarray | None:
    """The tutorial's homography: full-resolution SIFT, FLANN, ratio 0.7, RANSAC 5 px, ≥ 10 matches."""
    cv2.setRNGSeed(20261216)  # its FLANN kd-trees are randomised: seeded, its result is the pair's alone
    sift = cv2.SIFT_create()
    kp_t, des_t = sift.detectAndCompute(tpl_gray, None)
    kp, des = sift.detectAndCompute(gray, None)
    if des is None or des_t is None or len(des) < 2:
        return None
    flann = cv2.FlannBasedMatcher({"algorithm": 1, "trees": 5}, {"checks": 50})
    good = [m for m, n in (p for p in flann.knnMatch(des_t, des, k=2) if len(p) == 2) if m.distance < 0.7 * n.distance]
    if len(good) < 10:
        return None
    H, _ = cv2.findHomography(np.float32([kp_t[m.queryIdx].pt for m in good]),
                              np.float32([kp[m.trainIdx].pt for m in good]), cv2.RANSAC, 5.0)
    return H


def pairs_main(pairs_dir: Path, config: Path) -> None:
    from sdlrun.core.detection_metrics import pair_error_px
    from sdlrun.core.geometry.planar_pose import apply_h
    from sdlrun.tasks.vision.pairs import evaluate_pairs, read_pairs

    exp = load_experiment(config)
    pairs = read_pairs(pairs_dir, allow_absolute=True)
    base = detector_settings(exp)
    modes = {"sdlrun sift (pair mode)": [], "sdlrun asift (pair mode)": ["vision.pairs.detector=asift"]}

    def err(H, p, tpl) -> float:
        if H is None:
            return float("inf")
        if p.points is not None:
            return float(np.linalg.norm(apply_h(H, p.points[:, :2]) - p.points[:, 2:], axis=1).mean())
        c = tpl.corners_px
        return float(np.linalg.norm(apply_h(H, c) - apply_h(p.H, c), axis=1).mean())

    results: dict[str, list[float]] = {"tutorial baseline": [], "sdlrun sift (as for objects: 0.4, gates)": []}
    latency: dict[str, float] = {}
    t_tut = []
    for p in pairs:
        tpl = Template(cv2.imread(str(p.template), cv2.IMREAD_GRAYSCALE))
        scene = cv2.imread(str(p.scene), cv2.IMREAD_GRAYSCALE)
        t0 = time.perf_counter()
        results["tutorial baseline"].append(err(_tutorial_H(tpl.gray, scene), p, tpl))
        t_tut.append(1e3 * (time.perf_counter() - t0))
        hres, _ = Detector(tpl, base).homography(scene)  # the object detector's settings and gates
        results["sdlrun sift (as for objects: 0.4, gates)"].append(err(hres.H if hres.ok else None, p, tpl))
    latency["tutorial baseline"] = float(np.median(t_tut))
    for name, sets in modes.items():  # the pair matcher exactly as `evaluate-vision --pairs` runs it
        df = evaluate_pairs(load_experiment(config, sets), pairs, pairs_dir)
        e = pair_error_px(df.transfer_error_px, df.corner_error_px)
        results[name] = [float(x) if est else float("inf") for x, est in zip(e, df.estimated, strict=True)]
        latency[name] = float(df.latency_ms.median())
    print(f"{len(pairs)} pairs from {pairs_dir}")
    for name, e in results.items():
        finite = [x for x in e if np.isfinite(x)]
        lat = f", median latency {latency[name]:.0f} ms per pair" if name in latency else ""
        print(f"{name:<26}: within 5 px {sum(x <= 5.0 for x in e)}/{len(e)}, median error "
              f"{np.median(finite) if finite else float('nan'):.2f} px over {len(finite)} estimated{lat}")


def pct(v, q):
    return float(np.percentile(v, q)) if len(v) else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=60)
    ap.add_argument("--config", default=str(ROOT / "configs" / "smoke" / "vision.yaml"))
    ap.add_argument("--repeats", type=int, default=3, help="timing repeats per frame (median kept)")
    ap.add_argument("--pairs", type=Path, default=None, help="a pairs directory (pairs.csv): pair mode instead")
    args = ap.parse_args()
    cv2.setNumThreads(1)
    if args.pairs is not None:
        pairs_main(args.pairs, Path(args.config))
        return
    exp = load_experiment(Path(args.config))
    o = exp.object
    base = detector_settings(exp)
    frames = list(sample_frames(exp, args.frames))
    tpl = Template(cover_template(o.texture, o.size_m[1], o.size_m[2]))
    variants = {
        "tutorial baseline": TutorialBaseline(tpl),
        "sdlrun sift, scale 1.0": Detector(tpl, replace(base, image_scale=1.0, fallback_scale=None)),
        "sdlrun sift, scale 0.5": Detector(tpl, replace(base, image_scale=0.5, fallback_scale=None)),
        "sdlrun sift, scale 0.4": Detector(tpl, replace(base, image_scale=0.4, fallback_scale=None)),
        "sdlrun sift, scale 0.4, fallback 1.0": Detector(tpl, replace(base, image_scale=0.4, fallback_scale=1.0)),
        "sdlrun sift, scale 0.4, fallback 0.7 (default)": Detector(tpl, replace(base, image_scale=0.4,
                                                                                fallback_scale=0.7)),
        "sdlrun orb, scale 1.0": Detector(tpl, replace(base, detector="orb", image_scale=1.0, fallback_scale=None)),
    }
    print(f"{len(frames)} frames ({sum(f.present for f in frames)} positive, "
          f"{sum(f.occluded for f in frames)} occluded); render median "
          f"{statistics.median(f.render_ms for f in frames):.1f} ms/frame (TinyRenderer, CPU)")
    base_med = None
    for name, det in variants.items():
        rows, totals, stages = [], [], {k: [] for k in ("features", "matching", "homography", "pose")}
        for sf in frames:
            runs = [det(sf.image.rgb, sf.image.depth_m, sf.image.K) for _ in range(args.repeats)]
            d = min(runs, key=lambda r: r.timings_ms.get("total", 1e9))  # least-disturbed repeat
            rows.append(score(d, sf, exp.vision))
            totals.append(statistics.median(r.timings_ms.get("total", float("nan")) for r in runs))
            for k in stages:
                if k in d.timings_ms:
                    stages[k].append(d.timings_ms[k])
        det_n = sum(r["detected"] for r in rows)
        correct = sum(r["correct"] for r in rows)
        pos = sum(r["object_present"] for r in rows)
        errs = [r["pos_error_cm"] for r in rows if r["correct"]]
        rots = [r["rot_error_deg"] for r in rows if r["correct"]]
        all_pos = [r["pos_error_cm"] for r in rows if r["detected"] and r["object_present"]]
        all_rot = [r["rot_error_deg"] for r in rows if r["detected"] and r["object_present"]]
        occ = [r for r in rows if r["occluded"]]
        med = statistics.median(totals)
        base_med = base_med or med
        print(f"\n{name}: latency median {med:.1f} ms, p95 {pct(totals, 95):.1f} ms ({1000 / med:.0f} FPS), "
              f"speed-up vs baseline {base_med / med:.2f}x")
        print("  stages (median ms): " + ", ".join(f"{k} {statistics.median(x):.1f}" for k, x in stages.items() if x))
        print(f"  precision {correct / max(det_n, 1):.3f}, recall {correct / max(pos, 1):.3f}, "
              f"pos error mean {np.mean(errs):.3f} cm (p95 {pct(errs, 95):.3f}), "
              f"rot error mean {np.mean(rots):.2f} deg")
        print(f"  over all detections: pos p95 {pct(all_pos, 95):.3f} cm, rot p95 {pct(all_rot, 95):.2f} deg; "
              f"occluded recall {sum(r['correct'] for r in occ)}/{len(occ)}")


if __name__ == "__main__":
    main()
