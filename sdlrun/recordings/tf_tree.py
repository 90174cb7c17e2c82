"""A buffer of time-stamped transforms between named frames, as ROS tf2 keeps them (numpy only).

Each edge is T_parent_child (the pose of ``child`` in ``parent``: p_parent = R p_child + t), either
static (``/tf_static``: one value for all time) or sampled at stamps (``/tf``). Frames form a tree:
a child has one parent (tf2's rule). :meth:`TransformBuffer.lookup` composes the edges along the path
between two frames through their common ancestor,

    T_target_source(t) = inv(T_anc_target(t)) · T_anc_source(t),

interpolating each sampled edge at t: the translation linearly, the rotation by slerp
(the shorter arc). A time outside an edge's stamps by more than ``tolerance_s`` is an
extrapolation and raises :class:`TransformError` (as tf2's ``ExtrapolationException``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdlrun.core.geometry.frames import quat_wxyz_to_matrices

__all__ = ["TransformBuffer", "TransformError", "quat_wxyz_to_matrices", "slerp_wxyz"]


class TransformError(ValueError):
    """No path between two frames, a frame with two parents, or a lookup outside the stamps."""


def slerp_wxyz(q0: np.ndarray, q1: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Spherical interpolation (n, 4) between unit quaternions q0, q1 (n, 4) at fractions u (n,) in
    [0, 1], along the shorter arc (q1 negated where q0·q1 < 0); linear (then normalised) where the
    two are within 1e-6 rad."""
    q0 = np.asarray(q0, float)
    q1 = np.asarray(q1, float)
    u = np.asarray(u, float)[:, None]
    d = np.sum(q0 * q1, axis=1, keepdims=True)
    q1 = np.where(d < 0, -q1, q1)
    d = np.abs(d).clip(max=1.0)
    theta = np.arccos(d)
    s = np.sin(theta)
    near = s < 1e-6
    safe = np.where(near, 1.0, s)
    a = np.where(near, 1 - u, np.sin((1 - u) * theta) / safe)
    b = np.where(near, u, np.sin(u * theta) / safe)
    q = a * q0 + b * q1
    return q / np.linalg.norm(q, axis=1, keepdims=True)


@dataclass
class _Edge:
    parent: str
    stamps_s: np.ndarray  # (n,) increasing; empty for a static edge
    p_m: np.ndarray  # (n, 3)
    q_wxyz: np.ndarray  # (n, 4)

    @property
    def static(self) -> bool:
        return self.stamps_s.size == 0

    def at(self, t_s: np.ndarray, child: str, tolerance_s: float) -> np.ndarray:
        """T_parent_child (m, 4, 4) at times t (m,)."""
        T = np.tile(np.eye(4), (t_s.size, 1, 1))
        s = self.stamps_s
        if not self.static:
            lo, hi = float(t_s.min()), float(t_s.max())
            if lo < s[0] - tolerance_s or hi > s[-1] + tolerance_s:
                raise TransformError(f"{self.parent} -> {child}: lookup at t = {lo:.3f}..{hi:.3f} s outside its "
                                     f"stamps {s[0]:.3f}..{s[-1]:.3f} s (extrapolation)")
        if s.size <= 1:  # static, or one sample: the same transform at every t
            T[:, :3, :3] = quat_wxyz_to_matrices(self.q_wxyz[:1])[0]
            T[:, :3, 3] = self.p_m[0]
            return T
        k = np.clip(np.searchsorted(s, t_s, side="right") - 1, 0, s.size - 2)
        u = np.clip((t_s - s[k]) / (s[k + 1] - s[k]), 0.0, 1.0)
        T[:, :3, 3] = self.p_m[k] + u[:, None] * (self.p_m[k + 1] - self.p_m[k])
        T[:, :3, :3] = quat_wxyz_to_matrices(slerp_wxyz(self.q_wxyz[k], self.q_wxyz[k + 1], u))
        return T


