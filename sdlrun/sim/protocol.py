"""The engine boundary: what the control loop, the tasks and the planning scene ask of a simulated
world. :class:`sdlrun.sim.bullet.world.World` (PyBullet) implements it; a second engine (MuJoCo) implements
the same members and nothing above ``sim/`` changes. A test checks that the PyBullet world has
every member.

Frames: world W (the engine's), robot base B (``T_W_B``, the base only yaws); positions in m,
angles in rad, forces in N, torques in N m. The wrist F/T reading is the engine's raw joint
reaction at the flange (force the parent exerts on the child, sensor frame) before any sensor model.
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np

from sdlrun.sim.spec import ArmReading, WorldSpec

__all__ = ["WorldLike"]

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
        """Add a compliant planar surface (:class:`sdlrun.sim.spec.SurfaceSpec`: a point and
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
        its cover (the −x face, :mod:`sdlrun.sim.bullet.book`); free when ``mass_kg`` > 0, else fixed."""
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
        """An RGB-D :class:`sdlrun.sim.spec.Frame` of a camera (:class:`~sdlrun.sim.spec.CameraSpec`)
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


@runtime_checkable
class VisionSceneLike(Protocol):
    """The ``evaluate-vision`` scene of one renderer: the target and a distractor book (the layout of
    :mod:`sdlrun.sim.spec`), an occluding bar, a camera (a context manager)."""

    T_W_book: np.ndarray  # (4, 4) the shown book in the world
    T_W_cover: np.ndarray  # (4, 4) its cover frame (sdlrun.sim.cover)

    def show(self, target: bool) -> None:
        """Put the target book (or, for a negative frame, the distractor) in place; park the other."""
        ...

    def occlude(self, width_m: float, offset_m: float) -> None:
        """A dark vertical bar of ``width_m`` in front of the cover, ``offset_m`` along its width axis."""
        ...

    def clear_occlusion(self) -> None: ...

    def render(self, spec, T_W_cam: np.ndarray, rng: np.random.Generator | None = None, light=None):
        """An RGB-D :class:`~sdlrun.sim.spec.Frame` from ``T_W_cam`` (OpenCV convention)."""
        ...

    def close(self) -> None: ...


@runtime_checkable
class CollisionSceneLike(Protocol):
    """The planning scene's collision checks, in the robot base frame B: the robot (from a URDF) and
    static obstacle boxes (:class:`sdlrun.planning.scene.Box`) grown by a margin; a context manager."""

    margin: float  # m: obstacles are grown by this on every side (outside ``exact()``)
    checks: int  # validity checks so far (planner statistics)
    guard: object  # an extra validity test of q, or None

    def set_q(self, q) -> None: ...

    def exact(self):
        """A context manager: within it, obstacles have their true size (no margin)."""
        ...

    def collisions(self, q) -> list[tuple[str, str, float]]:
        """Every penetrating (link, other, distance m) pair at q (empty: q is valid)."""
        ...

    def valid(self, q, guarded: bool = True) -> bool: ...

    def clearance_m(self, waypoints: np.ndarray, resolution_rad: float, max_m: float = 0.5) -> float: ...

    def first_invalid(self, waypoints: np.ndarray, resolution_rad: float) -> np.ndarray | None: ...

    def close(self) -> None: ...
