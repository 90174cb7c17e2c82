"""What every engine builds from and returns, with no engine imported: the world spec and one arm
reading, the camera (spec, light, frame, the sensor's effects on a rendered frame), the contact
task's compliant surface, and the layout of the ``evaluate-vision`` scene.

Frames: world W (the engine's), robot base B (``T_W_B``, the base only yaws); the camera in the
OpenCV convention (x right, y down, z forward). Positions in m, angles in rad unless the name says
``_deg``, forces in N.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdlrun.core.geometry.planar_pose import intrinsics
from sdlrun.core.sensors.depth_sensor import DepthSensorSpec, degrade_depth
from sdlrun.robot.description import GripperSpec

__all__ = ["BAR_HALF_THICKNESS_M", "BAR_HEIGHT_SHARE", "BAR_OFFSET_M", "BAR_RGBA", "BOOK_POSITION_W_M",
           "FINGER_CONTACT_GAP_M", "PARKED_POSITION_W_M", "SURFACE_HALF_THICKNESS_M", "ArmReading", "CameraSpec",
           "Frame", "Light", "SurfaceSpec", "WorldSpec", "look_at", "sensor_effects", "surface_box"]

#: a finger touches a body when their contact's distance is at most this (m; negative: penetration),
#: in every engine (``finger_contacts``)
FINGER_CONTACT_GAP_M = 5e-4


@dataclass(frozen=True)
class WorldSpec:
    """What to build (from the config by :func:`sdlrun.experiment.settings.sim.world_spec`). Distances in m,
    angles in rad."""

    dt_s: float  # physics step
    base_position_m: tuple[float, float, float]  # mobile base on the floor, world frame
    base_yaw_rad: float
    mount_height_m: float  # the base box the arm stands on
    start_joints_rad: tuple[float, ...]
    gripper: GripperSpec
    solver_iterations: int
    joint_friction_Nm: tuple[float, ...]  # (6,) Coulomb friction per arm joint (a velocity motor at rest)
    joint_damping_Nms: tuple[float, ...]  # (6,) viscous friction per arm joint
    gui: bool
    engine: str = "pybullet"  # a name in sdlrun.sim.engines: which kit builds this world


@dataclass
class ArmReading:
    """One batched read of the arm: q (rad), q̇ (rad/s), raw flange reaction [F; τ] in the joint frame."""

    q: np.ndarray
    qd: np.ndarray
    ft_raw: np.ndarray


# --- the camera ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class CameraSpec:
    """Image size (px), vertical field of view, clip planes and noise (from
    :func:`sdlrun.experiment.settings.sim.camera_spec`)."""

    width: int
    height: int
    fov_v_deg: float
    near_m: float
    far_m: float
    depth_noise_std_m: float  # extra Gaussian, per pixel
    pixel_noise_std: float  # Gaussian, per channel, in 0..255 units
    depth: DepthSensorSpec  # the depth camera's errors (profile)

    @property
    def K(self) -> np.ndarray:
        """Intrinsics (3, 3): f_y = (H/2)/tan(fov_v/2), f_x = f_y, c = (W/2, H/2)."""
        return intrinsics(self.width, self.height, self.fov_v_deg)


@dataclass(frozen=True)
class Light:
    """Lighting: direction (world, towards the light), ambient and diffuse coefficients."""

    direction: tuple[float, float, float]
    ambient: float
    diffuse: float


@dataclass
class Frame:
    """One RGB-D frame as the camera delivers it."""

    rgb: np.ndarray  # (H, W, 3) uint8
    depth_m: np.ndarray  # (H, W) float, z-depth in the camera frame
    segmentation: np.ndarray  # (H, W) int body ids (-1 background)
    K: np.ndarray  # (3, 3)
    T_W_cam: np.ndarray  # (4, 4)


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray = np.array([0.0, 0.0, 1.0])) -> np.ndarray:
    """T_W_cam (CV convention) of a camera at ``eye`` looking at ``target`` with ``up`` roughly up."""
    z = np.asarray(target, float) - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, np.asarray(up, float))  # image right; y = z × x points image-down
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, y, z])
    T[:3, 3] = eye
    return T


def sensor_effects(rgb: np.ndarray, depth: np.ndarray, spec: CameraSpec, rng: np.random.Generator | None
                   ) -> tuple[np.ndarray, np.ndarray]:
    """A rendered frame as the camera delivers it: the depth profile's errors, then extra depth noise
    (m) and pixel noise (0..255), each drawn from ``rng`` (None: exact). The same for every renderer."""
    if rng is not None and not spec.depth.ideal:
        gray = (rgb @ np.array([0.299, 0.587, 0.114])).astype(np.uint8)
        depth = degrade_depth(depth, gray, spec.depth, rng)
    if rng is not None and spec.depth_noise_std_m > 0:
        depth = depth + rng.normal(0.0, spec.depth_noise_std_m, depth.shape)
    if rng is not None and spec.pixel_noise_std > 0:
        rgb = np.clip(rgb + rng.normal(0.0, spec.pixel_noise_std, rgb.shape), 0, 255).astype(np.uint8)
    return rgb, depth


# --- the contact task's surface --------------------------------------------------------------------
SURFACE_HALF_THICKNESS_M = 0.05
_HALF_SPAN_M = 0.12


@dataclass(frozen=True)
class SurfaceSpec:
    """A compliant planar surface (from ``contact`` by :func:`sdlrun.experiment.settings.sim.surface_spec`)."""

    point_B_m: tuple[float, float, float]  # a point on its face, base frame
    normal_B: tuple[float, float, float]  # outward unit normal, base frame: +z (table) or -x (wall)
    stiffness_N_m: float  # K_e
    damping_Ns_m: float  # D_e
    friction: float  # lateral friction coefficient


def surface_box(T_W_B: np.ndarray, spec: SurfaceSpec) -> tuple[np.ndarray, np.ndarray, float]:
    """The surface's box in W: (half extents (3,) m, centre (3,) m, yaw about z (rad)), its face
    through ``point_B_m``, SURFACE_HALF_THICKNESS_M thick behind it, the base's yaw."""
    n_B = np.asarray(spec.normal_B, float)
    half = np.full(3, _HALF_SPAN_M)
    half[int(np.argmax(np.abs(n_B)))] = SURFACE_HALF_THICKNESS_M
    centre_B = np.asarray(spec.point_B_m, float) - SURFACE_HALF_THICKNESS_M * n_B
    yaw = float(np.arctan2(T_W_B[1, 0], T_W_B[0, 0]))
    return half, T_W_B[:3, :3] @ centre_B + T_W_B[:3, 3], yaw


# --- the evaluate-vision scene's layout (the same in every renderer) -------------------------------
#: where the shown book stands (m, world)
BOOK_POSITION_W_M = (0.8, 0.0, 0.5)
#: where the book not shown waits (m, world): 5 m to the side, out of view
PARKED_POSITION_W_M = (0.8, 5.0, 0.5)
#: the occluding bar: 2 cm in front of the cover, 1 cm thick, 1.2 × the cover's height, dark grey
BAR_OFFSET_M, BAR_HALF_THICKNESS_M, BAR_HEIGHT_SHARE, BAR_RGBA = 0.02, 0.005, 0.6, (0.25, 0.25, 0.28, 1.0)
