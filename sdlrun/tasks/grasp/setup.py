"""Inputs of a grasp trial derived from the config: the randomised scene, the camera mount, the
observation pose, the planning scene (from the *detected* book, never from simulator truth)."""

from __future__ import annotations

import math

import numpy as np

from sdlrun.choices import CameraMount
from sdlrun.core.geometry.frames import inverse, rot_z, rpy_to_matrix, transform
from sdlrun.core.geometry.grasp import ShelfGeometry, book_centre_in_holder, holder_boxes, shelf_boxes
from sdlrun.experiment.schema import Experiment
from sdlrun.planning.scene import Box
from sdlrun.sim.protocol import WorldLike
from sdlrun.sim.spec import Light, look_at

#: the planner's model of the book is inflated by this much on every side (m)
BOOK_INFLATION_M = 0.005


def T_tool0_cam(exp: Experiment) -> np.ndarray:
    c = exp.camera
    return transform(rpy_to_matrix(*np.radians(c.offset_rpy_deg)), np.asarray(c.offset_xyz_m, float))


def T_base_cam(exp: Experiment, T_B_tool0: np.ndarray, world: WorldLike) -> np.ndarray:
    """Camera pose in the base frame: through the arm (eye-in-hand) or fixed in the world."""
    c = exp.camera
    if c.mount is CameraMount.EYE_IN_HAND:
        return T_B_tool0 @ T_tool0_cam(exp)
    T_W_cam = transform(rpy_to_matrix(*np.radians(c.world_rpy_deg)), np.asarray(c.world_xyz_m, float))
    return inverse(world.T_W_B) @ T_W_cam


def observation_tool0(exp: Experiment, eye_m=None, target_m=None) -> np.ndarray:
    """T_B_tool0 that puts the eye-in-hand camera at ``eye_m`` looking at ``target_m`` (default the
    configured observation pose ``camera.observe_*``)."""
    c = exp.camera
    eye = np.asarray(c.observe_eye_m if eye_m is None else eye_m, float)
    target = np.asarray(c.observe_target_m if target_m is None else target_m, float)
    return look_at(eye, target) @ inverse(T_tool0_cam(exp))


def viewpoints(exp: Experiment) -> list[tuple[tuple, tuple]]:
    """The observation poses tried in order: the configured one, then ``vision.retry_viewpoints``."""
    c = exp.camera
    return [(c.observe_eye_m, c.observe_target_m)] + [(v.eye_m, v.target_m) for v in exp.vision.retry_viewpoints]


def sample_light(exp: Experiment, rng: np.random.Generator) -> Light | None:
    """The trial's light (direction, ambient, diffuse), or None for the renderer's default light."""
    t = exp.trials
    if t.light_ambient_range is None:
        return None
    direction = tuple(float(v) for v in rng.normal(size=3) * [1.0, 1.0, 0.3] + [0.0, 0.0, 1.0])
    return Light(direction, float(rng.uniform(*t.light_ambient_range)), float(rng.uniform(*t.light_diffuse_range)))


def placement_region(exp: Experiment, world: WorldLike, margin_m: float) -> Box:
    """Where the book may stand (the holder's placement range, book height, plus ``margin_m``): a
    keep-out box for camera moves made before the book has been found."""
    o, t = exp.object, exp.trials
    reach = float(np.hypot(o.size_m[0], o.size_m[1])) / 2 + 0.03  # the holder's footprint, any yaw
    half_xy = np.asarray(t.object_position_range_m[:2], float) + reach + margin_m
    table_z = float((inverse(world.T_W_B) @ np.array([0.0, 0.0, world.table_top_z_world_m, 1.0]))[2])
    height = o.size_m[2] + 0.02 + margin_m
    centre = np.array([o.position_m[0], o.position_m[1], table_z + o.position_m[2] + height / 2])
    return Box("placement_region", (float(half_xy[0]), float(half_xy[1]), height / 2),
               transform(np.eye(3), centre))


def sample_docking(exp: Experiment, rng: np.random.Generator) -> np.ndarray:
    """T_dock (4, 4), base frame: where the bench stands relative to where the robot's map puts it
    after docking, ± ``trials.docking_error_m`` (x, y) and ± ``docking_error_deg`` about the base's
    vertical; identity (and no draw: the trial's other draws unchanged) when both are zero."""
    t = exp.trials
    if not any(t.docking_error_m) and t.docking_error_deg == 0:
        return np.eye(4)
    dx, dy = rng.uniform(-1.0, 1.0, 2) * np.asarray(t.docking_error_m, float)
    yaw = math.radians(rng.uniform(-1.0, 1.0) * t.docking_error_deg)
    return transform(rot_z(yaw), np.array([dx, dy, 0.0]))


