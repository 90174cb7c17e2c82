"""Experiment schema: every pydantic model of an sdlrun experiment.

Units are in the field names (``_m``, ``_s``, ``_N``, ``_deg``, ``_rad``, ``_hz``).
All models are frozen and forbid unknown keys. Loading YAML (with line numbers in
errors and ``--set`` overrides) lives in :mod:`sdlrun.experiment.loader`.
"""

from __future__ import annotations

import math
import types
import typing
from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, field_validator, model_validator
from pydantic_core import PydanticCustomError

from sdlrun.choices import (
    COVER_PHOTOS,
    CameraMount,
    ContactSurface,
    ControlMode,
    DepthProfile,
    Discretisation,
    DistractorKind,
    EffortBaseline,
    FeatureDetector,
    ForcePhase,
    HomographyEstimator,
    MatcherKind,
    OnRelease,
    PlannerAlgorithm,
    PlotsMode,
    PoseMethod,
    PulseShape,
    RatioTest,
    SensorProfile,
    SweepMode,
    Task,
    TimeseriesFormat,
    TimingMethod,
)
from sdlrun.core.admittance import AdmittanceGains, check_discrete_stability, eq14_violation
from sdlrun.core.joint_loop import joint_loop_radius
from sdlrun.experiment.profiles import DEPTH_PROFILES, FT_PROFILES
from sdlrun.robot import ur5e
from sdlrun.sim import engines

Vec3 = tuple[float, float, float]
PosFloat = Annotated[float, Field(gt=0)]
NonNegFloat = Annotated[float, Field(ge=0)]
#: A diagonal gain: one scalar for every axis, or one value per axis (x, y, z).
Gain = float | tuple[float, float, float]
#: A value, or a [low, high] range drawn uniformly per trial (seeded)
PosRange = PosFloat | tuple[PosFloat, PosFloat]
NonNegRange = NonNegFloat | tuple[NonNegFloat, NonNegFloat]
#: the direction of a push drawn per trial: uniform azimuth in the base's horizontal plane
RANDOM_HORIZONTAL = "random_horizontal"
#: One non-negative value for every axis, or one per axis (x, y, z)
NonNeg3 = NonNegFloat | tuple[NonNegFloat, NonNegFloat, NonNegFloat]
Pos3 = PosFloat | tuple[PosFloat, PosFloat, PosFloat]
NonNeg6 = NonNegFloat | tuple[NonNegFloat, NonNegFloat, NonNegFloat, NonNegFloat, NonNegFloat, NonNegFloat]

def _choice(names) -> typing.Callable[[str], str]:
    """A validator: the value must be one of ``names()`` (the registry's, read at validation time)."""

    def check(v: str) -> str:
        allowed = names()
        if v not in allowed:
            listed = ", ".join(repr(n) for n in allowed[:-1]) + (" or " if len(allowed) > 1 else "") + repr(allowed[-1])
            raise PydanticCustomError("enum", "Input should be {expected}", {"expected": listed})
        return v

    return check


#: sim.engine and camera.renderer: a name the engine registry knows (sdlrun.sim.engines)
EngineName = Annotated[str, AfterValidator(_choice(engines.engine_names)),
                       Field(json_schema_extra={"enum": engines.engine_names()})]
RendererName = Annotated[str, AfterValidator(_choice(engines.renderer_names)),
                         Field(json_schema_extra={"enum": engines.renderer_names()})]

_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def unit_direction(v: str | Vec3) -> Vec3:
    """An axis string ('x', '-y', '+z') or a non-zero 3-vector, as a unit vector (base frame)."""
    if isinstance(v, str):
        s = v.strip().lower()
        sign, axis = (s[0], s[1:]) if s[:1] in ("+", "-") else ("+", s)
        if axis not in _AXES:  # one sign at most: "+-y" is refused, never read as "+y"
            raise ValueError(f"axis string must be one of x, y, z with an optional sign, got {v!r}")
        return tuple((-1.0 if sign == "-" else 1.0) * c for c in _AXES[axis])
    if not all(math.isfinite(c) for c in v):
        raise ValueError("direction must be finite")
    n = math.hypot(*v)  # no overflow: [1e300, 1e300, 0] has norm 1.41e300, not inf
    if not n > 1e-12 or not math.isfinite(n):
        raise ValueError("direction must be non-zero")
    if abs(n - 1.0) < 1e-12:  # idempotent: re-validating a resolved config leaves it bit-identical
        return tuple(float(c) for c in v)
    return tuple(c / n for c in v)


#: leading bytes of the image formats a texture file may have (PNG, JPEG, BMP, TIFF, WebP)
_IMAGE_MAGIC = (b"\x89PNG\r\n\x1a\n", b"\xff\xd8\xff", b"BM", b"II*\x00", b"MM\x00*", b"RIFF")
MAX_TEXTURE_BYTES = 50_000_000
MIN_TEXTURE_PX = 16


def texture_ref(v: str) -> str:
    """A cover texture: a name in :data:`~sdlrun.choices.COVER_PHOTOS`, or a readable image file
    (PNG, JPEG, BMP, TIFF or WebP, checked by its first bytes; at most MAX_TEXTURE_BYTES)."""
    if v in COVER_PHOTOS:
        return v
    import os
    import stat

    try:
        st = os.stat(v)
    except (OSError, ValueError):
        raise ValueError(f"{v[:200]!r} is neither a scikit-image photo ({', '.join(COVER_PHOTOS)}) nor an existing "
                         "image file") from None
    if not stat.S_ISREG(st.st_mode) or st.st_size > MAX_TEXTURE_BYTES:
        raise ValueError(f"{v[:200]!r}: not a regular image file of at most {MAX_TEXTURE_BYTES // 10**6} MB")
    try:
        with open(v, "rb") as f:
            data = f.read(MAX_TEXTURE_BYTES + 1)
    except OSError as e:
        raise ValueError(f"{v[:200]!r}: cannot read ({e.strerror})") from None
    head = data[:12]
    if not any(head.startswith(m) for m in _IMAGE_MAGIC) or (head.startswith(b"RIFF") and head[8:12] != b"WEBP"):
        raise ValueError(f"{v[:200]!r}: not a PNG, JPEG, BMP, TIFF or WebP image")
    import cv2
    import numpy as np

    img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)  # the bytes read, decoded whole
    if img is None or min(img.shape[:2]) < MIN_TEXTURE_PX:
        raise ValueError(f"{v[:200]!r}: its first bytes name an image, but it does not decode to one of at least "
                         f"{MIN_TEXTURE_PX} x {MIN_TEXTURE_PX} pixels")
    return v


