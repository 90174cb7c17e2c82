"""Vision on rendered PyBullet pixels: intrinsics vs segmentation, pose vs simulator truth, negatives."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sdlrun.core.geometry.frames import geodesic_angle_rad, inverse, rot_z, transform
from sdlrun.core.geometry.planar_pose import pose_plane_fit, pose_three_point
from sdlrun.experiment.settings import defaults
from sdlrun.experiment.settings.sim import camera_spec
from sdlrun.experiment.settings.vision import detector_settings
from sdlrun.sim.bullet.book import add_book
from sdlrun.sim.bullet.camera import render
from sdlrun.sim.bullet.native import pb
from sdlrun.sim.cover import T_W_cover, cover_template
from sdlrun.sim.spec import look_at
from sdlrun.vision.features import Matcher, Template, detect, make_detector, to_gray
from sdlrun.vision.homography import estimate

SIZE = (0.03, 0.15, 0.21)

CAMERA = camera_spec(defaults())
DETECTOR = detector_settings(defaults())


@pytest.fixture(scope="module")
def scene():
    cid = pb.connect(pb.DIRECT)
    tpl = cover_template("astronaut", SIZE[1], SIZE[2])
    T_book = transform(rot_z(0.1), np.array([0.8, 0.0, 0.5]))
    body = add_book(cid, SIZE, T_book, tpl)
    yield cid, Template(tpl), T_W_cover(T_book, SIZE), body
    pb.disconnect(cid)


def _view(T_cov, dist, ang_deg, elev=0.05):
    a = np.radians(ang_deg)
    n, right = T_cov[:3, 2], T_cov[:3, 0]
    eye = T_cov[:3, 3] + dist * (np.cos(a) * n + np.sin(a) * right) + np.array([0, 0, elev])
    return look_at(eye, T_cov[:3, 3])


def _detect(frame, tpl):
    scene = detect(make_detector("sift", 2000), to_gray(frame.rgb))
    src, dst = Matcher(False, "flann", 0.75).match(tpl.features("sift", 2000), scene)
    return estimate(src, dst, tpl.corners_px, (frame.rgb.shape[1], frame.rgb.shape[0]))


def test_projected_corners_match_segmentation(scene):
    cid, tpl, T_cov, body = scene
    spec = CAMERA
    T_cam = _view(T_cov, 0.5, 0, elev=0.0)  # head-on: the book's sides are out of view
    fr = render(cid, spec, T_cam)
    # cover corners in the world → camera → pixels with the derived intrinsics
    w, h = SIZE[1] / 2, SIZE[2] / 2
    corners = [T_cov @ np.array([sx * w, sy * h, 0, 1]) for sx, sy in ((-1, 1), (1, 1), (1, -1), (-1, -1))]
    T_cw = inverse(T_cam)
    uv = []
    for c in corners:
        p = (T_cw @ c)[:3]
        uv.append((fr.K @ (p / p[2]))[:2])
    uv = np.array(uv)
    ys, xs = np.nonzero(fr.segmentation == body)
    assert abs(xs.min() - uv[:, 0].min()) <= 1.5 and abs(xs.max() + 1 - uv[:, 0].max()) <= 1.5
    assert abs(ys.min() - uv[:, 1].min()) <= 1.5 and abs(ys.max() + 1 - uv[:, 1].max()) <= 1.5


@pytest.mark.parametrize("dist,ang", [(0.4, 0), (0.5, 20), (0.6, 40), (0.45, -35)])
def test_pose_on_rendered_frames(scene, dist, ang):
    cid, tpl, T_cov, _ = scene
    T_cam = _view(T_cov, dist, ang)
    truth = inverse(T_cam) @ T_cov
    clean = render(cid, CAMERA, T_cam)
    res = _detect(clean, tpl)
    assert res.ok, res.reason
    p3 = pose_three_point(res.H, clean.depth_m, clean.K, tpl.width_px, tpl.height_px)
    assert np.linalg.norm(p3.p_cam_obj - truth[:3, 3]) < 0.01
    assert np.degrees(geodesic_angle_rad(p3.R_cam_obj, truth[:3, :3])) < 3.0
    noisy = render(cid, replace(CAMERA, depth_noise_std_m=0.002), T_cam,
                   rng=np.random.default_rng(int(dist * 100) + ang + 50))
    pf = pose_plane_fit(res.H, noisy.depth_m, noisy.K, tpl.width_px, tpl.height_px)
    assert np.linalg.norm(pf.p_cam_obj - truth[:3, 3]) < 0.003
    assert np.degrees(geodesic_angle_rad(pf.R_cam_obj, truth[:3, :3])) < 1.5


def test_negative_frames(scene):
    cid, tpl, T_cov, _ = scene
    # looking away from the book: nothing there
    T_away = look_at(np.array([0.3, 0.0, 0.5]), np.array([0.3, 2.0, 0.5]))
    assert not _detect(render(cid, CAMERA, T_away), tpl).ok
    # a distractor book with another photograph
    other = Template(cover_template("coffee", SIZE[1], SIZE[2]))
    fr = render(cid, CAMERA, _view(T_cov, 0.5, 10))
    assert not _detect(fr, other).ok


def test_detector_end_to_end_and_base_frame(scene):
    from sdlrun.vision.pipeline import Detector

    cid, tpl, T_cov, _ = scene
    T_cam = _view(T_cov, 0.5, 25)
    fr = render(cid, CAMERA, T_cam)
    det = Detector(tpl, DETECTOR)(fr.rgb, fr.depth_m, fr.K, T_base_cam=T_cam)  # world as the base frame here
    assert det.found, det.reason
    assert np.linalg.norm(det.T_base_obj[:3, 3] - T_cov[:3, 3]) < 0.003
    assert np.degrees(geodesic_angle_rad(det.T_base_obj[:3, :3], T_cov[:3, :3])) < 1.0
    assert set(det.timings_ms) >= {"features", "matching", "homography", "pose", "total"}


@pytest.mark.parametrize("rgb,depth,reason", [
    (np.zeros((0, 0, 3), np.uint8), np.zeros((0, 0)), "empty frame"),
    (np.zeros((480, 640, 3), np.uint8), np.ones((480, 640)), "no contrast"),
    (np.full((480, 640, 3), 255, np.uint8), np.ones((480, 640)), "no contrast"),
    (np.random.default_rng(0).integers(0, 255, (480, 640, 3)).astype(np.uint8), np.full((480, 640), np.nan),
     "no valid depth"),
    (np.random.default_rng(0).integers(0, 255, (480, 640, 3)).astype(np.uint8), np.ones((240, 320)),
     "does not match"),
    (np.random.default_rng(0).random((480, 640, 3)), np.ones((480, 640)), "not uint8"),
    (None, None, "missing image"),
])
def test_malformed_frames_give_no_detection(scene, rgb, depth, reason):
    from sdlrun.vision.pipeline import Detector

    det = Detector(scene[1], DETECTOR)(rgb, depth, CAMERA.K)
    assert not det.found and reason in det.reason


def test_detection_does_not_depend_on_earlier_detections(scene):
    """OpenCV's process-wide RNG (FLANN trees, RANSAC) must not leak between frames or trials."""
    import cv2

    from sdlrun.vision.pipeline import Detector

    cid, tpl, T_cov, _ = scene
    a = render(cid, CAMERA, _view(T_cov, 0.45, 10))
    b = render(cid, CAMERA, _view(T_cov, 0.55, -30))
    fresh = Detector(Template(tpl.gray), DETECTOR)(b.rgb, b.depth_m, b.K)
    d = Detector(Template(tpl.gray), DETECTOR)
    d(a.rgb, a.depth_m, a.K)
    cv2.setRNGSeed(4242)  # and whatever else used the RNG in between
    cv2.findHomography(np.random.rand(30, 2).astype(np.float32), np.random.rand(30, 2).astype(np.float32), cv2.RANSAC)
    after = d(b.rgb, b.depth_m, b.K)
    assert fresh.found and after.found and fresh.inliers == after.inliers
    assert np.array_equal(fresh.T_cam_obj, after.T_cam_obj)
