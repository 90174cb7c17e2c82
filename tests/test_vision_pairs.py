"""`evaluate-vision --pairs`: stages 1-3 on photograph pairs with known homographies."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pytest
from skimage import data as skdata

from sdlrun.cli import app
from sdlrun.core.geometry.frames import rot_y
from sdlrun.core.geometry.planar_pose import plane_homography

CONFIG = "configs/smoke/vision.yaml"


def tilt_H(deg: float, tpl_wh=(512, 512), out_wh=(800, 700), f=600.0, width_m=0.5, dist_m=1.0) -> np.ndarray:
    """Template px → scene px for the template as a plane turned by ``deg`` about its vertical axis."""
    K = np.array([[f, 0, out_wh[0] / 2], [0, f, out_wh[1] / 2], [0, 0, 1]])
    R_cam_obj = rot_y(math.radians(deg)) @ np.diag([1.0, -1.0, -1.0])  # cover facing the camera
    s = width_m / tpl_wh[0]
    return plane_homography(K, R_cam_obj, [0, 0, dist_m], (s, s), tpl_wh)


def write_pair(d: Path, name: str, tpl: np.ndarray, H: np.ndarray, out_wh, points: bool = True) -> dict:
    cv2.imwrite(str(d / "template.png"), cv2.cvtColor(tpl, cv2.COLOR_RGB2BGR))
    scene = cv2.warpPerspective(tpl, H, out_wh, borderValue=(90, 90, 90))
    cv2.imwrite(str(d / f"{name}.png"), cv2.cvtColor(scene, cv2.COLOR_RGB2BGR))
    np.savetxt(d / f"{name}_H.txt", H)
    row = {"template": "template.png", "scene": f"{name}.png", "H": f"{name}_H.txt", "points": ""}
    if points:
        rng = np.random.default_rng(0)
        p = rng.uniform(50, 460, (20, 2))
        q = np.column_stack([p, np.ones(20)]) @ H.T
        np.savetxt(d / f"{name}_pts.txt", np.column_stack([p, q[:, :2] / q[:, 2:]]))
        row["points"] = f"{name}_pts.txt"
    return row


@pytest.fixture(scope="module")
def pairs_dir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("pairs")
    tpl = skdata.astronaut()
    rows = [write_pair(d, "mild", tpl, tilt_H(25), (800, 700)),
            write_pair(d, "large", tpl, np.diag([2.6, 2.6, 1.0]) @ tilt_H(20, out_wh=(654, 538)), (1700, 1400))]
    pd.DataFrame(rows).to_csv(d / "pairs.csv", index=False)
    return d


@pytest.fixture(scope="module")
def steep_dir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("steep")
    pd.DataFrame([write_pair(d, "steep", skdata.astronaut(), tilt_H(75), (800, 700))]).to_csv(d / "pairs.csv",
                                                                                             index=False)
    return d


def _run(runner, pairs: Path, out: Path, *sets: str) -> pd.DataFrame:
    args = ["evaluate-vision", CONFIG, "--pairs", str(pairs), "--out", str(out)]
    for s in sets:
        args += ["--set", s]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    return pd.read_csv(out / "pairs.csv")


def test_sift_and_orb_recover_known_homographies(runner, pairs_dir, tmp_path):
    sift = _run(runner, pairs_dir, tmp_path / "sift")
    assert sift.detected.all()
    assert (sift.corner_error_px < 1.0).all(), sift
    assert (sift.transfer_error_px < 1.0).all()
    orb = _run(runner, pairs_dir, tmp_path / "orb", "vision.pairs.detector=orb")
    assert orb.loc[0, "detected"] and orb.loc[0, "corner_error_px"] < 3.0, orb
    s = pd.read_csv(tmp_path / "sift" / "pairs_summary.csv")
    assert s.loc[0, "pairs"] == 2 and s.loc[0, "estimated"] == 2 and s.loc[0, "recovered_5px"] == 2
    assert list(sift.scale.round(6)) == [1.0, round(1000 / 1700, 6)]  # long side to 1000 px, never enlarged


def test_a_pair_with_partial_overlap_is_scored_not_rejected_by_object_gates(runner, tmp_path):
    """Half of the template lies outside the scene: an object detector would refuse it ("far outside"),
    an image pair is still a pair; its estimated homography is scored."""
    d = tmp_path / "partial"
    d.mkdir()
    tpl = skdata.astronaut()
    H = np.array([[1.6, 0.05, -420.0], [0.02, 1.6, -300.0], [0.0, 0.0002, 1.0]])  # zoom in, shifted out of view
    pd.DataFrame([write_pair(d, "partial", tpl, H, (640, 480))]).to_csv(d / "pairs.csv", index=False)
    r = _run(runner, d, tmp_path / "out")
    assert r.loc[0, "estimated"] and r.loc[0, "gates"] == "ok", r.loc[0, "reason"]
    assert r.loc[0, "transfer_error_px"] < 2.0 and r.loc[0, "corner_error_px"] < 5.0


def test_steep_view_needs_asift(runner, steep_dir, tmp_path):
    sift = _run(runner, steep_dir, tmp_path / "sift")
    assert not sift.loc[0, "detected"]
    asift = _run(runner, steep_dir, tmp_path / "asift", "vision.pairs.detector=asift")
    assert asift.loc[0, "detected"], asift.loc[0, "reason"]
    assert asift.loc[0, "corner_error_px"] < 5.0 and asift.loc[0, "transfer_error_px"] < 3.0


def test_bad_pairs_file_names_line_and_column(runner, pairs_dir, tmp_path):
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "pairs.csv").write_text("template,scene,H\n" + f"{pairs_dir}/template.png,{pairs_dir}/mild.png,"
                                   f"{pairs_dir}/mild_H.txt\n" + "nope.png,also.png,\n")
    (bad / "H.txt").write_text("1 2\n3 4\n")
    out = tmp_path / "out"
    res = runner.invoke(app, ["evaluate-vision", CONFIG, "--pairs", str(bad), "--out", str(out),
                              "--allow-absolute-paths"])
    assert res.exit_code == 2
    assert f"{bad / 'pairs.csv'}:3: template: nope.png: file not found" in res.output
    assert f"{bad / 'pairs.csv'}:3: H: empty" in res.output
    assert not out.exists()


def test_real_photo_pair_with_measured_ground_truth(runner, tmp_path):
    """Middlebury 'Motorcycle' (scikit-image's stereo_motorcycle): a real rectified photo pair whose
    structured-light disparity gives ground-truth correspondences, (x, y) -> (x - d, y). The template
    is the textured back wall (planar in part: disparity 8-14 px across it); H is the least-squares
    homography of its correspondences, so the transfer error is the fair measure."""
    left, right, disp = skdata.stereo_motorcycle()
    d = tmp_path / "moto"
    d.mkdir()
    crop = left[0:105, 0:330]
    cv2.imwrite(str(d / "template.png"), cv2.cvtColor(crop, cv2.COLOR_RGB2BGR))
    cv2.imwrite(str(d / "scene.png"), cv2.cvtColor(right, cv2.COLOR_RGB2BGR))
    ys, xs = np.mgrid[5:100:10, 5:325:10]
    dv = disp[ys, xs]
    ok = np.isfinite(dv) & (dv > 0) & (dv < 1e3)
    pt = np.column_stack([xs[ok], ys[ok]]).astype(float)
    ps = np.column_stack([xs[ok] - dv[ok], ys[ok]]).astype(float)
    H, _ = cv2.findHomography(pt, ps, 0)
    np.savetxt(d / "H.txt", H)
    np.savetxt(d / "points.txt", np.column_stack([pt, ps]))
    pd.DataFrame([{"template": "template.png", "scene": "scene.png", "H": "H.txt", "points": "points.txt"}]).to_csv(
        d / "pairs.csv", index=False)
    r = _run(runner, d, tmp_path / "out", "vision.image_scale=1.0")
    assert r.loc[0, "detected"], r.loc[0, "reason"]
    assert r.loc[0, "transfer_error_px"] < 1.5 and r.loc[0, "corner_error_px"] < 3.0


def test_pairs_run_has_overlays_and_its_report_section(runner, pairs_dir, tmp_path):
    out = tmp_path / "run"
    r = _run(runner, pairs_dir, out)
    assert (out / "overlays" / "pair_000.png").stat().st_size > 10_000 and (out / "overlays" / "pair_001.png").is_file()
    assert (r.template_ms > 0).all() and (r.latency_ms > 0).all()
    res = runner.invoke(app, ["report", str(out), "--out", str(tmp_path / "rep")])
    assert res.exit_code == 0, res.output
    md = (tmp_path / "rep" / "report.md").read_text()
    assert "## Image pairs (smoke_vision)" in md and "**2/2 recovered** within 5 px" in md
    assert "| 0 | mild.png |" in md and "| recovered |" in md
    assert (tmp_path / "rep" / "figures" / "pairs0_pair000.png").is_file()