Texture = Annotated[str, AfterValidator(texture_ref), Field(max_length=4096)]
#: the short side (px) of the image the features are searched on, at least
MIN_FEATURE_IMAGE_PX = 32


def section_model(annotation) -> type[BaseModel] | None:
    """The config section (a BaseModel) inside a field's annotation — through Annotated, Optional,
    unions, list and tuple — or None for a plain value. The one walker over the schema's types
    (the loader locates errors with it, docgen documents the sections)."""
    origin = typing.get_origin(annotation)
    if origin is Annotated:
        return section_model(typing.get_args(annotation)[0])
    if origin in (list, tuple, typing.Union, types.UnionType):
        for arg in typing.get_args(annotation):
            m = section_model(arg)
            if m is not None:
                return m
        return None
    return annotation if isinstance(annotation, type) and issubclass(annotation, BaseModel) else None


class LocatedError(ValueError):
    """A cross-field problem that belongs to a specific field ``path`` (relative to the model)."""

    def __init__(self, path: tuple[str | int, ...], message: str):
        self.path = tuple(path)
        super().__init__(message)


def _schema_numbers(**bound):
    """A ``json_schema_extra`` that puts ``bound`` (e.g. exclusiveMinimum=0) on every number in a
    field's JSON Schema: for bounds a validator enforces with its own message (eq14), so editors
    see them too."""
    def apply(schema: dict) -> None:
        if schema.get("type") == "number":
            schema.update(bound)
        for v in schema.values():
            for s in (v if isinstance(v, list) else [v]):
                if isinstance(s, dict):
                    apply(s)
    return apply


def _schema_strings(pattern: str):
    """A ``json_schema_extra`` that gives the string branch of a field's JSON Schema a pattern."""
    def apply(schema: dict) -> None:
        for s in schema.get("anyOf", [schema]):
            if s.get("type") == "string":
                s["pattern"] = pattern
    return apply


#: axis strings as unit_direction reads them
AXIS_PATTERN = r"^\s*[+-]?[xyzXYZ]\s*$"


class _Model(BaseModel):
    # allow_inf_nan=False: every float is finite (NaN, ±inf, "nan" refused), as no consumer takes one
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False,
                              field_title_generator=lambda name, info: name)


class TrialsConfig(_Model):
    """How many trials, and how each one randomises the scene (uniform, seeded)."""

    count: int = Field(1, ge=1, le=100_000, description="trials in the run (each seeded from the run seed and its id)")
    object_position_range_m: Vec3 = Field((0.0, 0.0, 0.0), description="± range per base axis")
    object_yaw_range_deg: NonNegFloat = Field(0.0, description="± range of the holder's yaw about the vertical (deg)")
    camera_noise_scale: NonNegFloat = Field(1.0, description="multiplies camera noise std devs")
    light_ambient_range: tuple[NonNegFloat, NonNegFloat] | None = Field(
        None, description="task: grasp: ambient light coefficient drawn per trial (null: the renderer's default "
        "light)")
    light_diffuse_range: tuple[NonNegFloat, NonNegFloat] = Field((0.2, 0.5), description="with light_ambient_range: "
                                                                 "diffuse coefficient drawn per trial")
    docking_error_m: tuple[NonNegFloat, NonNegFloat] = Field(
        (0.0, 0.0), description="task: grasp: the mobile base's docking error, ± x, y (base frame), drawn per trial: "
        "the bench (holder, shelf, distractors) moves by it relative to the robot; vision must absorb it")
    docking_error_deg: NonNegFloat = Field(0.0, le=45.0, description="± yaw of the docking error about the base's "
                                           "vertical axis (deg)")

    @model_validator(mode="after")
    def _ranges(self) -> TrialsConfig:
        for name in ("light_ambient_range", "light_diffuse_range"):
            r = getattr(self, name)
            if r is not None and r[0] > r[1]:
                raise LocatedError((name,), f"low {r[0]} exceeds high {r[1]}")
        return self


class RobotConfig(_Model):
    """The UR5e (airo-models URDF) on a box standing in for the Ridgeback base."""

    model: Literal["ur5e"] = Field("ur5e", description="robot model (the airo-models UR5e URDF)")
    base_position_m: Vec3 = Field((0.0, 0.0, 0.0), description="robot base position in the world (m)")
    base_yaw_deg: float = Field(0.0, description="robot base yaw about the world vertical (deg)")
    mount_height_m: NonNegFloat = Field(0.45, description="height of the mobile-base box (Ridgeback stand-in)")
    start_joints_rad: tuple[float, float, float, float, float, float] = Field(
        (0.0, -1.9, 1.9, -1.571, -1.571, 0.0), description="joint angles before the observation pose is reached (rad; "
        "task: hold: the held pose)")
    joint_velocity_limits_rad_s: tuple[PosFloat, PosFloat, PosFloat, PosFloat, PosFloat, PosFloat] = Field(
        ur5e.VELOCITY_LIMITS_RAD_S, description="per joint, shoulder pan to wrist 3 (rad/s)")
    joint_torque_limits_Nm: tuple[PosFloat, PosFloat, PosFloat, PosFloat, PosFloat, PosFloat] = Field(
        ur5e.TORQUE_LIMITS_NM, description="per joint; commanded torques are clipped to these (N m)")
    joint_friction_Nm: NonNeg6 = Field(0.0, description="Coulomb friction torque per joint (scalar: every "
                                       "joint), unmodelled by the controller")
    joint_damping_Nms: NonNeg6 = Field(0.0, description="viscous joint friction (N m s/rad), unmodelled by the "
                                       "controller")


class GripperConfig(_Model):
    """Parallel-jaw gripper on tool0 (Hand-E-like: two prismatic fingers)."""

    model: Literal["hand_e"] = Field("hand_e", description="parallel jaw, Robotiq Hand-E dimensions")
    stroke_m: PosFloat = Field(0.05, description="full finger opening (m)")
    force_N: PosFloat = Field(100.0, description="force limit of each finger's position motor (N)")
    mass_kg: PosFloat = Field(1.0, description="gripper body mass (kg)")
    finger_mass_kg: PosFloat = Field(0.05, description="mass of each finger (kg)")


