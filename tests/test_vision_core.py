"""Vision stages on real photographs with known homographies, and planar pose from synthetic depth."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from skimage import data as skdata

from sdlrun.core.geometry.frames import geodesic_angle_rad, quat_to_matrix, rpy_to_matrix
from sdlrun.core.geometry.planar_pose import (
    apply_h,
    euler_paper_eq6,
    euler_zyx,
    intrinsics,
    plane_homography,
    pose_plane_fit,
    pose_three_point,
    quaternion_wxyz,
)
from sdlrun.vision.features import Matcher, Template, detect, is_binary, make_detector, to_gray
from sdlrun.vision.homography import estimate


@pytest.fixture(scope="module")
def photo():
    return to_gray(skdata.astronaut())  # a real photograph shipped by scikit-image (public domain)


def _recover(photo, H_true, detector, size=(640, 480)):
    scene = cv2.warpPerspective(photo, H_true, size, borderValue=90)
    tpl = Template(photo)
    f_t = tpl.features(detector, 2000)
    f_s = detect(make_detector(detector, 2000), scene)
    src, dst = Matcher(is_binary(detector), "flann", 0.75).match(f_t, f_s)
    res = estimate(src, dst, tpl.corners_px, size)
    assert res.ok, res.reason
    return np.mean(np.linalg.norm(apply_h(res.H, tpl.corners_px) - apply_h(H_true, tpl.corners_px), axis=1))


H_KNOWN = np.array([[0.55, 0.08, 150.0], [-0.05, 0.5, 80.0], [1.0e-4, 5.0e-5, 1.0]])


def test_sift_recovers_known_homography_within_1px(photo):
    assert _recover(photo, H_KNOWN, "sift") < 1.0


def test_orb_recovers_known_homography_within_3px(photo):
    assert _recover(photo, H_KNOWN, "orb") < 3.0


@pytest.mark.parametrize("scene,reason", [
    (np.zeros((480, 640), np.uint8), "too few matches"),
    (np.full((480, 640), 255, np.uint8), "too few matches"),
])
def test_blank_scenes_give_no_detection(photo, scene, reason):
    tpl = Template(photo)
    src, dst = Matcher(False, "flann", 0.75).match(tpl.features("sift", 2000),
                                                   detect(make_detector("sift", 2000), scene))
    res = estimate(src, dst, tpl.corners_px, (640, 480))
    assert not res.ok and reason in res.reason


def test_other_photo_is_not_detected(photo):
    other = cv2.resize(to_gray(skdata.coffee()), (640, 480))
    tpl = Template(photo)
    src, dst = Matcher(False, "flann", 0.75).match(tpl.features("sift", 2000),
                                                   detect(make_detector("sift", 2000), other))
    assert not estimate(src, dst, tpl.corners_px, (640, 480)).ok


def test_gate_rejects_flipped_homography(photo):
    from sdlrun.vision.homography import gate

    flip = np.array([[-0.5, 0, 500], [0, 0.5, 50], [0, 0, 1.0]])
    assert "flips" in gate(flip, Template(photo).corners_px, (640, 480))


# ---- planar pose from synthetic depth ------------------------------------------------------------
W, HH, FOV = 640, 480, 42.0
COVER_M = (0.15, 0.21)
TPL_PX = (300, 420)


def _scene(R, t, noise_std=0.0, seed=0):
    """Homography (template px → image px) and exact z-depth image of a plane at pose (R, t) in C."""
    K = intrinsics(W, HH, FOV)
    H = plane_homography(K, R, t, (COVER_M[0] / TPL_PX[0], COVER_M[1] / TPL_PX[1]), TPL_PX)
    u, v = np.meshgrid(np.arange(W) + 0.0, np.arange(HH) + 0.0)
    rays = np.stack([u, v, np.ones_like(u)], -1) @ np.linalg.inv(K).T
    n = R[:, 2]
    depth = (n @ t) / (rays @ n)  # z of the ray-plane point (rays have z = 1)
    if noise_std:
        depth = depth + np.random.default_rng(seed).normal(0, noise_std, depth.shape)
    return H / H[2, 2], depth, K


def test_plane_homography_equals_the_pinhole_projection_of_the_lifted_template():
    R, t = _true_pose(0.5, 35, 20)
    K = intrinsics(W, HH, FOV)
    s = (COVER_M[0] / TPL_PX[0], COVER_M[1] / TPL_PX[1])
    uv = np.array([[0, 0], [TPL_PX[0], 0], [TPL_PX[0], TPL_PX[1]], [0, TPL_PX[1]], [37.0, 291.0]])
    p_obj = np.column_stack([s[0] * (uv[:, 0] - TPL_PX[0] / 2), -s[1] * (uv[:, 1] - TPL_PX[1] / 2),
                             np.zeros(len(uv))])
    p_cam = p_obj @ R.T + t
    pinhole = (p_cam / p_cam[:, 2:3]) @ K.T
    np.testing.assert_allclose(apply_h(plane_homography(K, R, t, s, TPL_PX), uv), pinhole[:, :2], atol=1e-9)


def _true_pose(dist, tilt_deg, yaw_deg):
    # cover facing the camera: object k points back at the camera (−z_C), j up (−y_C)
    R0 = np.column_stack([[1, 0, 0], [0, -1, 0], [0, 0, -1.0]])
    R = rpy_to_matrix(0, np.radians(tilt_deg), 0) @ R0 @ rpy_to_matrix(0, 0, np.radians(yaw_deg))
    return R, np.array([0.02, -0.01, dist])


@pytest.mark.parametrize("dist,tilt", [(0.4, 0), (0.5, 20), (0.6, 40), (0.45, -30)])
def test_three_point_exact_without_noise(dist, tilt):
    R, t = _true_pose(dist, tilt, 10)
    H, depth, K = _scene(R, t)
    pose = pose_three_point(H, depth, K, *TPL_PX)
    assert pose.ok
    assert np.linalg.norm(pose.p_cam_obj - t) < 0.01
    assert np.degrees(geodesic_angle_rad(pose.R_cam_obj, R)) < 3.0
    assert np.linalg.det(pose.R_cam_obj) == pytest.approx(1.0)


@pytest.mark.parametrize("dist,tilt", [(0.4, 0), (0.5, 20), (0.6, 40), (0.45, -30)])
def test_plane_fit_robust_to_2mm_depth_noise(dist, tilt):
    R, t = _true_pose(dist, tilt, -15)
    H, depth, K = _scene(R, t, noise_std=0.002, seed=int(dist * 100) + tilt)
    pose = pose_plane_fit(H, depth, K, *TPL_PX)
    assert pose.ok
    assert np.linalg.norm(pose.p_cam_obj - t) < 0.003
    assert np.degrees(geodesic_angle_rad(pose.R_cam_obj, R)) < 1.5


def test_missing_depth_is_reported():
    R, t = _true_pose(0.5, 10, 0)
    H, depth, K = _scene(R, t)
    depth[:] = np.nan
    assert pose_three_point(H, depth, K, *TPL_PX).reason == "no valid depth at a reference point"
    assert not pose_plane_fit(H, depth, K, *TPL_PX).ok


def test_euler_conventions():
    R = rpy_to_matrix(0.2, -0.3, 2.5)  # yaw beyond 90 deg: eq6's atan loses the quadrant
    assert euler_zyx(R) == pytest.approx([0.2, -0.3, 2.5])
    theta, phi, psi = euler_paper_eq6(R)
    assert phi == pytest.approx(-0.3)  # eq6's φ is the standard pitch
    assert psi == pytest.approx(2.5 - np.pi)  # atan(i_y/i_x) folds the yaw into (−90°, 90°)
    assert theta != pytest.approx(0.2)  # atan(j_z) is not the standard roll
    assert quat_to_matrix(quaternion_wxyz(R)) == pytest.approx(R)
