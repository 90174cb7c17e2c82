"""Stage 3: RANSAC homography (eq1, eq2) and the gates that make a detection trustworthy.

eq1: [a, b, c]ᵀ = H [x, y, 1]ᵀ;  eq2: x' = a/c, y' = b/c  (template pixel → scene pixel).
RANSAC returns an H even from a handful of chance inliers, so a result is accepted only when:
inliers ≥ min_inliers; the template corners project in front (w = h₃ᵀ[x, y, 1] > 0); the map keeps
the template's orientation: the Jacobian of eq2 has det J(p) = det(H) / w(p)³ > 0 at the corners,
which for an affine H is the upper-left 2×2 determinant (that test alone rejects valid steep
perspective views, where the upper 2×2 of a correct H can be negative); the quad is convex; its
every corner angle lies in [20°, 160°]; and, for object detection (``object_in_view``), the area is
plausible (≥ min_area_frac of the image, ≤ 4× it) and the corners lie near the image (within half a
frame outside). Image-pair evaluation drops those two: a template that only partly overlaps the
scene is a valid pair (sdlrun evaluate-vision --pairs).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from sdlrun.core.geometry.planar_pose import apply_h


@dataclass
class HomographyResult:
    ok: bool
    reason: str
    H: np.ndarray | None = None
    quad_px: np.ndarray | None = None  # (4, 2) projected template corners
    inliers: int = 0
    matches: int = 0

    @property
    def estimated(self) -> bool:
        """RANSAC gave an H with at least min_inliers inliers (whatever the gates said)."""
        return self.H is not None and not self.reason.startswith(("too few", "RANSAC found no"))


def _corner_angles_deg(quad: np.ndarray) -> np.ndarray:
    out = []
    for i in range(4):
        a, b, c = quad[i - 1], quad[i], quad[(i + 1) % 4]
        u, v = a - b, c - b
        cosang = np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v) + 1e-12)
        out.append(np.degrees(np.arccos(np.clip(cosang, -1, 1))))
    return np.array(out)


def gate(H: np.ndarray, corners_px: np.ndarray, image_wh: tuple[int, int], min_area_frac: float = 0.002,
         object_in_view: bool = True) -> str | None:
    """None when H passes every gate (module docstring), else the reason."""
    if not np.all(np.isfinite(H)) or abs(H[2, 2]) < 1e-12:
        return "degenerate homography"
    w_c = np.hstack([corners_px, np.ones((4, 1))]) @ H[2]
    if np.any(w_c * np.sign(H[2, 2]) <= 0):
        return "template corners project behind the camera"
    if np.linalg.det(H) * np.sign(H[2, 2]) <= 0:  # det J = det H / w³ with w > 0 (H scaled so h33 > 0)
        return "homography flips the template (det of its Jacobian <= 0)"
    quad = apply_h(H, corners_px)
    if not cv2.isContourConvex(quad.astype(np.float32).reshape(-1, 1, 2)):
        return "projected quad is not convex"
    w, h = image_wh
    ang = _corner_angles_deg(quad)
    if ang.min() < 20 or ang.max() > 160:
        return f"implausible corner angles ({ang.min():.0f}..{ang.max():.0f} deg)"
    if not object_in_view:
        return None
    area = abs(cv2.contourArea(quad.astype(np.float32)))
    if area < min_area_frac * w * h or area > 4.0 * w * h:
        return f"implausible projected area {area:.0f} px^2"
    if np.any(quad[:, 0] < -w / 2) or np.any(quad[:, 0] > 1.5 * w) or np.any(quad[:, 1] < -h / 2) or np.any(
            quad[:, 1] > 1.5 * h):
        return "projected corners far outside the image"
    return None


def estimate(src_px: np.ndarray, dst_px: np.ndarray, corners_px: np.ndarray, image_wh: tuple[int, int],
             reproj_px: float = 4.0, min_inliers: int = 15, object_in_view: bool = True) -> HomographyResult:
    n = len(src_px)
    if n < max(4, min_inliers):
        return HomographyResult(False, f"too few matches ({n} < {max(4, min_inliers)})", matches=n)
    H, mask = cv2.findHomography(src_px.astype(np.float32), dst_px.astype(np.float32), cv2.RANSAC, reproj_px,
                                 maxIters=2000, confidence=0.995)
    if H is None:
        return HomographyResult(False, "RANSAC found no homography", matches=n)
    return judge(H, int(mask.sum()), n, min_inliers, corners_px, image_wh, object_in_view)


def judge(H: np.ndarray, inliers: int, matches: int, min_inliers: int, corners_px: np.ndarray,
          image_wh: tuple[int, int], object_in_view: bool = True) -> HomographyResult:
    """The result of a fitted H with ``inliers`` of ``matches``: too few inliers, a gate's reason, or ok."""
    if inliers < min_inliers:
        return HomographyResult(False, f"too few inliers ({inliers} < {min_inliers})", H, inliers=inliers,
                                matches=matches)
    why = gate(H, corners_px, image_wh, object_in_view=object_in_view)
    if why:
        return HomographyResult(False, why, H, inliers=inliers, matches=matches)
    return HomographyResult(True, "ok", H, apply_h(H, corners_px), inliers, matches)
