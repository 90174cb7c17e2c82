"""The simulated world's sections (mirrors :mod:`sdlrun.experiment.settings.sim`): ``robot``,
``gripper``, ``object`` (with distractors and shelves), ``camera`` (with its depth errors) and ``sim``.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

import sdlrun.sim.engines as engines
from sdlrun.choices import (
    CameraMount,
    DepthProfile,
    DistractorKind,
)
from sdlrun.experiment.profiles import DEPTH_PROFILES
from sdlrun.experiment.sections.base import (
    EngineName,
    LocatedError,
    NonNeg6,
    NonNegFloat,
    PosFloat,
    RendererName,
    Vec3,
    _from_profile,
    _Model,
)
from sdlrun.experiment.sections.files import Texture
from sdlrun.robot import ur5e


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
    Geometry: sdlrun/core/geometry/grasp.py (shelf_boxes)."""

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


_DEPTH0 = DEPTH_PROFILES[DepthProfile.IDEAL]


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


