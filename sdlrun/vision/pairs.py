"""Pair mode: a homography between two photographs of a plane (``evaluate-vision --pairs``), with
settings of its own — the object detector's (:mod:`sdlrun.vision.pipeline`) are tuned for 640×480
frames of one book cover and stay as they are.

1. Features on each image resized so its long side is ``long_side_px`` (never enlarged), every
   keypoint kept unless ``max_features`` > 0, SIFT descriptors as RootSIFT (``root_sift``); ASIFT
   (``cv2.AffineFeature`` around SIFT) simulates tilts t = tilt_step^k up to ``asift_max_tilt`` and
   rotations in steps of rotate_step_base / t deg.
2. Matching: each scene descriptor's nearest template descriptors (FLANN kd-tree). Lowe's test keeps
   d₁ < ratio · d₂; the default, FGINN (Mishkin, Matas, Perdoch, "MODS", CVIU 2015), takes d₂ from
   the first neighbour whose template keypoint lies more than ``fginn_radius_px`` from the first's —
   ASIFT finds the same point in several simulated views, and their near-identical descriptors
   would make Lowe's test reject exactly the repeatable points. Matches are ordered by d₁/d₂.
3. Robust estimation (``estimator``): RANSAC, or OpenCV's USAC variants — PROSAC (samples the best
   ratios first, the default), MAGSAC++, USAC_ACCURATE — with ``reproj_px``, then ``refine_rounds``
   least-squares refits on every match within ``refine_scale · reproj_px`` of the current H.
4. The gates of :func:`sdlrun.vision.homography.gate` without the object-in-view ones.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import cv2
import numpy as np

from sdlrun.choices import FeatureDetector, HomographyEstimator, RatioTest
from sdlrun.core.geometry.planar_pose import apply_h
from sdlrun.vision.features import FLANN_KDTREE, Features, is_binary, to_gray
from sdlrun.vision.homography import HomographyResult, judge

__all__ = ["ESTIMATORS", "PairMatcher", "PairSettings", "fginn_filter", "root_sift"]

#: OpenCV's flag for each estimator
ESTIMATORS = {HomographyEstimator.RANSAC: cv2.RANSAC, HomographyEstimator.PROSAC: cv2.USAC_PROSAC,
              HomographyEstimator.MAGSAC: cv2.USAC_MAGSAC, HomographyEstimator.ACCURATE: cv2.USAC_ACCURATE}
#: neighbours looked at for FGINN's second neighbour
FGINN_NEIGHBOURS = 10
#: OpenCV's RNG seed before every match (FLANN's randomised kd-trees) and estimate (RANSAC sampling)
OPENCV_RNG_SEED = 20261216


@dataclass(frozen=True)
class PairSettings:
    """``vision.pairs`` (:mod:`sdlrun.experiment.settings.vision`)."""

    detector: FeatureDetector
    max_features: int  # 0: every keypoint
    long_side_px: int
    ratio: float
    ratio_test: RatioTest
    fginn_radius_px: float
    estimator: HomographyEstimator
    reproj_px: float
    min_matches: int
    max_iterations: int
    confidence: float
    refine_rounds: int
    refine_scale: float
    root_sift: bool  # SIFT descriptors as RootSIFT (L1-normalised, square-rooted)
    asift_max_tilt: int
    asift_tilt_step: float
    asift_rotate_step_base_deg: float


def _detector(s: PairSettings):
    n = max(0, int(s.max_features))
    if s.detector is FeatureDetector.ORB:
        return cv2.ORB_create(nfeatures=n or 100_000, scaleFactor=1.2, nlevels=8, fastThreshold=10)
    sift = cv2.SIFT_create(nfeatures=n)
    if s.detector is FeatureDetector.ASIFT:
        return cv2.AffineFeature_create(sift, maxTilt=int(s.asift_max_tilt), minTilt=0,
                                        tiltStep=s.asift_tilt_step, rotateStepBase=s.asift_rotate_step_base_deg)
    return sift


def root_sift(desc: np.ndarray) -> np.ndarray:
    """RootSIFT (Arandjelović, Zisserman, CVPR 2012): √(d / ‖d‖₁), so that the Euclidean distance the
    matcher uses compares descriptors by the Hellinger kernel (more robust than L2 on histograms)."""
    d = np.asarray(desc, np.float32)
    return np.sqrt(d / (np.abs(d).sum(axis=1, keepdims=True) + 1e-12)).astype(np.float32)


def fginn_filter(knn: list, template_px: np.ndarray, ratio: float, radius_px: float | None
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(scene indices, template indices, d₁/d₂) of the kept matches, best ratio first. ``knn``: per
    scene feature its nearest template matches (OpenCV DMatch, nearest first); ``radius_px`` None:
    Lowe's test (the second neighbour), else FGINN's (the first beyond the radius)."""
    si, ti, rs = [], [], []
    r2 = None if radius_px is None else radius_px * radius_px
    for ms in knn:
        if len(ms) < 2:
            continue
        m0 = ms[0]
        if r2 is None:
            m1 = ms[1]
        else:
            p0 = template_px[m0.trainIdx]
            m1 = next((m for m in ms[1:] if float(((template_px[m.trainIdx] - p0) ** 2).sum()) > r2), None)
            if m1 is None:
                continue
        q = m0.distance / m1.distance if m1.distance > 0 else 1.0
        if q < ratio:
            si.append(m0.queryIdx)
            ti.append(m0.trainIdx)
            rs.append(q)
    order = np.argsort(np.asarray(rs), kind="stable")
    return np.asarray(si, int)[order], np.asarray(ti, int)[order], np.asarray(rs, float)[order]


