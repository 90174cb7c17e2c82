"""Rigid-body frames: rotations, homogeneous transforms, orientation errors. numpy only.

Naming: ``T_a_b`` is the pose of frame b in frame a (4×4), so p_a = T_a_b p_b and
T_a_c = T_a_b @ T_b_c. Quaternions inside sdlrun are (w, x, y, z); PyBullet's are (x, y, z, w):
convert at that boundary with :func:`quat_wxyz_from_xyzw` / :func:`quat_xyzw_from_wxyz`.
"""

from __future__ import annotations

import math

import numpy as np


def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rpy_to_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) (fixed-axis XYZ = URDF/PyBullet convention)."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def matrix_to_rpy(R: np.ndarray) -> np.ndarray:
    """Inverse of :func:`rpy_to_matrix` with atan2 (standard ZYX): roll = atan2(R21, R22),
    pitch = asin(−R20), yaw = atan2(R10, R00)."""
    pitch = np.arcsin(np.clip(-R[2, 0], -1.0, 1.0))
    return np.array([np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])])


def transform(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def inverse(T: np.ndarray) -> np.ndarray:
    R, p = T[:3, :3], T[:3, 3]
    return transform(R.T, -R.T @ p)


def quat_wxyz_from_xyzw(q) -> np.ndarray:
    x, y, z, w = q
    return np.array([w, x, y, z], dtype=float)


def quat_xyzw_from_wxyz(q) -> np.ndarray:
    w, x, y, z = q
    return np.array([x, y, z, w], dtype=float)


def quat_wxyz_to_matrices(q_wxyz) -> np.ndarray:
    """Rotation matrices (n, 3, 3) of quaternions (n, 4) in w, x, y, z order (normalised here)."""
    q = np.asarray(q_wxyz, float).reshape(-1, 4)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=-1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=-1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=-1),
    ], axis=1)


def quat_to_matrix(q_wxyz) -> np.ndarray:
    """The rotation matrix (3, 3) of one quaternion w, x, y, z (normalised here)."""
    return quat_wxyz_to_matrices(q_wxyz)[0]


def rotation_log(R: np.ndarray) -> np.ndarray:
    """Axis-angle vector ω θ with exp([ωθ]×) = R (rad), θ in [0, π].

    θ = arccos((tr R − 1)/2), ω θ = θ / (2 sin θ) · vee(R − Rᵀ); near θ = π the axis comes from the
    diagonal. Scalar math (``math``) on the hot path: this runs inside every IK iteration.
    """
    r = R.tolist() if isinstance(R, np.ndarray) else R
    cos = min(1.0, max(-1.0, ((r[0][0] + r[1][1]) + r[2][2] - 1.0) / 2.0))
    theta = math.acos(cos)
    v = np.array([r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]])
    if theta < 1e-9:
        return 0.5 * v
    if np.pi - theta < 1e-6:
        d = np.sqrt(np.clip((np.diag(R) + 1.0) / 2.0, 0.0, None))
        axis = d * np.where(v >= 0, 1.0, -1.0)
        i = int(np.argmax(d))
        axis = np.array([R[i, 0] + R[0, i], R[i, 1] + R[1, i], R[i, 2] + R[2, i]])
        axis[i] = 2.0 * d[i] ** 2 if axis[i] == 0 else axis[i]
        return theta * axis / np.linalg.norm(axis)
    return theta / (2.0 * math.sin(theta)) * v


def orientation_error(R_des: np.ndarray, R_act: np.ndarray) -> np.ndarray:
    """World-frame rotation vector taking R_act to R_des: log(R_des R_actᵀ) (rad, shape (3,))."""
    return rotation_log(R_des @ R_act.T)


def orientation_error_fast(R_des: np.ndarray, R_act: np.ndarray) -> np.ndarray:
    """Control-grade orientation error sin(θ)·axis = vee(E − Eᵀ)/2, E = R_des R_actᵀ (Siciliano's
    e_O = ½ Σ n × n_d). Equal to :func:`orientation_error` to first order, monotonic for θ < 90°,
    and ~6× cheaper (no arccos)."""
    E = R_des @ R_act.T
    return 0.5 * np.array((E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]))


def geodesic_angle_rad(R_a: np.ndarray, R_b: np.ndarray) -> float:
    """Geodesic distance θ = arccos((tr(R_aᵀ R_b) − 1)/2) (rad)."""
    return float(np.arccos(np.clip((np.trace(R_a.T @ R_b) - 1.0) / 2.0, -1.0, 1.0)))
