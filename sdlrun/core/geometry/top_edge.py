"""The cover's top edge from the depth image: the grasp height's correction. numpy only.

Why: the grasp closes ``grasp.depth_m`` below the book's top edge, which vision places at h/2 along
the detected cover's up axis j. A book taller or shorter than configured, or a cover pose a little
off, moves the real edge; the depth image shows where it is.

How (:func:`top_edge_offset`): along ``columns`` lines across the middle 60 % of the cover width,
points of the detected cover plane from j = h/2 − 3 cm to h/2 + 3 cm (1 mm apart) are projected into
the image (pinhole K, camera frame). Each pixel with a valid depth z is lifted back to 3-D,
X = z K⁻¹ [u, v, 1]ᵀ, and expressed in the cover frame, c = R_cam_coverᵀ (X − o) = (c_i, c_j, c_k)
(k towards the camera, the book behind the cover: −t ≤ c_k ≤ 0). The pixel is

* *cover*  when |c_k| ≤ tol,
* *top*    when −(t + tol) ≤ c_k < −tol: the book's top face, seen past the edge from above,
* *behind* when c_k < −(t + tol): the background past the book,
* *front*  when c_k > tol: something between the camera and the cover (a finger, an occluder);

invalid depth (NaN: a stereo camera's holes at depth edges, dark or bright patches, nearer than its
minimum range) says nothing. Behind and front count from ``run`` valid pixels in a row (one noisy
pixel is no edge). A line is used when its first valid pixel is on the cover and no front run comes
before the book ends (the first behind run, or the line's end). Its edge height is, in this order:

1. camera above the top edge (its centre's c_j > h/2) and at least MIN_TOP_PIXELS *top* pixels:
   their median c_j. The top face lies at the edge's height, so this measures it directly.
2. otherwise from the silhouette, midway between the last book pixel and the first behind pixel
   (at most ``max_gap_m`` apart: a longer stretch without depth hides where it is), which is
   unbiased under the band of invalid depth a stereo camera leaves at a depth edge; at plane
   coordinate j_s, the plane point P_s. Camera level with or below the edge: the silhouette is the
   front top edge, height j_s. Camera above it: the silhouette is the top face's *back* edge
   (c_k = −t); the ray X(λ) = λ P_s reaches c_k = −t at λ = (õ_k − t) / P̃_k (tilde: cover-frame
   components of the camera-frame vectors, õ = Rᵀ o, P̃ = Rᵀ P_s), and the height is
   λ P̃_j − õ_j. (Taking j_s itself would put the edge t·tan(look-down angle) too high.)

The result is the median over usable lines (at least ``min_columns``) minus h/2, when the lines
agree (median absolute deviation ≤ ``max_spread_m``); otherwise None.
"""

from __future__ import annotations

import numpy as np

__all__ = ["top_edge_offset"]

_COVER, _TOP, _BEHIND, _FRONT = 1, 2, 3, 4  # a depth pixel against the detected book
#: top-face pixels a line needs to measure the edge height on the top face itself
MIN_TOP_PIXELS = 2


def _first_run(state: np.ndarray, value: int, run: int) -> int | None:
    """Index of the first of ``run`` consecutive entries equal to ``value`` (None: no such run)."""
    hit = (state == value).astype(int)
    if hit.size < run:
        return None
    c = np.convolve(hit, np.ones(run, int), "valid")
    i = np.nonzero(c == run)[0]
    return int(i[0]) if i.size else None