class TransformBuffer:
    """Transforms of a frame tree (module docstring); ``tolerance_s`` the extrapolation allowed at
    either end of a sampled edge."""

    def __init__(self, tolerance_s: float = 0.0):
        self.tolerance_s = float(tolerance_s)
        self._edges: dict[str, _Edge] = {}  # child -> its edge from the parent

    @property
    def frames(self) -> set[str]:
        return set(self._edges) | {e.parent for e in self._edges.values()}

    def add(self, parent: str, child: str, stamps_s, p_m, q_wxyz, static: bool = False) -> None:
        """Add the samples T_parent_child: stamps (n,) s, translations (n, 3) m, quaternions (n, 4)
        w, x, y, z. Samples are sorted by stamp (duplicates keep the last); a static edge keeps its
        last value. Re-adding an edge merges its samples; a second parent raises."""
        stamps = np.asarray(stamps_s, float).reshape(-1)
        p = np.asarray(p_m, float).reshape(-1, 3)
        q = np.asarray(q_wxyz, float).reshape(-1, 4)
        if not (stamps.size == p.shape[0] == q.shape[0]) or stamps.size == 0:
            raise TransformError(f"{parent} -> {child}: {stamps.size} stamps, {p.shape[0]} translations, "
                                 f"{q.shape[0]} rotations")
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(q)) and np.all(np.isfinite(stamps))):
            raise TransformError(f"{parent} -> {child}: a non-finite translation, rotation or stamp")
        if np.any(np.linalg.norm(q, axis=1) < 1e-9):
            raise TransformError(f"{parent} -> {child}: a zero quaternion")
        if parent == child:
            raise TransformError(f"{parent} -> {child}: a frame cannot be its own parent")
        old = self._edges.get(child)
        if old is not None and old.parent != parent:
            raise TransformError(f"frame {child!r} has two parents, {old.parent!r} and {parent!r} (tf is a tree)")
        if child in self._chain(parent):
            raise TransformError(f"{parent} -> {child}: the frames {self._chain(parent)} would form a loop "
                                 "(tf is a tree)")
        if static:
            self._edges[child] = _Edge(parent, np.zeros(0), p[-1:], q[-1:])
            return
        if old is not None and not old.static:
            stamps, p, q = np.r_[old.stamps_s, stamps], np.r_[old.p_m, p], np.r_[old.q_wxyz, q]
        order = np.argsort(stamps, kind="stable")
        stamps, p, q = stamps[order], p[order], q[order]
        keep = np.r_[stamps[1:] != stamps[:-1], True]  # a repeated stamp: the later sample
        self._edges[child] = _Edge(parent, stamps[keep], p[keep], q[keep])

    def _chain(self, frame: str) -> list[str]:
        """frame, its parent, …, the root."""
        out = [frame]
        while out[-1] in self._edges:
            out.append(self._edges[out[-1]].parent)
        return out

    def path(self, target: str, source: str) -> tuple[list[str], list[str]]:
        """(frames from the common ancestor down to ``target``, … down to ``source``), each without
        the ancestor; raises when the frames are in different trees or unknown."""
        for f in (target, source):
            if f not in self.frames:
                known = ", ".join(sorted(self.frames)[:8]) or "none"
                raise TransformError(f"unknown frame {f!r} (frames in the recording: {known})")
        a, b = self._chain(target), self._chain(source)
        common = next((f for f in a if f in b), None)
        if common is None:
            raise TransformError(f"no transform path between {target!r} and {source!r} (their trees have roots "
                                 f"{a[-1]!r} and {b[-1]!r})")
        return list(reversed(a[:a.index(common)])), list(reversed(b[:b.index(common)]))

    def span(self, target: str, source: str) -> tuple[float, float]:
        """The times (s) at which every sampled edge between the two frames has samples on both
        sides ((-inf, inf) when the path is static)."""
        to_target, to_source = self.path(target, source)
        lo, hi = -np.inf, np.inf
        for f in to_target + to_source:
            e = self._edges[f]
            if not e.static:
                lo, hi = max(lo, float(e.stamps_s[0])), min(hi, float(e.stamps_s[-1]))
        return lo - self.tolerance_s, hi + self.tolerance_s

    def _down(self, frames: list[str], t_s: np.ndarray) -> np.ndarray:
        T = np.tile(np.eye(4), (t_s.size, 1, 1))
        for f in frames:
            T = T @ self._edges[f].at(t_s, f, self.tolerance_s)
        return T

    def lookup(self, target: str, source: str, t_s) -> np.ndarray:
        """T_target_source (m, 4, 4) at times t (m,) s: the pose of ``source`` in ``target``."""
        t = np.asarray(t_s, float).reshape(-1)
        to_target, to_source = self.path(target, source)
        T_a_t = self._down(to_target, t)
        T_a_s = self._down(to_source, t)
        R = np.transpose(T_a_t[:, :3, :3], (0, 2, 1))
        inv = np.tile(np.eye(4), (t.size, 1, 1))
        inv[:, :3, :3] = R
        inv[:, :3, 3] = -np.einsum("nij,nj->ni", R, T_a_t[:, :3, 3])
        return inv @ T_a_s