class DistractorConfig(_Model):
    """Another object on the table, static: the camera may see it, the planner avoids it (when
    ``known``: it is part of the lab's map, as the table is)."""

    kind: DistractorKind = Field(DistractorKind.BOOK, description="book (another cover) or box")
    size_m: tuple[PosFloat, PosFloat, PosFloat] = Field((0.03, 0.15, 0.21), description="book: thickness, width, "
                                                        "height; box: x, y, z extents")
    texture: Texture = Field("coffee", description="book: scikit-image photo name or image path of its cover")
    position_m: tuple[float, float] = Field((0.55, 0.25), description="centre: base-frame x, y (on the table top)")
    position_range_m: tuple[NonNegFloat, NonNegFloat] = Field((0.0, 0.0), description="± range per base axis")
    yaw_deg: float = Field(0.0, description="yaw about the vertical (deg)")
    yaw_range_deg: NonNegFloat = Field(0.0, description="± range of the yaw, drawn per trial (deg)")
    clearance_m: NonNegFloat = Field(0.05, description="kept at least this far from the target's holder (a draw "
                                     "that comes closer is redrawn)")
    known: bool = Field(True, description="in the planner's scene; false: an obstacle the robot does not know of")
    probability: float = Field(1.0, ge=0.0, le=1.0, description="chance it is on the table in a trial (drawn per "
                               "trial)")


class ShelfConfig(_Model):
    """A shelf compartment around the book's holder (a lab's shelf): side walls, a back wall and a
    board above, open towards the robot; fixed to the holder, in the lab's map (the planner knows it).
    Geometry: sdlrun/core/grasp.py (shelf_boxes)."""

    side_gap_m: NonNegFloat = Field(0.12, le=1.0, description="each side wall this far beyond the holder's side")
    back_gap_m: NonNegFloat = Field(0.03, le=1.0, description="the back wall this far behind the holder")
    board_clearance_m: PosFloat = Field(0.45, le=2.0, description="the board's underside above the book's top edge")
    board_clearance_range_m: NonNegFloat = Field(0.0, le=1.0, description="± range of the board's height, drawn per "
                                                 "trial (the shelf height)")
    depth_m: PosFloat = Field(0.16, le=2.0, description="walls and board reach this far from the back wall towards "
                              "the robot (deeper walls meet the UR5e's forearm, which comes in from the side)")
    thickness_m: PosFloat = Field(0.018, le=0.2, description="board thickness")

    @model_validator(mode="after")
    def _range(self) -> ShelfConfig:
        if self.board_clearance_range_m >= self.board_clearance_m:
            raise LocatedError(("board_clearance_range_m",), f"{self.board_clearance_range_m:g} m would put the board "
                               f"on the book (board_clearance_m = {self.board_clearance_m:g} m)")
        return self


class ObjectConfig(_Model):
    """The textured book, standing upright in a holder on the table with its cover facing the robot."""

    size_m: tuple[PosFloat, PosFloat, PosFloat] = Field((0.03, 0.15, 0.21), description="thickness, width, height")
    texture: Texture = Field("astronaut", description="scikit-image photo name (COVER_PHOTOS in sdlrun/choices.py) or "
                             "a PNG/JPEG/BMP/TIFF/WebP file")
    position_m: Vec3 = Field((0.55, 0.0, 0.0), description="holder centre: base-frame x, y; z above the table top")
    yaw_deg: float = Field(0.0, description="about the vertical; 0: cover faces the robot base")
    mass_kg: PosFloat = Field(0.45, description="book mass (kg)")
    friction: PosFloat = Field(1.0, description="lateral friction coefficient of book and finger pads")
    distractors: list[DistractorConfig] = Field([], description="other objects on the table (task: grasp)")
    shelf: ShelfConfig | None = Field(None, description="task: grasp: the holder stands in a shelf compartment "
                                      "(null: on the open table)")


_FT0 = FT_PROFILES[SensorProfile.IDEAL]  # the schema defaults of ``sensor`` are the ideal profile
_DEPTH0 = DEPTH_PROFILES[DepthProfile.IDEAL]


def _from_profile(data, table: dict, enum):
    """Before validation: every field the mapping leaves out takes the chosen profile's value."""
    if not isinstance(data, dict):
        return data
    try:
        profile = enum(data.get("profile", next(iter(table))))
    except ValueError:
        return data  # the profile field reports it
    return {**table[profile], **{k: v for k, v in data.items() if v is not None}}


class DepthConfig(_Model):
    """Depth errors of the RGB-D camera: a profile's figures (docs/sensors.md); any field given here
    overrides the profile. σ_z(z) = z² · subpixel / (focal_px · baseline_m)."""

    profile: DepthProfile = Field(DepthProfile.IDEAL, description="ideal: the renderer's exact z-depth")
    baseline_m: NonNegFloat = Field(_DEPTH0["baseline_m"], description="stereo baseline (0: no depth noise)")
    subpixel: NonNegFloat = Field(_DEPTH0["subpixel"], description="RMS disparity error (px)")
    focal_px: PosFloat = Field(_DEPTH0["focal_px"], description="focal length of the depth imager (px)")
    min_z_m: NonNegFloat = Field(_DEPTH0["min_z_m"], description="nearer than this: no depth")
    edge_invalid_px: int = Field(_DEPTH0["edge_invalid_px"], ge=0, le=20,
                                 description="invalid band (px) along depth discontinuities")
    edge_jump_m: PosFloat = Field(_DEPTH0["edge_jump_m"],
                                  description="a neighbour this much farther or nearer makes a discontinuity")
    dark_threshold: int = Field(_DEPTH0["dark_threshold"], ge=0, le=256,
                                description="grey level below which a pixel has no depth (IR-dark patches; 0: none)")
    specular_threshold: int = Field(_DEPTH0["specular_threshold"], ge=0, le=256,
                                    description="grey level above which a pixel has no depth (specular patches; 256: "
                                    "none)")

    @model_validator(mode="before")
    @classmethod
    def _profile(cls, data):
        return _from_profile(data, DEPTH_PROFILES, DepthProfile)


