"""The ``vision`` section (mirrors :mod:`sdlrun.experiment.settings.vision`): detector, matcher,
homography gates, pose method, pair mode, viewpoints.
"""

from __future__ import annotations

from pydantic import Field

from sdlrun.choices import (
    FeatureDetector,
    HomographyEstimator,
    MatcherKind,
    PoseMethod,
    RatioTest,
)
from sdlrun.experiment.sections.base import NonNegFloat, PosFloat, Vec3, _Model
from sdlrun.experiment.sections.files import Texture

#: the short side (px) of the image the features are searched on, at least
MIN_FEATURE_IMAGE_PX = 32


class Viewpoint(_Model):
    """An observation pose of the eye-in-hand camera: its position and the point it looks at (base frame)."""

    eye_m: Vec3 = Field(..., description="camera position, base frame (m)")
    target_m: Vec3 = Field(..., description="point the camera looks at, base frame (m)")


class PairModeConfig(_Model):
    """``evaluate-vision --pairs``: the pair matcher's own settings (sdlrun/vision/pairs.py); the
    object detector's above stay tuned for frames. Defaults chosen on the real development set and the
    synthetic pairs together (docs/vision.md)."""

    detector: FeatureDetector = Field(FeatureDetector.SIFT, description="sift, orb or asift (affine-simulated "
                                      "SIFT: extreme viewpoints, slower)")
    max_features: int = Field(0, ge=0, le=1_000_000, description="keypoints kept per image (0: every one; asift: "
                              "per simulated view)")
    long_side_px: int = Field(1000, ge=64, le=10_000, description="images are searched resized to this long side "
                              "(never enlarged)")
    ratio: float = Field(0.8, gt=0.0, lt=1.0, description="ratio test threshold d1 < ratio * d2")
    ratio_test: RatioTest = Field(RatioTest.FGINN, description="lowe (second neighbour) or fginn (first "
                                  "neighbour beyond fginn_radius_px)")
    fginn_radius_px: PosFloat = Field(10.0, le=1000.0, description="fginn: template-pixel radius within which a "
                                      "neighbour counts as the same point")
    estimator: HomographyEstimator = Field(HomographyEstimator.PROSAC, description="ransac, prosac, magsac or "
                                           "accurate (OpenCV USAC)")
    reproj_px: PosFloat = Field(4.0, le=100.0, description="inlier threshold of the robust fit (px)")
    min_matches: int = Field(8, ge=4, le=10_000, description="fewer matches or inliers: no estimate")
    max_iterations: int = Field(20_000, ge=100, le=10_000_000, description="robust fit iterations")
    confidence: float = Field(0.999, gt=0.0, lt=1.0, description="robust fit confidence")
    refine_rounds: int = Field(3, ge=0, le=20, description="least-squares refits on the matches within "
                               "refine_scale * reproj_px")
    refine_scale: PosFloat = Field(1.5, le=10.0, description="the refits' inlier band, times reproj_px")
    root_sift: bool = Field(True, description="SIFT descriptors as RootSIFT (compared by the Hellinger kernel)")
    asift_max_tilt: int = Field(8, ge=1, le=16, description="asift: largest simulated tilt t = 1/cos(angle) "
                                "(8: 83 deg)")
    asift_tilt_step: float = Field(1.4142135623730951, gt=1.0, le=4.0, description="asift: tilts t = step^k")
    asift_rotate_step_base_deg: PosFloat = Field(72.0, le=180.0, description="asift: rotation step at tilt t is "
                                                 "this / t (deg)")


class VisionConfig(_Model):
    """Feature detection, matching, homography, pose (task: grasp and evaluate-vision)."""

    detector: FeatureDetector = Field(
        FeatureDetector.SIFT, description="feature detector (sift with FLANN; orb/akaze/brisk binary "
        "with Hamming; asift)")
    matcher: MatcherKind = Field(MatcherKind.FLANN, description="Hamming distance is used for binary descriptors")
    ratio: float = Field(0.75, gt=0.0, lt=1.0, description="Lowe ratio test")
    ransac_reproj_px: PosFloat = Field(4.0, description="RANSAC reprojection threshold of the homography (px)")
    min_inliers: int = Field(15, ge=4, le=10_000, description="fewer homography inliers: no detection")
    max_features: int = Field(2000, ge=50, le=100_000, description="keypoints kept per image")
    pose_method: PoseMethod = Field(
        PoseMethod.PLANE_FIT, description="plane_fit (depth plane, default) or three_point (the "
        "paper's three lifted points)")
    image_scale: float = Field(0.4, gt=0.0, le=1.0, description="features on the frame resized by this (speed)")
    fallback_scale: float | None = Field(0.7, gt=0.0, le=1.0, description="retry at this scale when the first "
                                         "search fails (null: no retry)")
    correct_position_cm: PosFloat = Field(
        2.0, description="evaluate-vision: a detection is correct within this position error (cm)")
    correct_rotation_deg: PosFloat = Field(
        10.0, description="evaluate-vision: ... and within this rotation error (deg)")
    retry_viewpoints: list[Viewpoint] = Field(
        [Viewpoint(eye_m=(0.22, 0.22, 0.58), target_m=(0.55, 0.0, 0.36)),
         Viewpoint(eye_m=(0.22, -0.18, 0.58), target_m=(0.55, 0.0, 0.36)),
         Viewpoint(eye_m=(0.32, 0.05, 0.72), target_m=(0.55, 0.0, 0.36))],
        description="task: grasp: when a look fails or is implausible, the robot moves the camera here, in order, "
        "and looks again")
    max_tilt_deg: PosFloat = Field(20.0, description="a detected cover whose normal is further than this from "
                                   "horizontal is implausible (the book stands upright)")
    plausible_margin_m: NonNegFloat = Field(0.10, description="a detected book further than this outside the "
                                            "placement region is implausible")
    frames: int = Field(40, ge=1, le=100_000, description="evaluate-vision: rendered frames")
    negative_share: float = Field(0.25, ge=0.0, le=1.0, description="evaluate-vision: frames without the book")
    distance_range_m: tuple[PosFloat, PosFloat] = Field(
        (0.4, 0.6), description="evaluate-vision: camera distance from the cover (m)")
    off_normal_range_deg: tuple[NonNegFloat, NonNegFloat] = Field(
        (0.0, 40.0), description="evaluate-vision: viewing angle off the cover normal (deg)")
    distractor_texture: Texture = Field("coffee", description="cover of the distractor book in negative frames")
    overlays: int = Field(
        4, ge=0, le=1000, description="evaluate-vision: overlay images (quad, axes) of the first frames")
    light_ambient_range: tuple[NonNegFloat, NonNegFloat] = Field((0.45, 0.8), description="evaluate-vision")
    light_diffuse_range: tuple[NonNegFloat, NonNegFloat] = Field((0.2, 0.5), description="evaluate-vision")
    pairs: PairModeConfig = PairModeConfig()
    occlusion_share: float = Field(0.2, ge=0.0, le=1.0, description="evaluate-vision: positive frames with a bar "
                                   "(a gripper finger) in front of the cover")
    occlusion_width_range: tuple[NonNegFloat, NonNegFloat] = Field((0.15, 0.3), description="bar width, share of the "
                                                                   "cover width")


