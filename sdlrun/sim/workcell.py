"""The static workcell every engine builds the same way: the mount box the arm stands on, a floor
and the table in front of the robot. One definition, so the PyBullet world, the MuJoCo world and
the planning scene (``World.static_boxes``) agree box for box.

Frames: world W; the base B at ``T_W_B`` (base position + mount height, base yaw). Sizes are half
extents in m; a box's pose is its centre and a yaw about world z.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdlrun.core.geometry.frames import rot_z, transform
from sdlrun.sim.spec import WorldSpec

__all__ = ["StaticBox", "static_boxes", "table_top_z_world_m"]

MOUNT_HALF_XY_M = (0.35, 0.3)
FLOOR_HALF_M = (3.0, 3.0, 0.02)  # a thin box, not a plane (a plane's AABB overlaps every link)
TABLE_HALF_M = (0.3, 0.5, 0.35)
TABLE_AHEAD_M = 0.75  # the table's centre along the base's x


@dataclass(frozen=True)
class StaticBox:
    """One static box: ``name``, half extents (m), centre in W (m), yaw about z (rad)."""

    name: str
    half_m: tuple[float, float, float]
    centre_W_m: np.ndarray
    yaw_rad: float = 0.0

    @property
    def T_W(self) -> np.ndarray:
        return transform(rot_z(self.yaw_rad) if self.yaw_rad else np.eye(3), self.centre_W_m)


def static_boxes(spec: WorldSpec, T_W_B: np.ndarray) -> list[StaticBox]:
    """Mount (when ``mount_height_m`` > 0), floor and table, in that order."""
    bx, by, bz = spec.base_position_m
    h = spec.mount_height_m
    out = []
    if h > 0:
        out.append(StaticBox("mount", (*MOUNT_HALF_XY_M, h / 2), np.array([bx, by, bz + h / 2])))
    out.append(StaticBox("floor", FLOOR_HALF_M, np.array([0.0, 0.0, -FLOOR_HALF_M[2]])))
    centre = T_W_B[:3, :3] @ np.array([TABLE_AHEAD_M, 0.0, 0.0]) + np.array([bx, by, TABLE_HALF_M[2]])
    out.append(StaticBox("table", TABLE_HALF_M, centre, spec.base_yaw_rad))
    return out


def table_top_z_world_m() -> float:
    """The table top's height in W (m): the table stands on the floor."""
    return 2 * TABLE_HALF_M[2]