class CameraConfig(_Model):
    """RGB-D camera, eye-in-hand (on tool0) or fixed in the world. ``task: grasp`` first moves the
    eye-in-hand camera to the observation pose: at ``observe_eye_m`` looking at ``observe_target_m``."""

    mount: CameraMount = Field(
        CameraMount.EYE_IN_HAND, description="eye_in_hand (on tool0, moves with the arm) or world (fixed)")
    observe_eye_m: Vec3 = Field((0.20, 0.10, 0.55), description="observation pose: camera position, base frame")
    observe_target_m: Vec3 = Field((0.535, 0.0, 0.36), description="observation pose: point looked at, base frame")
    offset_xyz_m: Vec3 = Field((0.0, -0.07, 0.03), description="eye_in_hand: T_tool0_cam translation")
    offset_rpy_deg: Vec3 = Field(
        (0.0, 0.0, 0.0), description="eye_in_hand: camera orientation on tool0, roll-pitch-yaw (deg)")
    world_xyz_m: Vec3 = Field((0.0, 0.0, 1.0), description="fixed: T_world_cam translation")
    world_rpy_deg: Vec3 = Field((0.0, 0.0, 0.0), description="world mount: camera orientation, roll-pitch-yaw (deg)")
    width: int = Field(640, ge=16, le=4096, description="image width (px)")
    height: int = Field(480, ge=16, le=4096, description="image height (px)")
    fov_v_deg: float = Field(42.0, gt=1.0, lt=170.0, description="vertical field of view (deg)")
    near_m: PosFloat = Field(0.05, description="near clipping plane (m)")
    far_m: PosFloat = Field(3.0, description="far clipping plane: farther has no depth (m)")
    depth_noise_std_m: NonNegFloat = Field(0.0, description="extra Gaussian depth noise, on top of depth")
    pixel_noise_std: NonNegFloat = Field(0.0, description="Gaussian noise on each colour channel (0..255)")
    depth: DepthConfig = DepthConfig()
    renderer: RendererName = Field(engines.DEFAULT_RENDERER, description="evaluate-vision's renderer: tiny (PyBullet's "
                                                "TinyRenderer, CPU) or mujoco (MuJoCo through EGL on the CPU; "
                                                "sdlrun[mujoco]); docs/vision.md, docs/engines.md")

    @model_validator(mode="after")
    def _near_far(self) -> CameraConfig:
        if self.far_m <= self.near_m:
            raise ValueError(f"far_m ({self.far_m}) must exceed near_m ({self.near_m})")
        return self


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


class PlannerConfig(_Model):
    """OMPL planner in the UR5e joint space (URDF limits), observation pose → pre-grasp."""

    algorithm: PlannerAlgorithm = Field(PlannerAlgorithm.RRT_STAR, description="rrt_star (the paper's), rrt_connect, "
                                        "bit_star or informed_rrt_star (OMPL)")
    max_iterations: int = Field(
        5000, ge=1, le=10_000_000, description="planner iterations to find a solution (deterministic budget)")
    refine_iterations: int = Field(
        0, ge=0, le=10_000_000, description="rrt_star: iterations spent improving the first solution (0: "
                                   "measured without effect on these scenes, benchmarks/bench_plan.py)")
    time_limit_s: PosFloat = Field(5.0, le=3600.0, description="wall-clock cap on one plan")
    range_rad: PosFloat = Field(1.0, description="maximum extension of one tree step (rad, joint space)")
    goal_bias: float = Field(0.2, ge=0.0, le=1.0, description="probability of sampling the goal")
    check_resolution_rad: PosFloat = Field(0.01, description="motion-check step (L2, rad)")
    recheck_resolution_rad: PosFloat = Field(0.005, description="final re-check of a returned path against the "
                                             "true-size obstacles (max-norm step, rad)")
    joint_window_rad: PosFloat = Field(1.0, description="bounds: start/goal box widened by this, within the URDF "
                                       "limits")
    collision_margin_m: NonNegFloat = Field(0.01, description="robot-obstacle clearance required by the planner")
    singular_floor: NonNegFloat = Field(0.0, le=1.0, description="states whose TCP Jacobian has its smallest "
                                        "singular value below this are invalid, as if in collision (capped by the "
                                        "plan's start and goal; sdlrun/planning/singularity.py; 0: off)")
    simplify: bool = Field(True, description="shorten the path (OMPL simplifyMax) before time parameterisation")
    straight_line_first: bool = Field(True, description="try the straight joint-space segment (checked like a "
                                      "planner motion, then re-checked) before any search; RRT* runs only when "
                                      "it is blocked")
    velocity_scale: float = Field(0.25, gt=0.0, le=1.0, description="of robot.joint_velocity_limits_rad_s")
    acceleration_rad_s2: PosFloat = Field(1.5, description="joint acceleration limit of the time parameterisation")
    timing: TimingMethod = Field(TimingMethod.TOPPRA, description="toppra: time-optimal along a spline through the "
                                 "waypoints (re-checked; the trapezoid when it collides); trapezoid: per segment, at "
                                 "rest at every waypoint (sdlrun/planning/timing.py)")
    max_replans: int = Field(2, ge=0, le=100, description="controller.on_release: replan")
    attempts: int = Field(2, ge=1, le=10, description="fresh seeded searches when one fails; time_limit_s is shared")
    compare: list[PlannerAlgorithm] = Field([], max_length=8, description="also run each of these OMPL planners on "
                                            "every planning problem of a trial (same scene, start, goal, seed, "
                                            "budget; no straight line first): planner.log and planners.csv hold "
                                            "them all, the configured planner is executed")

    @field_validator("compare")
    @classmethod
    def _unique(cls, v):
        seen = [a for i, a in enumerate(v) if a in v[:i]]
        if seen:
            raise ValueError(f"{seen[0]} is listed twice")
        return v


class GraspConfig(_Model):
    """``task: grasp``: vertical top grasp across the book's thickness (see docs/grasp.md)."""

    pregrasp_offset_m: PosFloat = Field(0.08, description="pre-grasp TCP above the grasp, along the cover's up axis")
    depth_m: PosFloat = Field(0.02, description="grasp TCP below the detected top edge")
    approach_speed_m_s: PosFloat = Field(0.05, description="descent speed from the pre-grasp (m/s)")
    close_s: PosFloat = Field(0.6, description="time given to close the fingers (s)")
    lift_m: PosFloat = Field(0.10, description="lift height after the close (m)")
    lift_s: PosFloat = Field(1.5, description="duration of the lift (s)")
    hold_s: PosFloat = Field(1.0, description="the lifted book is held this long before the judgement (s)")
    success_lift_m: PosFloat = Field(0.05, description="grasp_success: book raised at least this much")
    recovery_tolerance_m: PosFloat = Field(0.005, description="approach starts when |x - x_d| is below this")
    recovery_timeout_s: PosFloat = Field(
        8.0, le=600.0, description="recover phase: give up (grasp_failed) after this (s)")
    release_threshold_N: PosFloat = Field(1.0, description="|F_meas| below this for release_hold_s: released")
    push_threshold_N: PosFloat = Field(3.0, description="|F_meas| above this: a push has started")
    release_hold_s: PosFloat = Field(0.2, description="the release/recovery condition must hold this long (s)")
    contact_stop_N: PosFloat = Field(150.0, description="protective-stop force during the descent, close, lift and "
                                     "hold, where contact is expected (controller.protective_stop_N elsewhere)")
    contact_force_N: PosFloat = Field(6.0, description="descent: a force this large against the motion, within "
                                      "contact_window_m of the grasp, is contact: the descent stops and the grasp "
                                      "closes there")
    contact_window_m: PosFloat = Field(0.03, description="contact further than this above the grasp is an "
                                       "unexpected collision (protective_stop)")
    refine_from_depth: bool = Field(True, description="correct the grasp height from the cover's top edge found in "
                                    "the depth image (docs/grasp.md)")
    monitor_filter_hz: PosFloat = Field(5.0, description="push/release/recovery decisions use the measured force "
                                        "low-passed once more at this cutoff (sensor noise is no push)")


