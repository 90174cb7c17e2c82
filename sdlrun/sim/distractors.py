"""Distractor objects on the table: another book (another cover), a box. Static bodies: the camera
sees them, the planner avoids the ``known`` ones, and a collision with one is a collision.

Placement: each distractor's centre is drawn uniformly within ±``position_range_m`` of
``position_m`` (base frame x, y, standing on the table top), its yaw within ±``yaw_range_deg``; a draw
closer than ``clearance_m`` to the target's holder footprint is redrawn (up to MAX_DRAWS times, then
the nominal position is used, deterministically). A distractor is on the table with ``probability``
(one uniform draw per distractor per trial, made first, so its presence does not shift the others').
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sdlrun.choices import DistractorKind
from sdlrun.core.geometry.frames import inverse, rot_z, transform
from sdlrun.sim.cover import cover_template
from sdlrun.sim.protocol import WorldLike

MAX_DRAWS = 50


@dataclass(frozen=True)
class PlacedDistractor:
    name: str
    half_extents_m: tuple[float, float, float]
    T_B_obj: np.ndarray  # (4, 4) centre, base frame
    body: int
    known: bool


def _footprint_gap(c_xy: np.ndarray, half_xy: float, holder_xy: np.ndarray, holder_half: float) -> float:
    """A conservative gap (m) between two footprints, as discs of their half diagonals."""
    return float(np.linalg.norm(c_xy - holder_xy)) - half_xy - holder_half


def add_static_box(world: WorldLike, half_m, T_B: np.ndarray, rgba=(0.55, 0.35, 0.2, 1.0), name: str = "") -> int:
    """A static box with half extents ``half_m`` at ``T_B`` (base frame), named ``name``; its handle."""
    return world.add_box(half_m, world.T_W_B @ T_B, rgba, name)


def place_distractors(world: WorldLike, cfgs, T_B_holder: np.ndarray, holder_half_m: float,
                      rng: np.random.Generator, T_dock: np.ndarray | None = None) -> list[PlacedDistractor]:
    """Add every configured distractor (in order, each drawn from ``rng``) to the world; ``T_dock``
    moves them with the bench (the docking error), after the clearance test in the map's frame."""
    out = []
    table_z_B = float((inverse(world.T_W_B) @ np.array([0.0, 0.0, world.table_top_z_world_m, 1.0]))[2])
    present = [rng.uniform() < c.probability for c in cfgs]
    for i, c in enumerate(cfgs):
        if not present[i]:
            continue
        half = np.asarray(c.size_m, float) / 2
        half_xy = float(np.hypot(half[0], half[1]))
        base, spread = np.asarray(c.position_m, float), np.asarray(c.position_range_m, float)
        xy, yaw = base, math.radians(c.yaw_deg)
        for _ in range(MAX_DRAWS):
            cand = base + rng.uniform(-1.0, 1.0, 2) * spread
            cand_yaw = math.radians(c.yaw_deg + rng.uniform(-1.0, 1.0) * c.yaw_range_deg)
            if _footprint_gap(cand, half_xy, T_B_holder[:2, 3], holder_half_m) >= c.clearance_m:
                xy, yaw = cand, cand_yaw
                break
        T_B = transform(rot_z(yaw), np.array([xy[0], xy[1], table_z_B + half[2]]))
        if T_dock is not None:
            T_B = T_dock @ T_B
        T_W = world.T_W_B @ T_B
        name = f"distractor{i}_{c.kind}"
        shown = name if c.known else f"{name} (not in the map)"
        if c.kind is DistractorKind.BOOK:
            body = world.add_book(tuple(c.size_m), T_W, cover_template(c.texture, c.size_m[1], c.size_m[2]),
                                  mass_kg=0.0, name=shown)
        else:
            body = add_static_box(world, half, T_B, name=shown)
        out.append(PlacedDistractor(name, tuple(half), T_B, body, c.known))
    return out