class PairMatcher:
    """Features of each image computed once (:meth:`features`), then :meth:`estimate` per pair."""

    def __init__(self, settings: PairSettings):
        self.s = settings
        self._detector = _detector(settings)

    def features(self, image: np.ndarray) -> tuple[Features, float, float]:
        """(features in full-resolution pixels, the scale used, ms)."""
        gray = to_gray(np.asarray(image))
        scale = min(1.0, self.s.long_side_px / max(gray.shape[:2]))
        t0 = time.perf_counter()
        small = cv2.resize(gray, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA) if scale < 1 else gray
        kps, desc = self._detector.detectAndCompute(small, None)
        if desc is not None and self.s.root_sift and not is_binary(self.s.detector):
            desc = root_sift(desc)
        pts = np.array([k.pt for k in kps], np.float32).reshape(-1, 2)
        pts = (pts + 0.5) / scale - 0.5 if scale < 1 else pts
        return Features(pts, desc), scale, 1e3 * (time.perf_counter() - t0)

    def match(self, template: Features, scene: Features) -> tuple[np.ndarray, np.ndarray]:
        """Matched points (template (k, 2), scene (k, 2)), best ratio first (module docstring, 2.)."""
        empty = np.zeros((0, 2), np.float32)
        if template.descriptors is None or scene.descriptors is None or len(template.points_px) < 2:
            return empty, empty
        cv2.setRNGSeed(OPENCV_RNG_SEED)  # the kd-trees' random splits: a pair's matches depend on the pair only
        if is_binary(self.s.detector):
            m = cv2.BFMatcher(cv2.NORM_HAMMING)
        else:
            m = cv2.FlannBasedMatcher({"algorithm": FLANN_KDTREE, "trees": 4}, {"checks": 64})
        k = 2 if self.s.ratio_test is RatioTest.LOWE else FGINN_NEIGHBOURS
        knn = m.knnMatch(scene.descriptors, template.descriptors, k=min(k, len(template.points_px)))
        radius = None if self.s.ratio_test is RatioTest.LOWE else self.s.fginn_radius_px
        si, ti, _ = fginn_filter(knn, template.points_px, self.s.ratio, radius)
        return template.points_px[ti], scene.points_px[si]

    def estimate(self, src_px: np.ndarray, dst_px: np.ndarray, corners_px: np.ndarray, image_wh: tuple[int, int]
                 ) -> HomographyResult:
        """Steps 3–4 on matches ordered best first; ``estimated`` when the robust fit gave an H with
        at least min_matches inliers."""
        s, n = self.s, len(src_px)
        need = max(4, s.min_matches)
        if n < need:
            return HomographyResult(False, f"too few matches ({n} < {need})", matches=n)
        cv2.setRNGSeed(OPENCV_RNG_SEED)
        a, b = src_px.astype(np.float32), dst_px.astype(np.float32)
        H, mask = cv2.findHomography(a, b, ESTIMATORS[s.estimator], s.reproj_px, maxIters=s.max_iterations,
                                     confidence=s.confidence)
        if H is None:
            return HomographyResult(False, "RANSAC found no homography", matches=n)
        inliers = mask.ravel().astype(bool)
        for _ in range(s.refine_rounds):
            near = np.linalg.norm(apply_h(H, a) - b, axis=1) < s.refine_scale * s.reproj_px
            if near.sum() < need:
                break
            H2, _ = cv2.findHomography(a[near], b[near], 0)
            if H2 is None or not np.all(np.isfinite(H2)):
                break
            H, inliers = H2, near
        return judge(H, int(inliers.sum()), n, need, corners_px, image_wh, object_in_view=False)