class IKConfig(_Model):
    """Damped-least-squares IK (several seeds, nearest solution)."""

    damping: PosFloat = Field(0.05, description="DLS damping lambda")
    tolerance_m: PosFloat = Field(1e-4, description="position tolerance of a solution (m)")
    tolerance_rad: PosFloat = Field(1e-3, description="orientation tolerance of a solution (rad)")
    max_iterations: int = Field(200, ge=1, le=100_000, description="DLS iterations per seed")
    restarts: int = Field(
        8, ge=0, le=1000, description="DLS seeds after the current configuration (uniform within the limits)")
    max_step_rad: PosFloat = Field(0.5, description="an iteration's step is shortened to this norm (rad)")


class AdmittanceConfig(_Model):
    """Diagonal target dynamics of eq10: M_d Δẍ + B_d Δẋ + K_d Δx = F_ext (per translational axis)."""

    M_d: Gain = Field(5.0, description="kg (eq14: > 0)", json_schema_extra=_schema_numbers(exclusiveMinimum=0))
    B_d: Gain = Field(50.0, description="N s/m (eq14: > 0)", json_schema_extra=_schema_numbers(exclusiveMinimum=0))
    K_d: Gain = Field(100.0, description="N/m (eq14: >= 0)", json_schema_extra=_schema_numbers(minimum=0))
    discretisation: Discretisation = Field(
        Discretisation.ZOH, description="zoh (exact zero-order hold) or semi_implicit (symplectic Euler)")

    @field_validator("M_d", "B_d", "K_d")
    @classmethod
    def _eq14(cls, v: Gain, info) -> Gain:
        why = eq14_violation(info.field_name, v)
        if why:
            raise ValueError(why)
        return v

    def gains(self) -> AdmittanceGains:
        """The one place the target dynamics are built (settings, reports and the stability check call it)."""
        return AdmittanceGains.from_diagonal(self.M_d, self.B_d, self.K_d)


class PIDConfig(_Model):
    """Joint-velocity PID of eq_1/eq_2, scaled by the joint-space inertia M(q) (units 1/s, 1/s^2, 1)."""

    kp: NonNegFloat = Field(300.0, description="proportional gain on the joint-velocity error (1/s; times M(q))")
    ki: NonNegFloat = Field(22500.0, description="integral gain (1/s²; times M(q))")
    kd: NonNegFloat = Field(0.0, description="derivative gain (dimensionless; times M(q))")


class StabilityGuardConfig(_Model):
    """The online stability guard: a growing or sustained oscillation of the measured force ends the
    trial as ``unstable`` before the force limit (sdlrun/core/oscillation.py)."""

    enabled: bool = Field(True, description="watch the measured force where the admittance is live")
    amplitude_N: PosFloat = Field(
        5.0, le=1000.0, description="an oscillation counts from this half-cycle amplitude (N; above sensor noise)")
    min_frequency_hz: PosFloat = Field(
        5.0, le=1000.0, description="only oscillations faster than this count (a push and the target's own "
        "response are slower; Hz)")


class VirtualWallConfig(_Model):
    """A virtual wall on the admittance displacement along a planned path (task: grasp's transit): a
    push yields the tool up to where the arm would reach what the planning scene knows, not into it
    (sdlrun/core/virtual_wall.py; docs/admittance.md)."""

    enabled: bool = Field(False, description="bound the compliance by the known obstacles during the transit")
    range_m: PosFloat = Field(0.2, le=2.0, description="the largest bound looked for along each direction (m)")
    step_m: PosFloat = Field(0.01, le=0.2, description="the bound's resolution (m; rounded down)")
    sample_s: PosFloat = Field(0.1, le=10.0, description="bounds computed every this much of the path (s)")
    stiffness_N_m: PosFloat = Field(3000.0, le=1.0e6, description="the wall's spring on the admittance (N/m)")
    damping_Ns_m: NonNegFloat = Field(200.0, le=1.0e5, description="the wall's damper on the admittance (N s/m)")
    singular_floor: NonNegFloat = Field(0.02, le=1.0, description="a bound also stops where the yielded arm's TCP "
                                        "Jacobian would have its smallest singular value below this (or below the "
                                        "path's own, when that is smaller): the arm does not yield into a "
                                        "singularity (0: off)")


class ControllerConfig(_Model):
    """Admittance + DLS + joint PID loop (see docs/admittance.md)."""

    rate_hz: float = Field(500.0, ge=10.0, le=10_000.0, description="control rate (UR5e: 500 Hz)")
    mode: ControlMode = Field(ControlMode.PID,
                              description="ideal: velocity reference sent to the engine's velocity "
                              "servo (PyBullet VELOCITY_CONTROL; MuJoCo: docs/engines.md)")
    admittance: AdmittanceConfig = AdmittanceConfig()
    enabled: bool = Field(True, description="false: stiff baseline, the joint loop holds the plan")
    task_gain_1_s: PosFloat = Field(30.0, description="K_task of the Cartesian feedback term")
    dls_damping: PosFloat = Field(0.01, description="DLS damping lambda_0 of the velocity mapping")
    dls_damping_max: NonNegFloat = Field(0.1, description="extra damping lambda_max added as the manipulability "
                                         "falls below manipulability_threshold")
    manipulability_threshold: NonNegFloat = Field(
        0.01, description="below this manipulability the DLS damping grows to dls_damping_max")
    pid: PIDConfig = PIDConfig()
    on_release: OnRelease = Field(OnRelease.RESUME, description="task: grasp, after a push")
    force_filter_hz: PosFloat = Field(
        40.0, description="cutoff of the first-order low-pass on the compensated wrist force (Hz)")
    force_deadband_N: NonNegFloat = Field(
        0.0, description="the filtered force vector is shrunk by this (zero inside): N")
    latency_s: NonNegFloat = Field(0.0, le=0.5, description="actuation latency: a torque acts this long after "
                                   "it was computed (rounded to control periods)")
    protective_stop_N: PosFloat = Field(
        60.0, description="measured force above this stops the arm in free motion (look, transit, recover; N)")
    limit_violation_s: PosFloat = Field(0.1, description="a joint limit held this long stops the arm")
    settle_s: PosFloat = Field(
        0.8, le=60.0, description="before execution: hold the start pose with the admittance off")
    tare_s: PosFloat = Field(0.5, description="the force sensor is tared over the last tare_s of the settle phase "
                             "(the offset's error is sigma/sqrt(n) of the sensor's noise)")
    stability_guard: StabilityGuardConfig = StabilityGuardConfig()
    virtual_wall: VirtualWallConfig = VirtualWallConfig()

    @model_validator(mode="after")
    def _tare_in_settle(self) -> ControllerConfig:
        if self.tare_s > self.settle_s:
            raise LocatedError(("tare_s",), f"tare_s ({self.tare_s:g} s) must fit in settle_s ({self.settle_s:g} s)")
        return self


