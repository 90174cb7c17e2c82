"""One call from an RGB-D frame to a :class:`Detection` (never an exception on a bad frame).

Stages (timed): features → matching → RANSAC homography + gates → pose (``three_point`` or
``plane_fit``) → Euler angles and quaternion. Pose is in the camera frame C and, when T_B_cam is
given, in the robot base frame B: T_B_obj = T_B_cam · T_C_obj.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import cv2
import numpy as np

from sdlrun.choices import FeatureDetector, MatcherKind, PoseMethod
from sdlrun.core.geometry.planar_pose import (
    euler_paper_eq6,
    euler_zyx,
    pose_plane_fit,
    pose_three_point,
    quaternion_wxyz,
)
from sdlrun.vision.features import Features, Matcher, Template, detect, is_binary, make_detector, to_gray
from sdlrun.vision.homography import HomographyResult, estimate

OPENCV_RNG_SEED = 20260612


@dataclass
class Detection:
    found: bool
    reason: str
    T_cam_obj: np.ndarray | None = None  # (4, 4)
    T_base_obj: np.ndarray | None = None  # (4, 4) when T_base_cam was given
    quad_px: np.ndarray | None = None
    inliers: int = 0
    euler_zyx_rad: np.ndarray | None = None
    euler_eq6_rad: np.ndarray | None = None
    quaternion_wxyz: np.ndarray | None = None
    timings_ms: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class DetectorSettings:
    """Everything a :class:`Detector` is configured with (built from ``vision`` by
    :mod:`sdlrun.experiment.settings.vision`)."""

    detector: FeatureDetector
    matcher: MatcherKind
    ratio: float  # Lowe ratio test
    ransac_reproj_px: float
    min_inliers: int
    max_features: int
    pose_method: PoseMethod
    image_scale: float  # features on the frame resized by this
    fallback_scale: float | None  # retry at this scale when the first search fails (None: no retry)


#: the pose stage for each method (every :class:`PoseMethod` has one; a test checks)
POSE_METHODS = {PoseMethod.THREE_POINT: pose_three_point, PoseMethod.PLANE_FIT: pose_plane_fit}


class Detector:
    """Holds the detector, matcher and the template's cached features (one per process)."""

    def __init__(self, template: Template, settings: DetectorSettings):
        s = settings
        self.template, self.settings = template, s
        self.detector = make_detector(s.detector, s.max_features)
        self.matcher = Matcher(is_binary(s.detector), s.matcher, s.ratio)
        self.reproj, self.min_inliers = s.ransac_reproj_px, s.min_inliers
        self.pose = POSE_METHODS[PoseMethod(s.pose_method)]
        self.template_features = template.features(s.detector, s.max_features)
        self.scales = (s.image_scale,) if s.fallback_scale is None or s.fallback_scale <= s.image_scale \
            else (s.image_scale, s.fallback_scale)

    def homography(self, gray: np.ndarray, scales: tuple[float, ...] | None = None, object_in_view: bool = True
                   ) -> tuple[HomographyResult, dict[str, float]]:
        """Stages 1–3 on a grayscale image: (result, per-stage wall-clock ms).

        With ``image_scale`` s < 1 the features come from the image resized by s (area filter) and
        their points are mapped back, x = (x_s + ½)/s − ½, so H is in full-resolution pixels.
        OpenCV's SIFT doubles its input for the first octave, so the cost falls roughly as s². When
        the scaled search fails its gates and ``fallback_scale`` is set, it is repeated once at that
        scale (a two-level pyramid: cheap first, fine only when needed); stage times add up.
        ``scales`` replaces the configured ones; ``object_in_view=False`` drops the object-in-view
        gates (image-pair evaluation, :mod:`sdlrun.vision.homography`).
        """
        # OpenCV's RNG (FLANN kd-tree construction, RANSAC sampling) is per-thread process state:
        # reseed it so that a detection depends on its frame only, not on earlier detections in this
        # process (otherwise serial and parallel campaigns differ).
        cv2.setRNGSeed(OPENCV_RNG_SEED)
        t = {"features": 0.0, "matching": 0.0, "homography": 0.0}
        hres = HomographyResult(False, "not run")
        for s in scales or self.scales:
            t0 = time.perf_counter()
            if s < 1.0:
                small = cv2.resize(gray, None, fx=s, fy=s, interpolation=cv2.INTER_AREA)
                feats = detect(self.detector, small)
                feats = Features((feats.points_px + 0.5) / s - 0.5, feats.descriptors)
            else:
                feats = detect(self.detector, gray)
            t1 = time.perf_counter()
            src, dst = self.matcher.match(self.template_features, feats)
            t2 = time.perf_counter()
            hres = estimate(src, dst, self.template.corners_px, (gray.shape[1], gray.shape[0]), self.reproj,
                            self.min_inliers, object_in_view)
            t3 = time.perf_counter()
            t["features"] += 1e3 * (t1 - t0)
            t["matching"] += 1e3 * (t2 - t1)
            t["homography"] += 1e3 * (t3 - t2)
            if hres.ok:
                break
        return hres, t

    def __call__(self, rgb, depth_m, K: np.ndarray, T_base_cam: np.ndarray | None = None) -> Detection:
        t: dict[str, float] = {}
        bad = _check_frame(rgb, depth_m)
        if bad:
            return Detection(False, bad)
        t0 = time.perf_counter()
        gray = to_gray(np.asarray(rgb))
        hres, t = self.homography(gray)
        t3 = time.perf_counter()
        if not hres.ok:
            t["total"] = 1e3 * (t3 - t0)
            return Detection(False, hres.reason, inliers=hres.inliers, timings_ms=t)
        pose = self.pose(hres.H, np.asarray(depth_m, float), K, self.template.width_px, self.template.height_px)
        t["pose"] = 1e3 * (time.perf_counter() - t3)
        t["total"] = 1e3 * (time.perf_counter() - t0)
        if not pose.ok:
            return Detection(False, pose.reason, quad_px=hres.quad_px, inliers=hres.inliers, timings_ms=t)
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = pose.R_cam_obj, pose.p_cam_obj
        R = T[:3, :3]
        return Detection(True, "ok", T, None if T_base_cam is None else T_base_cam @ T, hres.quad_px, hres.inliers,
                         euler_zyx(R), euler_paper_eq6(R), quaternion_wxyz(R), t)


def _check_frame(rgb, depth) -> str | None:
    if rgb is None or depth is None:
        return "missing image or depth"
    rgb, depth = np.asarray(rgb), np.asarray(depth)
    if rgb.size == 0 or depth.size == 0:
        return "empty frame"
    if rgb.ndim not in (2, 3) or (rgb.ndim == 3 and rgb.shape[2] not in (3, 4)):
        return f"image has unsupported shape {rgb.shape}"
    if rgb.dtype != np.uint8:
        return f"image dtype {rgb.dtype} is not uint8"
    if depth.shape != rgb.shape[:2]:
        return f"depth shape {depth.shape} does not match image {rgb.shape[:2]}"
    if min(rgb.shape[:2]) < 16:
        return f"image too small {rgb.shape[:2]}"
    if int(rgb.max()) - int(rgb.min()) < 8:
        return "image has no contrast (black, saturated or uniform)"
    if not np.any(np.isfinite(depth) & (depth > 0)):
        return "no valid depth in the frame"
    return None
