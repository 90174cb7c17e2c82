"""Stage 4–5: planar object pose from a homography and a depth image. numpy only.

Camera frame C in the OpenCV convention (x right, y down, z forward); pinhole intrinsics
K = [[f_x, 0, c_x], [0, f_y, c_y], [0, 0, 1]] with f_y = (H/2)/tan(fov_v/2), f_x = f_y, c = (W/2, H/2).
A pixel (u, v) with z-depth z lifts to p_C = z K⁻¹ [u, v, 1]ᵀ.

Template frame (the cover image, w × h px, y down). Reference points (eq3):
P_c = (w/2, h/2), P_x = (w, h/2), P_y = (w/2, 0), mapped to the scene by H (eq1, eq2) and lifted.

* ``three_point`` (the paper's): x⃗ = P_x − P_c, y⃗ = P_y − P_c, i = x⃗/‖x⃗‖, k = x⃗ × y⃗ /‖x⃗ × y⃗‖ (eq4);
  the paper's j = y⃗/‖y⃗‖ is not orthogonal to i in general, so j = k × i (re-orthogonalised),
  R = [i j k] (eq5), det R = +1.
* ``plane_fit``: a plane fitted (SVD) to a grid of depth-lifted points inside the quad; origin where
  the ray through H(P_c) meets the plane; i from the ray-plane points of H(P_c) → H(P_x), projected
  into the plane; k the plane normal (same side as x⃗ × y⃗); j = k × i. Far less sensitive to depth
  noise, because it averages many points.

Euler angles: standard ZYX (roll = atan2(R₂₁, R₂₂), pitch = asin(−R₂₀), yaw = atan2(R₁₀, R₀₀)), and the
paper's eq6 exactly as printed: θ = atan(j_z), φ = asin(−i_z), ψ = atan(i_y / i_x) (see docs/vision.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def intrinsics(width: int, height: int, fov_v_deg: float) -> np.ndarray:
    fy = (height / 2.0) / np.tan(np.radians(fov_v_deg) / 2.0)
    return np.array([[fy, 0.0, width / 2.0], [0.0, fy, height / 2.0], [0.0, 0.0, 1.0]])


def reference_points(w: float, h: float) -> np.ndarray:
    """eq3: P_c, P_x, P_y in template pixels, shape (3, 2)."""
    return np.array([[w / 2, h / 2], [w, h / 2], [w / 2, 0.0]])


def apply_h(H: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """eq1, eq2: template pixels (n, 2) → scene pixels (n, 2)."""
    p = np.hstack([np.asarray(pts, float), np.ones((len(pts), 1))]) @ np.asarray(H, float).T
    return p[:, :2] / p[:, 2:3]


def plane_homography(K: np.ndarray, R_cam_obj: np.ndarray, p_cam_obj: np.ndarray,
                     m_per_px: tuple[float, float], template_wh: tuple[float, float]) -> np.ndarray:
    """Template px → image px (3×3, unnormalised) induced by a planar template at pose (R, p) in C.

    The object frame is this module's: origin at the template centre P_c, i along template +u,
    j along template −v (towards P_y), k = i × j out of the cover. With s = m_per_px (metres per
    template pixel in u and v) and (w, h) = template_wh, a template pixel maps to the object point
    (s_u (u − w/2), −s_v (v − h/2), 0), hence H = K [r₁ r₂ p] A with
    A = [[s_u, 0, −s_u w/2], [0, −s_v, s_v h/2], [0, 0, 1]].
    """
    (su, sv), (w, h) = m_per_px, template_wh
    A = np.array([[su, 0.0, -su * w / 2], [0.0, -sv, sv * h / 2], [0.0, 0.0, 1.0]])
    R = np.asarray(R_cam_obj, float)
    return np.asarray(K, float) @ np.column_stack([R[:, 0], R[:, 1], np.asarray(p_cam_obj, float)]) @ A


def sample_depth(depth_m: np.ndarray, uv: np.ndarray, half_window: int = 2) -> np.ndarray:
    """Median of valid (finite, > 0) depths in a (2r+1)² window around each pixel; nan if none."""
    h, w = depth_m.shape
    uv = np.asarray(uv, float).reshape(-1, 2)
    if uv.size == 0:
        return np.zeros(0)
    iu, iv = np.rint(uv[:, 0]).astype(np.int64), np.rint(uv[:, 1]).astype(np.int64)
    inside = (iu >= 0) & (iu < w) & (iv >= 0) & (iv < h)
    r = np.arange(-half_window, half_window + 1)
    du, dv = np.meshgrid(r, r)
    U, V = iu[:, None] + du.ravel(), iv[:, None] + dv.ravel()  # (n, (2r+1)²) window pixels
    ok = (U >= 0) & (U < w) & (V >= 0) & (V < h)
    vals = np.full(U.shape, np.nan)
    vals[ok] = depth_m[V[ok], U[ok]]
    vals[~(np.isfinite(vals) & (vals > 0))] = np.nan
    valid = inside & np.isfinite(vals).any(axis=1)
    out = np.full(len(uv), np.nan)
    if valid.any():
        out[valid] = np.nanmedian(vals[valid], axis=1)
    return out


def lift(K: np.ndarray, uv: np.ndarray, z: np.ndarray) -> np.ndarray:
    """p_C = z K⁻¹ [u, v, 1]ᵀ for each row, shape (n, 3)."""
    uv1 = np.hstack([np.asarray(uv, float), np.ones((len(uv), 1))])
    return (uv1 @ np.linalg.inv(K).T) * np.asarray(z, float)[:, None]


@dataclass
class PlanarPose:
    ok: bool
    reason: str
    R_cam_obj: np.ndarray | None = None  # (3, 3), columns i, j, k
    p_cam_obj: np.ndarray | None = None  # (3,) m, the cover centre


def frame_three_point(Pc: np.ndarray, Px: np.ndarray, Py: np.ndarray) -> np.ndarray:
    """eq4–eq5 with j re-orthogonalised: R = [i, k × i, k]."""
    x, y = Px - Pc, Py - Pc
    i = x / np.linalg.norm(x)
    k = np.cross(x, y)
    k /= np.linalg.norm(k)
    return np.column_stack([i, np.cross(k, i), k])


def pose_three_point(H: np.ndarray, depth_m: np.ndarray, K: np.ndarray, tw: float, th: float,
                     inset: float = 0.9) -> PlanarPose:
    """The paper's three-point frame. P_x and P_y lie on the cover's edge, where a depth window
    straddles the background; they are sampled at ``inset`` of the way from P_c (same directions
    x⃗, y⃗ on the plane, so the frame is unchanged in the noise-free case)."""
    ref = reference_points(tw, th)
    ref[1:] = ref[0] + inset * (ref[1:] - ref[0])
    uv = apply_h(H, ref)
    z = sample_depth(depth_m, uv)
    if not np.all(np.isfinite(z)):
        return PlanarPose(False, "no valid depth at a reference point")
    P = lift(K, uv, z)
    if np.linalg.norm(np.cross(P[1] - P[0], P[2] - P[0])) < 1e-9:
        return PlanarPose(False, "reference points are collinear")
    return PlanarPose(True, "ok", frame_three_point(P[0], P[1], P[2]), P[0])


def _ray_plane(K: np.ndarray, uv: np.ndarray, n: np.ndarray, c: np.ndarray) -> np.ndarray:
    rays = np.hstack([np.asarray(uv, float), np.ones((len(uv), 1))]) @ np.linalg.inv(K).T
    t = (n @ c) / (rays @ n)
    return rays * t[:, None]


#: residual below which a depth sample is never rejected by the trimmed plane refit (m)
OUTLIER_FLOOR_M = 0.003


#: candidate planes of the consensus step (seeded: a detection depends on its frame only)
PLANE_HYPOTHESES = 96


def _plane_inliers(P: np.ndarray) -> np.ndarray:
    """Boolean mask of the points that agree with the plane most points agree with: the best of
    PLANE_HYPOTHESES planes through three of the points (fixed seed), inliers within
    OUTLIER_FLOOR_M. A least-squares fit alone is pulled by a row of occluded samples (the holder's
    front wall hides the cover's bottom ~4 cm) enough to keep them as inliers of a tilted plane."""
    n_pts = len(P)
    if n_pts < 6:
        return np.ones(n_pts, bool)
    rng = np.random.default_rng(0)
    idx = np.array([rng.choice(n_pts, 3, replace=False) for _ in range(PLANE_HYPOTHESES)])
    a, b, c = P[idx[:, 0]], P[idx[:, 1]], P[idx[:, 2]]
    nrm = np.cross(b - a, c - a)
    ln = np.linalg.norm(nrm, axis=1)
    ok = ln > 1e-9
    if not ok.any():
        return np.ones(n_pts, bool)
    nrm, a = nrm[ok] / ln[ok, None], a[ok]
    dist = np.abs((P[None, :, :] - a[:, None, :]) @ nrm[:, :, None])[..., 0]  # (hyp, n)
    inl = dist <= OUTLIER_FLOOR_M
    best = int(np.argmax(inl.sum(axis=1)))
    return inl[best] if inl[best].sum() >= 6 else np.ones(n_pts, bool)


def pose_plane_fit(H: np.ndarray, depth_m: np.ndarray, K: np.ndarray, tw: float, th: float,
                   grid: int = 9, margin: float = 0.1) -> PlanarPose:
    """Plane through a grid×grid lattice of depth-lifted points inside the quad (``margin`` of the
    cover in from each edge): the consensus inliers (:func:`_plane_inliers`), then least squares
    n = smallest right singular vector of P − mean(P), refit up to three times without samples whose
    residual exceeds max(3 mm, 3·1.4826·median|r|) (an occluding finger or a depth outlier).
    Origin: P_c's ray meets the plane; i from P_x − P_c
    projected into the plane; j = n × i."""
    g = np.linspace(margin, 1.0 - margin, grid)
    tpl = np.array([[a * tw, b * th] for a in g for b in g])
    uv = apply_h(H, tpl)
    z = sample_depth(depth_m, uv, half_window=1)
    good = np.isfinite(z)
    if good.sum() < 6:
        return PlanarPose(False, f"only {int(good.sum())} valid depth samples inside the quad")
    P = lift(K, uv[good], z[good])
    P = P[_plane_inliers(P)]  # drop occluders (a finger, the holder's wall) before any least squares
    for _ in range(3):  # trimmed refit: drop what still does not fit (depth outliers)
        c = P.mean(axis=0)
        _, sv, Vt = np.linalg.svd(P - c, full_matrices=False)
        if len(P) < 6 or sv[1] < 1e-6:
            return PlanarPose(False, "depth samples are degenerate")
        n = Vt[2]
        r = np.abs((P - c) @ n)
        keep = r <= max(OUTLIER_FLOOR_M, 3.0 * 1.4826 * float(np.median(r)))
        if keep.all():
            break
        P = P[keep]
    ref = apply_h(H, reference_points(tw, th))
    Q = _ray_plane(K, ref, n, c)
    x, y = Q[1] - Q[0], Q[2] - Q[0]
    if n @ np.cross(x, y) < 0:
        n = -n
    i = x - (x @ n) * n
    i /= np.linalg.norm(i)
    return PlanarPose(True, "ok", np.column_stack([i, np.cross(n, i), n]), Q[0])


def euler_zyx(R: np.ndarray) -> np.ndarray:
    """Standard roll, pitch, yaw (rad) with atan2: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return np.array([np.arctan2(R[2, 1], R[2, 2]), np.arcsin(np.clip(-R[2, 0], -1, 1)), np.arctan2(R[1, 0], R[0, 0])])


def euler_paper_eq6(R: np.ndarray) -> np.ndarray:
    """eq6 exactly as printed: (θ, φ, ψ) = (atan(j_z), asin(−i_z), atan(i_y / i_x)) (rad)."""
    i, j = R[:, 0], R[:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        psi = np.arctan(i[1] / i[0])
    return np.array([np.arctan(j[2]), np.arcsin(np.clip(-i[2], -1, 1)), psi])


def quaternion_wxyz(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z), w ≥ 0, from a rotation matrix (Shepperd's method)."""
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = np.array([0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s])
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = np.empty(4)
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q