class SensorConfig(_Model):
    """Wrist force/torque sensor: a profile's published figures (docs/sensors.md); any field given
    here overrides the profile. Errors act on the reading in the sensor frame, before the
    controller's compensation, tare and low-pass."""

    profile: SensorProfile = Field(SensorProfile.IDEAL, description="ideal: the simulator's exact reading")
    noise_std_N: NonNeg3 = Field(_FT0["noise_std_N"], description="white noise sigma per axis and sample")
    bias_N: NonNeg3 = Field(_FT0["bias_N"], description="per-trial constant bias, drawn uniformly within +-this per "
                            "axis (removed by the tare)")
    drift_N_s: NonNegFloat = Field(_FT0["drift_N_s"], description="drift rate along a per-trial random direction "
                                   "(after the tare)")
    rate_hz: PosFloat = Field(
        _FT0["rate_hz"], le=1_000_000.0, description="sample rate; readings are held between samples")
    latency_s: NonNegFloat = Field(_FT0["latency_s"], le=0.5, description="reading delay (rounded to control periods)")
    quantum_N: NonNegFloat = Field(_FT0["quantum_N"], description="resolution: readings rounded to multiples (0: none)")
    range_N: Pos3 = Field(_FT0["range_N"], description="saturation per axis")

    @model_validator(mode="before")
    @classmethod
    def _profile(cls, data):
        return _from_profile(data, FT_PROFILES, SensorProfile)


class ForcePulse(_Model):
    """A force applied to the tool: direction (unit vector or axis string such as '-y')."""

    direction: str | Vec3 = Field(..., description="axis string ('-y'), unit vector, or 'random_horizontal' (drawn "
                                  "per trial)",
                                  json_schema_extra=_schema_strings(r"^\s*([+-]?[xyzXYZ]|random_horizontal)\s*$"))
    magnitude_N: PosRange = Field(..., description="N, or [low, high] drawn per trial")
    start_s: NonNegRange = Field(..., description="s, or [low, high] drawn per trial")
    duration_s: PosFloat = Field(..., description="pulse length (s)")
    shape: PulseShape = Field(PulseShape.RAMP, description="step, ramp (rise and fall over ramp_s) or half_sine")
    ramp_s: NonNegFloat = Field(0.05, description="rise and fall time of a ramp pulse")
    phase: ForcePhase | None = Field(None, description="task: grasp: start_s counts from this phase's first start "
                                     "(null: from the execution start)")

    @field_validator("direction")
    @classmethod
    def _unit(cls, v: str | Vec3) -> str | Vec3:
        if isinstance(v, str) and v.strip().lower() == RANDOM_HORIZONTAL:
            return RANDOM_HORIZONTAL
        return unit_direction(v)

    @model_validator(mode="after")
    def _ramp_fits(self) -> ForcePulse:
        if self.shape is PulseShape.RAMP and 2 * self.ramp_s > self.duration_s:
            raise ValueError(f"ramp_s ({self.ramp_s}) twice must fit in duration_s ({self.duration_s})")
        for name in ("magnitude_N", "start_s"):
            v = getattr(self, name)
            if isinstance(v, tuple) and v[0] > v[1]:
                raise LocatedError((name,), f"low {v[0]} exceeds high {v[1]}")
        return self

    @property
    def randomised(self) -> bool:
        """Drawn per trial (a range or a random direction)."""
        return self.direction == RANDOM_HORIZONTAL or isinstance(self.magnitude_N, tuple) or \
            isinstance(self.start_s, tuple)

    @property
    def end_s(self) -> float:
        """The latest end (with the latest start of a range)."""
        start = self.start_s[1] if isinstance(self.start_s, tuple) else self.start_s
        return start + self.duration_s


class SimConfig(_Model):
    """The physics engine and its stepping."""

    engine: EngineName = Field(engines.DEFAULT_ENGINE, description="physics engine: pybullet or mujoco (every task, no "
                           "viewer; pip install 'sdlrun[mujoco]'); docs/engines.md")
    dt_s: float = Field(0.002, ge=1e-5, le=0.05, description="physics step (s); 1/dt_s must be a multiple of rate_hz")
    max_duration_s: PosFloat = Field(10.0, le=3600.0, description="simulated time of a trial after the settle phase "
                                     "(s; every task stops there)")
    trial_timeout_s: PosFloat = Field(900.0, le=86_400.0, description="wall-clock guard of one trial (s): past it the "
                                      "trial ends as error, reason 'timeout: ...'")
    gui: bool = Field(False, description="open the PyBullet GUI (needs a display; pybullet only)")
    solver_iterations: int = Field(50, ge=1, le=10_000, description="PyBullet constraint-solver iterations per step")


class HoldConfig(_Model):
    """``task: hold``: the nominal pose is the start pose, optionally moved along a straight line."""

    move_m: Vec3 = Field((0.0, 0.0, 0.0), description="nominal displacement, base frame (min-jerk)")
    move_start_s: NonNegFloat = Field(0.0, description="start of the optional straight nominal move (s)")
    move_duration_s: PosFloat = Field(1.0, description="its duration (min-jerk; s)")


