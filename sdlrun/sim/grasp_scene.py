"""The grasp scene in a simulated world (either engine, through its scene members): the holder and
the textured book on the table, the coupled parallel gripper, the book's pose.

Frames: T_W_* in the engine's world, T_B_* in the robot base frame (``world.T_W_B``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdlrun.core.geometry.frames import inverse, transform
from sdlrun.core.geometry.grasp import HolderGeometry, book_centre_in_holder, holder_boxes
from sdlrun.sim.protocol import WorldLike

HOLDER_RGBA = (0.45, 0.45, 0.5, 1.0)


@dataclass
class BookScene:
    book: int  # the engine's handle
    holder: list[int]
    T_W_holder: np.ndarray
    size_m: tuple[float, float, float]


def add_book_in_holder(world: WorldLike, T_W_holder: np.ndarray, size_m, template: np.ndarray, mass_kg: float,
                       friction: float, geometry: HolderGeometry = HolderGeometry()) -> BookScene:
    """Static holder boxes at T_W_holder (plate bottom on the table) and the dynamic book in it, the
    book and the fingers with sliding friction ``friction``."""
    ids = [world.add_box(half, T_W_holder @ transform(np.eye(3), centre), HOLDER_RGBA, "holder")
           for _, half, centre in holder_boxes(size_m, geometry)]
    T_W_book = T_W_holder @ transform(np.eye(3), book_centre_in_holder(size_m, geometry) + [0, 0, 5e-4])
    book = world.add_book(size_m, T_W_book, template, mass_kg, friction, "book")
    world.set_finger_friction(friction)
    return BookScene(book, ids, T_W_holder, tuple(size_m))


def book_pose_base(world: WorldLike, scene: BookScene) -> np.ndarray:
    return inverse(world.T_W_B) @ world.body_pose_world(scene.book)
