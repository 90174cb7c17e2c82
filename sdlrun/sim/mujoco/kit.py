"""The MuJoCo kit: its world, the evaluate-vision scene rendered through EGL, and the render probe
(registered in :mod:`sdlrun.sim.engines` as ``mujoco``). Planning checks collisions in the
registry's planning engine (MuJoCo's kit has no planning scene of its own)."""

from __future__ import annotations

from sdlrun.sim.engines import EngineKit
from sdlrun.sim.mujoco.importer import mujoco as import_mujoco
from sdlrun.sim.mujoco.importer import rendering_problem
from sdlrun.sim.mujoco.vision import MujocoVisionScene
from sdlrun.sim.mujoco.world import MujocoWorld

__all__ = ["KIT"]

import_mujoco()  # ImportError here when the extra is missing: the registry says how to install it

KIT = EngineKit(open_world=MujocoWorld, open_vision_scene=MujocoVisionScene, rendering_problem=rendering_problem)