class ContactConfig(_Model):
    """``task: contact``: from the start pose the tool's ball probe moves (min-jerk, admittance live)
    to a reference ``depth_m`` beyond a compliant surface ``gap_m`` away, presses there, and moves
    back. The surface is a PyBullet soft contact (docs/contact.md)."""

    surface: ContactSurface = Field(ContactSurface.TABLE, description="table: a pad under the tool (normal +z); "
                                    "wall: a wall ahead of it (normal -x)")
    stiffness_N_m: PosFloat = Field(5000.0, le=1.0e8, description="environment stiffness K_e (N/m)")
    damping_Ns_m: NonNegFloat = Field(10.0, le=1.0e6, description="environment damping D_e (N s/m)")
    friction: NonNegFloat = Field(0.5, le=10.0, description="lateral friction coefficient of the surface")
    gap_m: PosFloat = Field(0.04, le=0.3, description="the surface's distance from the probe at the start pose (m)")
    depth_m: PosFloat = Field(0.05, le=0.3, description="the reference lies this far beyond the surface (m)")
    probe_radius_m: PosFloat = Field(0.02, le=0.024, description="the ball probe at the TCP, between the open "
                                     "fingers: the only geometry that touches the surface (m)")
    approach_s: PosFloat = Field(1.5, le=60.0, description="the move to the reference (min-jerk; s)")
    press_s: PosFloat = Field(3.0, le=600.0, description="holding the reference in contact (s)")
    retract_s: PosFloat = Field(1.0, le=60.0, description="the move back to the start (min-jerk; s)")
    steady_window_s: PosFloat = Field(0.5, le=60.0, description="contact_force_N: the mean normal force over "
                                      "this last stretch of the press before its first push (s)")
    stop_N: PosFloat = Field(250.0, description="protective stop during the contact phases (N; the free-motion "
                             "limit controller.protective_stop_N would stop every stiff impact)")

    @model_validator(mode="after")
    def _window_fits(self) -> ContactConfig:
        if self.steady_window_s > self.press_s:
            raise LocatedError(("steady_window_s",), f"steady_window_s ({self.steady_window_s:g} s) must fit in "
                               f"press_s ({self.press_s:g} s)")
        return self

    @property
    def duration_s(self) -> float:
        return self.approach_s + self.press_s + self.retract_s


class MetricsConfig(_Model):
    """Windows and thresholds of the Table II metrics (definitions: docs/metrics.md)."""

    savgol_window_s: PosFloat = Field(0.05, le=10.0, description="Savitzky-Golay differentiator window")
    savgol_polyorder: int = Field(3, ge=3, le=7, description=">= 3 so that jerk is defined")
    recovery_band: float = Field(0.05, gt=0.0, lt=1.0, description="recovery: |x - x_d| within this share of its peak")
    settling_band: float = Field(0.02, gt=0.0, lt=1.0, description="settling: the same with this share")
    band_floor_m: NonNegFloat = Field(0.002, description="absolute floor of both bands")
    force_threshold_N: PosFloat = Field(0.5, description="pulse onset and release: applied force above this")
    noise_band_sigmas: NonNegFloat = Field(
        3.0, le=100.0, description="settling band at least this many σ of the filtered deviation at rest (before "
        "the push and over the final stretch: sensor noise and drift)")
    final_window_s: PosFloat = Field(
        2.0, le=60.0, description="settling's final value: the median deviation over this last stretch of the "
        "interaction window (s; at most the last third after the release), whose spread joins the rest's")



class HandModel(_Model):
    """One operator hand of the effort sweep: a spring-damper gripping the tool."""

    stiffness_N_m: PosFloat = Field(description="hand stiffness (N/m)")
    damping_Ns_m: NonNegFloat = Field(description="hand damping (N s/m)")


class EffortConfig(_Model):
    """Run-level human-effort study (effort_reduction_pct): a simulated operator's spring-damper hand,
    whose anchor walks along ``direction`` at ``hand_speed_m_s``, pulls the tool until it has moved
    ``pull_distance_m`` (or ``time_limit_s`` ends), with the admittance and with each baseline:
    free drive (K_d = 0), a high-damping admittance, and the stiff position servo (a bound)."""

    enabled: bool = Field(False, description="run the human-effort study after the trials (effort.csv)")
    pull_distance_m: PosFloat = Field(0.05, description="the operator pulls the tool this far (m)")
    direction: str | Vec3 = Field(
        (0.0, -1.0, 0.0), description="pull direction: axis string ('-y') or unit vector, base frame",
        json_schema_extra=_schema_strings(AXIS_PATTERN))
    hand_stiffness_N_m: PosFloat = Field(400.0, description="operator hand model: stiffness (N/m)")
    hand_damping_Ns_m: NonNegFloat = Field(20.0, description="operator hand model: damping (N s/m)")
    hand_speed_m_s: PosFloat = Field(0.1, description="speed of the hand's target (m/s)")
    force_limit_N: PosFloat = Field(30.0, description="the hand's force saturates here (a comfortable push)")
    time_limit_s: PosFloat = Field(
        4.0, description="safety cap on a pull (s); the stiff arm's figure is extrapolated past it")
    baseline: EffortBaseline = Field(
        EffortBaseline.HIGH_DAMPING, description="what effort_reduction_pct compares the admittance with: "
        "high_damping, free_drive, stop_and_guide (compliant) or stiff (the position servo: a bound, not a fair "
        "baseline)")
    high_damping_factor: float = Field(
        4.0, gt=1.0, le=100.0, description="the high-damping baseline: B_d times this, M_d and K_d as configured")
    guide_switch_s: PosFloat = Field(
        0.3, le=10.0, description="the stop-and-guide baseline: the arm holds (stiff) this long after the pull "
        "starts, then switches to hand guiding (free drive) (s)")
    hands: list[HandModel] = Field(
        default_factory=list, max_length=20, description="more hand models to pull with (the sweep over hands; "
        "the first row of effort.csv's each mode is the hand above, the headline's)")

    @field_validator("direction")
    @classmethod
    def _unit(cls, v: str | Vec3) -> Vec3:
        return unit_direction(v)


class SweepConfig(_Model):
    """A parameter study: every point is a sub-run (``points/pNNN``) with its own resolved config."""

    mode: SweepMode = Field(SweepMode.GRID, description="grid: every combination; zip: i-th values together")
    parameters: dict[str, list[float | int | bool | str | list[float]]] = Field(
        ..., min_length=1, description="config path -> values, e.g. controller.admittance.B_d: [20, 50, 80]")

    @model_validator(mode="after")
    def _shapes(self) -> SweepConfig:
        for k, v in self.parameters.items():
            if not v:
                raise LocatedError(("parameters", k), "needs at least one value")
        if self.mode is SweepMode.ZIP and len({len(v) for v in self.parameters.values()}) > 1:
            raise LocatedError(("parameters",), "zip needs the same number of values for every parameter")
        return self


class OutputConfig(_Model):
    """Where results go."""

    dir: str | None = Field(None, description="default results/<name>/<timestamp>")
    plots: PlotsMode = Field(PlotsMode.FIRST, description="per-trial figures: all trials, the first (trial 0), or none "
                             "(true/false mean all/none)")
    timeseries_format: TimeseriesFormat = Field(TimeseriesFormat.CSV, description="per-trial control log: csv, or "
                                                "parquet (pip install 'sdlrun[parquet]'; float32 but the clock)")
    mlflow_uri: str | None = Field(None, max_length=4096, description="log the run to MLflow at this tracking URI "
                                   "(e.g. sqlite:///mlruns.db; pip install 'sdlrun[mlflow]'); --mlflow overrides")
    camera_frames: bool = Field(False, description="grasp: keep every look's RGB-D frame in trials/NNNN/camera (the "
                                "recorded-frames format, ~1.7 MB a look; sdlrun export writes them as images)")

    @field_validator("plots", mode="before")
    @classmethod
    def _plots_bool(cls, v):
        return {True: PlotsMode.ALL, False: PlotsMode.NONE}.get(v, v) if isinstance(v, bool) else v