def _line_edge(js: np.ndarray, c: np.ndarray, valid: np.ndarray, P_cover: np.ndarray, oc: np.ndarray,
               *, camera_above: bool, t: float, tol: float, run: int, max_gap: float) -> float | None:
    """One line's edge height (m along j, cover frame), or None (module docstring). ``c`` (n, 3) the
    lifted pixels, ``P_cover`` (n, 3) the plane points, both in cover-frame axes; ``oc`` = Rᵀ o."""
    idx = np.nonzero(valid)[0]
    ck = c[idx, 2]
    state = np.select([ck > tol, ck >= -tol, ck >= -(t + tol)], [_FRONT, _COVER, _TOP], _BEHIND)
    if state.size == 0 or state[0] != _COVER:
        return None
    behind, front = _first_run(state, _BEHIND, run), _first_run(state, _FRONT, run)
    end = state.size if behind is None else behind
    if front is not None and front < end:
        return None
    top = idx[:end][state[:end] == _TOP]
    if camera_above and top.size >= MIN_TOP_PIXELS:
        return float(np.median(c[top, 1]))
    if behind is None:
        return None
    last_book, first_behind = idx[np.nonzero(state[:behind] != _FRONT)[0][-1]], idx[behind]
    if js[first_behind] - js[last_book] > max_gap + 1e-9:
        return None
    j_s = 0.5 * float(js[last_book] + js[first_behind])
    if not camera_above:
        return j_s
    Ps = P_cover[0] + (j_s - js[0]) * (P_cover[1] - P_cover[0]) / (js[1] - js[0])  # the plane point at j_s
    lam = (oc[2] - t) / (Ps[2] + oc[2])
    return float(lam * (Ps[1] + oc[1]) - oc[1])


def top_edge_offset(depth_m: np.ndarray, K: np.ndarray, T_cam_cover: np.ndarray, size_m: tuple[float, float, float],
                    *, tol_m: float = 0.003, columns: int = 9, min_columns: int = 5, max_spread_m: float = 0.004,
                    max_gap_m: float = 0.008, run: int = 3) -> float | None:
    """Offset (m) of the real top edge along the cover's up axis j from the detected one at h/2, or
    None when the image does not show it clearly (module docstring).

    ``depth_m`` (H, W) z-depth, NaN where invalid; ``K`` (3, 3); ``T_cam_cover`` (4, 4) the detected
    cover pose in the camera frame; ``size_m`` (thickness t, width w, height h) of the book."""
    z = np.asarray(depth_m, float)
    H, W = z.shape
    R, o = T_cam_cover[:3, :3], T_cam_cover[:3, 3]
    t, w, h = size_m
    K_inv = np.linalg.inv(K)
    oc = R.T @ o  # cover frame: c = R^T X - oc
    camera_above = -oc[1] > h / 2  # the camera centre's height in the cover frame, above the top edge
    js = np.arange(h / 2 - 0.03, h / 2 + 0.03 + 1e-9, 0.001)
    edges = []
    for a in np.linspace(-0.3 * w, 0.3 * w, columns):
        P = o + a * R[:, 0] + js[:, None] * R[:, 1]  # (n, 3) plane points, camera frame
        uvw = P @ K.T
        with np.errstate(divide="ignore", invalid="ignore"):
            u, v = uvw[:, 0] / uvw[:, 2], uvw[:, 1] / uvw[:, 2]
        if not np.all((P[:, 2] > 0) & (u >= -0.5) & (u < W - 0.5) & (v >= -0.5) & (v < H - 0.5)):
            continue
        ui, vi = np.rint(u).astype(int), np.rint(v).astype(int)
        zm = z[vi, ui]
        valid = np.isfinite(zm)
        X = np.where(valid, zm, 0.0)[:, None] * (np.column_stack([ui, vi, np.ones_like(ui)]) @ K_inv.T)
        c = (X - o) @ R  # cover frame: c = Rᵀ (X − o), row-wise
        e = _line_edge(js, c, valid, P @ R - oc, oc, camera_above=camera_above, t=t, tol=tol_m, run=run,
                       max_gap=max_gap_m)
        if e is not None:
            edges.append(e)
    if len(edges) < min_columns:
        return None
    e = np.asarray(edges)
    med = float(np.median(e))
    if float(np.median(np.abs(e - med))) > max_spread_m:
        return None
    return med - h / 2
