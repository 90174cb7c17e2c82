"""The engine boundary: what the control loop, the tasks and the planning scene ask of a simulated
world. :class:`sdlrun.sim.world.World` (PyBullet) implements it; a second engine (MuJoCo) implements
the same members and nothing above ``sim/`` changes. A test checks that the PyBullet world has
every member.

Frames: world W (the engine's), robot base B (``T_W_B``, the base only yaws); positions in m,
angles in rad, forces in N, torques in N m. The wrist F/T reading is the engine's raw joint
reaction at the flange (force the parent exerts on the child, sensor frame) before any sensor model.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np

from sdlrun.robot.description import GripperSpec

__all__ = ["FINGER_CONTACT_GAP_M", "ArmReading", "WorldLike", "WorldSpec"]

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
    engine: str = "pybullet"  # sdlrun.choices.Engine: which world implements this spec


@dataclass
class ArmReading:
    """One batched read of the arm: q (rad), q̇ (rad/s), raw flange reaction [F; τ] in the joint frame."""

    q: np.ndarray
    qd: np.ndarray
    ft_raw: np.ndarray


@runtime_checkable
class WorldLike(Protocol):
    """One simulated workcell: the UR5e with its gripper on a base, a table, scene bodies."""

    spec: WorldSpec
    urdf: Path  # the robot description the kinematic model (pinocchio) and planning scene load
    T_W_B: np.ndarray  # (4, 4) the robot base in the world
    R_W_B: np.ndarray  # (3, 3)
    table_top_z_world_m: float
    static_boxes: list  # (name, half extents (3,) m, T_W (4, 4)) of the static world, for planning and figures

    # --- state ---------------------------------------------------------------------------------
    def read_arm(self) -> ArmReading:
        """Joint angles q (6,) rad, velocities q̇ (6,) rad/s, the flange's raw F/T reading (6,)."""
        ...

    def tcp_pose_base(self) -> tuple[np.ndarray, np.ndarray]:
        """(p_B_tcp (3,) m, R_B_tcp (3, 3)) from the engine's own forward kinematics."""
        ...

    def reset_arm(self, q: np.ndarray) -> None:
        """Teleport the arm to q (rad), at rest."""
        ...

    # --- actuation (cleared by the engine after every step: re-send before each) ---------------
    def set_torque_mode(self) -> None: ...

    def command_torques(self, tau_Nm: np.ndarray) -> None: ...

    def command_velocities(self, qd_rad_s: np.ndarray, max_torque_Nm: np.ndarray) -> None: ...

    def apply_tcp_force_local(self, f_tcp_N: np.ndarray) -> None:
        """The person's push at the TCP (N, TCP axes) for the next physics step."""
        ...

    def hold_fingers(self, opening_m: float, force_N: float = 100.0) -> None:
        """Position-control the fingers to a total opening, force-limited (persists)."""
        ...

    # --- the contact task's compliant surface ---------------------------------------------------
    def add_surface(self, spec) -> None:
        """Add a compliant planar surface (:class:`sdlrun.sim.contact_surface.SurfaceSpec`: a point and
        outward normal in B, stiffness, damping, friction) that only the TCP's probe touches."""
        ...

    def surface_force_N(self) -> float:
        """The engine's normal contact force (N) between the tool and that surface after the last step."""
        ...

    # --- scene bodies (a handle is the engine's own id of the body) -------------------------------
    def add_box(self, half_m, T_W: np.ndarray, rgba=(0.55, 0.35, 0.2, 1.0), name: str = "") -> int:
        """A static box, half extents ``half_m`` (3,) m, centred at ``T_W`` (4, 4); its handle."""
        ...

    def add_book(self, size_m, T_W_book: np.ndarray, template: np.ndarray, mass_kg: float,
                 friction: float | None = None, name: str = "book") -> int:
        """The book (thickness, width, height in m; centre at ``T_W_book``) with the RGB ``template`` on
        its cover (the −x face, :mod:`sdlrun.sim.book`); free when ``mass_kg`` > 0, else fixed."""
        ...

    def body_pose_world(self, body: int) -> np.ndarray:
        """T_W_body (4, 4) of a scene body now."""
        ...

    # --- the gripper ---------------------------------------------------------------------------
    def set_finger_friction(self, friction: float) -> None: ...

    def couple_fingers(self) -> None:
        """Constrain q_left = q_right from now on."""
        ...

    def finger_contacts(self, body: int) -> tuple[int, int]:
        """Contact points (gap ≤ FINGER_CONTACT_GAP_M) of the left and right finger with a scene body
        after the last step."""
        ...

    # --- the eye-in-hand camera ----------------------------------------------------------------
    def render(self, spec, T_W_cam: np.ndarray, rng: np.random.Generator | None = None, light=None):
        """An RGB-D :class:`sdlrun.sim.camera.Frame` of a camera (:class:`~sdlrun.sim.camera.CameraSpec`)
        at ``T_W_cam`` (OpenCV convention), with the sensor's effects drawn from ``rng``."""
        ...

    # --- contacts ------------------------------------------------------------------------------
    def name_body(self, body: int, name: str) -> None:
        """Give a scene body a name for :meth:`touching` (the engine's own handle, ``body``)."""
        ...

    def touching(self) -> list[str]:
        """The names of the scene bodies the robot touches after the last step (sorted), e.g. to say
        what a protective stop ran into."""
        ...

    # --- time ----------------------------------------------------------------------------------
    def step(self) -> None:
        """Advance one physics step of ``spec.dt_s``."""
        ...

    def close(self) -> None: ...