def shelf_fixtures(exp: Experiment, T_B_holder: np.ndarray, rng: np.random.Generator) -> list[Box]:
    """The shelf compartment's boxes at the holder (base frame), its board height drawn within
    ``board_clearance_range_m``; [] without ``object.shelf``."""
    s = exp.object.shelf
    if s is None:
        return []
    clearance = s.board_clearance_m + (rng.uniform(-1.0, 1.0) * s.board_clearance_range_m
                                       if s.board_clearance_range_m > 0 else 0.0)
    geo = ShelfGeometry(s.side_gap_m, s.back_gap_m, clearance, s.depth_m, s.thickness_m)
    return [Box(name, tuple(float(h) for h in half), T_B_holder @ transform(np.eye(3), centre))
            for name, half, centre in shelf_boxes(tuple(exp.object.size_m), geo)]


def sample_holder(exp: Experiment, world: WorldLike, rng: np.random.Generator, T_dock: np.ndarray | None = None
                  ) -> np.ndarray:
    """T_B_holder: object.position_m (x, y in the base frame; z above the table top) plus a uniform
    offset within trials.object_position_range_m, yaw object.yaw_deg ± trials.object_yaw_range_deg;
    then moved by the docking error ``T_dock`` (:func:`sample_docking`)."""
    o, t = exp.object, exp.trials
    pos = np.asarray(o.position_m, float) + rng.uniform(-1.0, 1.0, 3) * np.asarray(t.object_position_range_m)
    yaw = math.radians(o.yaw_deg + rng.uniform(-1.0, 1.0) * t.object_yaw_range_deg)
    T_W_holder = transform(rot_z(yaw), np.zeros(3))
    p_w = world.T_W_B[:3, :3] @ np.array([pos[0], pos[1], 0.0]) + world.T_W_B[:3, 3]
    T_W_holder[:3, 3] = [p_w[0], p_w[1], world.table_top_z_world_m + pos[2]]
    T_W_holder[:3, :3] = world.R_W_B @ T_W_holder[:3, :3]
    T_B_holder = inverse(world.T_W_B) @ T_W_holder
    return T_B_holder if T_dock is None else T_dock @ T_B_holder


def known_boxes(world: WorldLike, distractors, fixtures=()) -> list[Box]:
    """What the robot knows before it looks: the static world (mount, floor, table), the fixtures
    (the shelf) and the known distractors (the lab's map, registered to the bench after docking)."""
    T_B_W = inverse(world.T_W_B)
    boxes = [Box(name, tuple(half), T_B_W @ T) for name, half, T in world.static_boxes] + list(fixtures)
    return boxes + [Box(d.name, d.half_extents_m, d.T_B_obj) for d in distractors if d.known]


def scene_record(world: WorldLike, T_B_book: np.ndarray, size_m, distractors=(), fixtures=()) -> list[dict]:
    """The true scene for figures (``scene.json``): table, shelf, holder, book and distractors (those
    not in the map too) as boxes {name, half_m (3,), T_base (4, 4)}, base frame (the floor and the
    robot's mount left out)."""
    boxes = planning_boxes(world, T_B_book, size_m, distractors, inflation_m=0.0, fixtures=fixtures)
    boxes += [Box(d.name, d.half_extents_m, d.T_B_obj) for d in distractors if not d.known]
    return [{"name": b.name, "half_m": [float(h) for h in b.half_extents_m], "T_base": np.asarray(b.T_B_box).tolist()}
            for b in boxes if b.name not in ("floor", "mount")]


def planning_boxes(world: WorldLike, T_B_book: np.ndarray, size_m, distractors=(),
                   inflation_m: float = BOOK_INFLATION_M, fixtures=()) -> list[Box]:
    """The known boxes, plus the holder and the (inflated) book placed at the detected book pose."""
    boxes = known_boxes(world, distractors, fixtures)
    T_B_holder = T_B_book @ transform(np.eye(3), -book_centre_in_holder(size_m))
    for name, half, centre in holder_boxes(size_m):
        boxes.append(Box(name, tuple(half), T_B_holder @ transform(np.eye(3), centre)))
    boxes.append(Box("book", tuple(np.asarray(size_m) / 2 + inflation_m), T_B_book))
    return boxes
