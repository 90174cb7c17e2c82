"""The planning scene, engine-neutral: obstacle boxes in the robot base frame B and the collision
checks the planner asks of a scene (:class:`~sdlrun.sim.protocol.CollisionSceneLike`). The checks
come from an engine's kit through :func:`sdlrun.sim.engines.open_collision_scene` (PyBullet's:
:mod:`sdlrun.sim.bullet.planning_scene`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdlrun.sim.protocol import CollisionSceneLike as CollisionScene

__all__ = ["Box", "CollisionScene"]


@dataclass(frozen=True)
class Box:
    """An obstacle box: half extents (m) and pose T_B_box (4×4) in the base frame."""

    name: str
    half_extents_m: tuple[float, float, float]
    T_B_box: np.ndarray
