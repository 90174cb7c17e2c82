"""Grasp geometry for the upright book in its holder. numpy only.

Layout (why): the book stands upright in a holder (a base plate and two low walls, front and back,
a few mm clearance) with its cover facing the robot, as books stand on a lab shelf. The camera sees
the cover head-on, and a parallel gripper coming down vertically closes across the 30 mm thickness
at the top edge: the stroke (50 mm) leaves ±10 mm of placement tolerance, and the holder keeps the
book from toppling when a finger brushes it. (Lying flat, the gripper would have to pinch a 30 mm
edge off the table surface, with the table in the fingers' way.)

Frames: book frame O_book (x through the thickness, away from the cover; y across; z up; origin at
the centre), cover frame from vision (i = −y_book, j = +z_book, k = −x_book, origin at the cover
centre). Grasp tool frame (TCP): z_tool = −z_book (down), x_tool = ±x_book (the finger closing
axis), y_tool = z_tool × x_tool; both signs are offered and IK picks the nearer one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class HolderGeometry:
    clearance_m: float = 0.003
    wall_thickness_m: float = 0.01
    wall_height_m: float = 0.04
    plate_thickness_m: float = 0.01
    side_margin_m: float = 0.01


def holder_boxes(size_m: tuple[float, float, float], g: HolderGeometry = HolderGeometry()
                 ) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(name, half extents (3,) m, centre (3,) m in the holder frame) of the plate and two walls.

    Holder frame: origin at the plate's bottom centre on the table, axes as the book frame. The
    book's centre sits at (0, 0, plate + height/2)."""
    t, w, _ = size_m
    inner = t / 2 + g.clearance_m
    half_y = w / 2 + g.side_margin_m
    plate_half_x = inner + g.wall_thickness_m
    boxes = [("holder_plate", np.array([plate_half_x, half_y, g.plate_thickness_m / 2]),
              np.array([0.0, 0.0, g.plate_thickness_m / 2]))]
    z = g.plate_thickness_m + g.wall_height_m / 2
    for name, sign in (("holder_wall_front", -1.0), ("holder_wall_back", 1.0)):
        x = sign * (inner + g.wall_thickness_m / 2)
        boxes.append((name, np.array([g.wall_thickness_m / 2, half_y, g.wall_height_m / 2]), np.array([x, 0.0, z])))
    return boxes


@dataclass(frozen=True)
class ShelfGeometry:
    """A shelf compartment around the holder, in the holder frame (m): two side walls at
    ``side_gap_m`` beyond the holder's sides, a back wall ``back_gap_m`` behind its back wall, and a
    board ``board_clearance_m`` above the book's top edge (walls reach up to it); the front is open
    (towards the robot, the cover's side). ``depth_m``: the walls' and the board's extent from the
    back wall towards the robot."""

    side_gap_m: float = 0.12
    back_gap_m: float = 0.03
    board_clearance_m: float = 0.45
    depth_m: float = 0.16
    thickness_m: float = 0.018


def shelf_boxes(size_m: tuple[float, float, float], s: ShelfGeometry, g: HolderGeometry = HolderGeometry()
                ) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(name, half extents (3,), centre (3,) in the holder frame) of the compartment's walls and board."""
    t, w, h = size_m
    back_x = t / 2 + g.clearance_m + g.wall_thickness_m + s.back_gap_m  # the back wall's inner face
    front_x = back_x - s.depth_m
    inner_y = w / 2 + g.side_margin_m + s.side_gap_m
    top = g.plate_thickness_m + h + s.board_clearance_m  # the board's underside
    T = s.thickness_m
    cx = (back_x + front_x) / 2
    boxes = [("shelf_back", np.array([T / 2, inner_y + T, (top + T) / 2]),
              np.array([back_x + T / 2, 0.0, (top + T) / 2])),
             ("shelf_board", np.array([s.depth_m / 2 + T / 2, inner_y + T, T / 2]),
              np.array([cx + T / 2, 0.0, top + T / 2]))]
    for name, sign in (("shelf_left", 1.0), ("shelf_right", -1.0)):
        boxes.append((name, np.array([s.depth_m / 2, T / 2, top / 2]),
                      np.array([cx, sign * (inner_y + T / 2), top / 2])))
    return boxes


def book_centre_in_holder(size_m: tuple[float, float, float], g: HolderGeometry = HolderGeometry()) -> np.ndarray:
    return np.array([0.0, 0.0, g.plate_thickness_m + size_m[2] / 2])


def book_from_cover(T_B_cover: np.ndarray, size_m: tuple[float, float, float]) -> np.ndarray:
    """T_B_book from the cover frame: R_book = [−k, −i, j], centre = cover origin − k·thickness/2."""
    R = T_B_cover[:3, :3]
    i, j, k = R[:, 0], R[:, 1], R[:, 2]
    T = np.eye(4)
    T[:3, :3] = np.column_stack([-k, -i, j])
    T[:3, 3] = T_B_cover[:3, 3] - k * size_m[0] / 2
    return T


def grasp_candidates(T_B_book: np.ndarray, size_m: tuple[float, float, float], depth_m: float,
                     pregrasp_offset_m: float, up_B: np.ndarray | None = None, top_offset_m: float = 0.0
                     ) -> list[tuple[np.ndarray, np.ndarray]]:
    """[(T_B_grasp, T_B_pregrasp)] for both finger orientations (TCP frames, 4×4).

    The approach is along −up (``up_B``: the base frame's vertical for an upright book in a holder;
    None: the detected book's own up axis z_book), the finger axis x_tool = ±x_book (the cover normal,
    i.e. the book's detected yaw) made orthogonal to it:

    grasp:    p = c + z_book (h/2 + top_offset) − up · depth   (``depth`` below the top edge)
    pregrasp: p = grasp + up · offset                         (straight above)

    ``top_offset_m``: a correction of the top edge along z_book (from the depth image, see
    :func:`top_edge_offset`).
    """
    R = T_B_book[:3, :3]
    xb, zb = R[:, 0], R[:, 2]
    up = zb if up_B is None else np.asarray(up_B, float) / np.linalg.norm(up_B)
    p_top = T_B_book[:3, 3] + zb * (size_m[2] / 2 + top_offset_m)
    p_grasp = p_top - up * depth_m
    out = []
    for sign in (1.0, -1.0):
        z_t = -up
        x_t = sign * xb
        x_t = x_t - (x_t @ z_t) * z_t
        x_t /= np.linalg.norm(x_t)
        Rt = np.column_stack([x_t, np.cross(z_t, x_t), z_t])
        Tg = np.eye(4)
        Tg[:3, :3], Tg[:3, 3] = Rt, p_grasp
        Tp = Tg.copy()
        Tp[:3, 3] = p_grasp + up * pregrasp_offset_m
        out.append((Tg, Tp))
    return out