class Experiment(_Model):
    """One sdlrun experiment. ``task: hold`` holds the start pose (admittance check against theory);
    ``task: grasp`` runs vision, IK, RRT*, admittance execution and the grasp."""

    name: str = Field(..., min_length=1, max_length=100, pattern=r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$",
                      description="run name (results/<name>/...): letters, digits, _ . -, not starting with a dot")
    seed: int = Field(0, ge=0, le=2**32 - 1, description="run seed; trial seeds derive from (seed, trial id)")
    task: Task = Field(Task.GRASP, description="hold: admittance check; grasp: full pipeline; contact: press a "
                     "compliant surface (contact stability)")
    trials: TrialsConfig = TrialsConfig()
    robot: RobotConfig = RobotConfig()
    gripper: GripperConfig = GripperConfig()
    object: ObjectConfig = ObjectConfig()
    camera: CameraConfig = CameraConfig()
    vision: VisionConfig = VisionConfig()
    planner: PlannerConfig = PlannerConfig()
    ik: IKConfig = IKConfig()
    grasp: GraspConfig = GraspConfig()
    controller: ControllerConfig = ControllerConfig()
    sensor: SensorConfig = SensorConfig()
    forces: list[ForcePulse] = []
    sim: SimConfig = SimConfig()
    hold: HoldConfig = HoldConfig()
    contact: ContactConfig = ContactConfig()
    metrics: MetricsConfig = MetricsConfig()
    effort: EffortConfig = EffortConfig()
    sweep: SweepConfig | None = None
    output: OutputConfig = OutputConfig()

    @field_validator("forces")
    @classmethod
    def _pulses_sorted(cls, v: list[ForcePulse]) -> list[ForcePulse]:
        """Absolute pulses by start time, then phase-relative ones by phase order and start time."""
        order = {ph: i for i, ph in enumerate(ForcePhase, start=1)}
        return sorted(v, key=lambda p: (order.get(p.phase, 0), p.start_s if not isinstance(p.start_s, tuple)
                                        else p.start_s[0]))

    @model_validator(mode="after")
    def _cross_checks(self) -> Experiment:
        for i, p in enumerate(self.forces):
            if p.phase is not None and p.phase.task != self.task:
                raise LocatedError(("forces", i, "phase"), f"phase {p.phase} belongs to task: {p.phase.task}, not "
                                   f"task: {self.task}")
            if p.phase is None and p.end_s > self.sim.max_duration_s + 1e-9:
                raise LocatedError(
                    ("forces", i, "duration_s"),
                    f"pulse ends at {p.end_s:g} s, after sim.max_duration_s = {self.sim.max_duration_s:g} s",
                )
        if self.sim.gui and not engines.entry(self.sim.engine).gui:
            raise LocatedError(("sim", "gui"), f"sim.engine: {self.sim.engine} has no viewer here (run without "
                               "sim.gui)")
        if self.task is Task.CONTACT and self.contact.duration_s > self.sim.max_duration_s + 1e-9:
            raise LocatedError(("contact", "press_s"), f"approach_s + press_s + retract_s = {self.contact.duration_s:g}"
                               f" s exceeds sim.max_duration_s = {self.sim.max_duration_s:g} s")
        if self.hold.move_start_s + self.hold.move_duration_s > self.sim.max_duration_s + 1e-9:
            raise LocatedError(("hold", "move_duration_s"), "the nominal move ends after sim.max_duration_s")
        for key in ("image_scale", "fallback_scale"):
            scale = getattr(self.vision, key)
            if scale is not None and min(self.camera.width, self.camera.height) * scale < MIN_FEATURE_IMAGE_PX:
                raise LocatedError(("vision", key), f"{scale:g} of the {self.camera.width}x{self.camera.height} image "
                                   f"is under {MIN_FEATURE_IMAGE_PX} px on its short side")
        steps = 1.0 / (self.sim.dt_s * self.controller.rate_hz)
        if steps < 1.0 - 1e-9 or abs(steps - round(steps)) > 1e-6:
            raise LocatedError(
                ("sim", "dt_s"),
                f"physics rate 1/sim.dt_s = {1 / self.sim.dt_s:g} Hz must be an integer multiple of "
                f"controller.rate_hz = {self.controller.rate_hz:g} Hz"
            )
        ok, why = check_discrete_stability(
            self.controller.admittance.gains(),
            1.0 / self.controller.rate_hz,
            self.controller.admittance.discretisation,
            self.controller.task_gain_1_s,
        )
        if not ok:
            raise LocatedError(("controller", "rate_hz"), why)
        vw = self.controller.virtual_wall
        if vw.step_m > vw.range_m:
            raise LocatedError(("controller", "virtual_wall", "step_m"), f"step_m = {vw.step_m:g} m exceeds range_m = "
                               f"{vw.range_m:g} m (the bounds are searched in steps up to the range)")
        if vw.enabled:  # in contact with the wall the target is M_d, B_d + B_w, K_d + K_w
            g = self.controller.admittance.gains()
            walled = AdmittanceGains(g.M, g.B + vw.damping_Ns_m, g.K + vw.stiffness_N_m)
            ok, why = check_discrete_stability(walled, 1.0 / self.controller.rate_hz,
                                               self.controller.admittance.discretisation)
            if not ok:
                raise LocatedError(("controller", "virtual_wall", "stiffness_N_m"), f"against the wall: {why}")
        c = self.controller
        T = 1.0 / c.rate_hz
        delay = int(round(c.latency_s * c.rate_hz))
        if c.mode is ControlMode.PID:
            rho = joint_loop_radius(c.pid.kp, c.pid.ki, T, delay)
            if rho >= 1.0:
                raise LocatedError(("controller", "pid", "kp"), (
                    f"the joint velocity loop is unstable at {c.rate_hz:g} Hz with {delay} control period(s) of "
                    f"actuation latency (spectral radius {rho:.3f} >= 1; kp*T = {c.pid.kp * T:.2f}): lower kp and ki, "
                    "raise rate_hz or reduce controller.latency_s"))
        return self

    @property
    def physics_substeps(self) -> int:
        return int(round(1.0 / (self.sim.dt_s * self.controller.rate_hz)))
