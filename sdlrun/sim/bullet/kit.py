"""The PyBullet kit: its world, the evaluate-vision scene drawn by TinyRenderer, and the planning
scene's collision checks (registered in :mod:`sdlrun.sim.engines` as ``pybullet``)."""

from __future__ import annotations

from sdlrun.sim.bullet.planning_scene import BulletCollisionScene
from sdlrun.sim.bullet.vision import VisionScene
from sdlrun.sim.bullet.world import World
from sdlrun.sim.engines import EngineKit

__all__ = ["KIT"]


def _vision_scene(size_m, yaw_rad, target_cover, distractor_cover, camera):
    return VisionScene(size_m, yaw_rad, target_cover, distractor_cover)


KIT = EngineKit(open_world=World, open_vision_scene=_vision_scene, open_collision_scene=BulletCollisionScene)
