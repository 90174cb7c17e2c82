"""The pair matcher's parts (sdlrun.vision.pairs): FGINN against Lowe's test, RootSIFT, the robust fit
with its refits, on constructed inputs whose answers are known."""

import cv2
import numpy as np
import pytest

from sdlrun.core.geometry.planar_pose import apply_h
from sdlrun.experiment.settings import defaults
from sdlrun.experiment.settings.vision import pair_settings
from sdlrun.vision.pairs import PairMatcher, fginn_filter, root_sift


def _dm(q, t, d):
    return cv2.DMatch(q, t, 0, d)


def test_fginn_looks_past_the_same_point_seen_twice():
    """Scene feature 0's two nearest template descriptors are one point found in two simulated views
    (3 px apart): Lowe's ratio 10/10.5 rejects it, FGINN compares with the first neighbour beyond
    10 px (d = 20) and keeps it. Feature 1 is ambiguous between two distinct points: both reject."""
    tpl = np.array([[100, 100], [103, 100], [300, 50], [500, 400], [510, 400]], float)
    knn = [[_dm(0, 0, 10.0), _dm(0, 1, 10.5), _dm(0, 2, 20.0)],
           [_dm(1, 3, 10.0), _dm(1, 2, 10.4), _dm(1, 4, 30.0)]]
    si, ti, r = fginn_filter(knn, tpl, 0.8, None)
    assert si.size == 0
    si, ti, r = fginn_filter(knn, tpl, 0.8, 10.0)
    assert si.tolist() == [0] and ti.tolist() == [0] and r.tolist() == pytest.approx([0.5])


def test_matches_come_best_ratio_first():
    tpl = np.array([[0, 0], [100, 0], [200, 0], [300, 0]], float)
    knn = [[_dm(0, 0, 7.0), _dm(0, 1, 10.0)], [_dm(1, 2, 2.0), _dm(1, 3, 10.0)], [_dm(2, 1, 5.0), _dm(2, 0, 10.0)]]
    si, _, r = fginn_filter(knn, tpl, 0.8, 10.0)
    assert si.tolist() == [1, 2, 0] and r.tolist() == pytest.approx([0.2, 0.5, 0.7])


def test_root_sift_compares_by_the_hellinger_kernel():
    rng = np.random.default_rng(0)
    a, b = rng.uniform(0, 50, (2, 128)).astype(np.float32)
    ra, rb = root_sift(np.stack([a, b]))
    assert np.linalg.norm(ra) == pytest.approx(1.0, abs=1e-6)  # √(a/‖a‖₁) has unit L2 norm
    hellinger = np.sum(np.sqrt(a / a.sum() * b / b.sum()))
    assert np.linalg.norm(ra - rb) ** 2 == pytest.approx(2 - 2 * hellinger, abs=1e-5)


def _matcher(**over):
    s = pair_settings(defaults())
    from dataclasses import replace

    return PairMatcher(replace(s, **over))


def test_robust_fit_recovers_a_homography_through_outliers_and_refits():
    H = np.array([[0.9, 0.1, 40.0], [-0.05, 1.1, 20.0], [2e-4, 1e-4, 1.0]])
    rng = np.random.default_rng(1)
    src = rng.uniform(0, 500, (120, 2))
    dst = apply_h(H, src) + rng.normal(0, 0.3, (120, 2))
    dst[::3] = rng.uniform(0, 600, (40, 2))  # a third are outliers
    corners = np.array([[0, 0], [500, 0], [500, 500], [0, 500]], float)
    res = _matcher().estimate(src, dst, corners, (800, 600))
    assert res.ok and 75 <= res.inliers <= 82
    err = np.linalg.norm(apply_h(res.H, corners) - apply_h(H, corners), axis=1).max()
    assert err < 0.5  # least-squares refits over 80 points of 0.3 px noise
    few = _matcher().estimate(src[:5], dst[:5], corners, (800, 600))
    assert not few.ok and few.reason == "too few matches (5 < 8)" and not few.estimated


def test_features_are_found_on_the_resized_image_and_mapped_back():
    from skimage import data as skdata

    gray = cv2.cvtColor(skdata.astronaut(), cv2.COLOR_RGB2GRAY)
    big = cv2.resize(gray, None, fx=4, fy=4, interpolation=cv2.INTER_CUBIC)  # 2048 px: searched at 1000
    m = _matcher()
    f_small, s_small, _ = m.features(gray)
    f_big, s_big, _ = m.features(big)
    assert s_small == 1.0 and s_big == pytest.approx(1000 / 2048)
    assert f_big.points_px.max() > 1500  # in the full-resolution frame
    a, b = m.match(f_small, f_big)
    res = m.estimate(a, b, np.array([[0, 0], [512, 0], [512, 512], [0, 512]], float), (2048, 2048))
    H = res.H / res.H[2, 2]
    # pixel centres: x_big = 4 (x + ½) − ½ = 4x + 1.5; SIFT's sub-pixel localisation is good to ~¼ px per image
    assert res.ok and np.allclose(np.diag(H)[:2], 4.0, rtol=2e-3) and np.allclose(H[:2, 2], 1.5, atol=1.0)
    assert np.abs(H[:2, :2] - np.diag([4.0, 4.0])).max() < 0.01 and np.abs(H[2, :2]).max() < 1e-5
