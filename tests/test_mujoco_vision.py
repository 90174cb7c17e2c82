"""evaluate-vision rendered by MuJoCo (camera.renderer: mujoco; EGL on the CPU): the cover where the
truth says, depth in metres along the camera's z, and the detector's scores beside TinyRenderer's."""

from __future__ import annotations

import math
import os

import numpy as np
import pandas as pd
import pytest

from sdlrun.cli import app
from tests.conftest import ROOT

pytest.importorskip("mujoco")  # MUJOCO_GL: set in conftest before any import

VISION = str(ROOT / "configs" / "smoke" / "vision.yaml")


@pytest.fixture(scope="module")
def scene():
    from sdlrun.experiment.loader import load_experiment
    from sdlrun.experiment.settings.sim import camera_spec
    from sdlrun.sim.cover import cover_template

    exp = load_experiment(VISION, ["camera.renderer=mujoco"])
    o = exp.object
    cover = cover_template(o.texture, o.size_m[1], o.size_m[2])
    try:
        from sdlrun.sim.mujoco.vision import MujocoVisionScene

        s = MujocoVisionScene(o.size_m, math.radians(o.yaw_deg), cover, cover, camera_spec(exp))
    except Exception as e:  # noqa: BLE001 - no EGL on this machine: say so (make test prints the reason)
        pytest.skip(f"MuJoCo cannot render here (MUJOCO_GL={os.environ.get('MUJOCO_GL')}): {e}")
    with s:
        yield s, camera_spec(exp), o


def test_the_cover_is_rendered_where_the_truth_puts_it(scene):
    """Straight in front of the cover at 0.5 m: the non-background pixels fill the projected truth
    outline (IoU), and the depth at the image centre is the distance to the cover (m)."""
    import cv2

    from sdlrun.sim.spec import Light, look_at
    from sdlrun.vision.overlay import cover_quad_px

    s, spec, o = scene
    T_cov = s.T_W_cover
    T_cam = look_at(T_cov[:3, 3] + 0.5 * T_cov[:3, 2], T_cov[:3, 3])
    fr = s.render(spec, T_cam, None, Light((0.0, 0.0, 1.0), 0.8, 0.3))
    quad = cover_quad_px(spec.K, np.linalg.inv(T_cam) @ T_cov, o.size_m[1], o.size_m[2])
    truth = np.zeros(fr.depth_m.shape, np.uint8)
    cv2.fillPoly(truth, [np.round(quad).astype(np.int32)], 1)
    seen = np.isfinite(fr.depth_m).astype(np.uint8)  # the book (the cover is its nearest face)
    iou = (truth & seen).sum() / (truth | seen).sum()
    assert iou > 0.97, iou
    h, w = fr.depth_m.shape
    assert fr.depth_m[h // 2, w // 2] == pytest.approx(0.5 - 2e-4, abs=1e-3)
    assert np.isnan(fr.depth_m[5, 5]) and (fr.rgb[5, 5] > 240).all()  # background: no depth, white


def test_mujoco_frames_are_detected_as_well_as_tinyrenderer_frames(runner, tmp_path):
    scores = {}
    for renderer in ("tiny", "mujoco"):
        out = tmp_path / renderer
        res = runner.invoke(app, ["evaluate-vision", VISION, "--frames", "12", "--out", str(out), "--set",
                                  f"camera.renderer={renderer}", "--set", "vision.overlays=0"])
        assert res.exit_code == 0, res.output
        scores[renderer] = pd.read_csv(out / "frames.csv")
    mj, tiny = scores["mujoco"], scores["tiny"]
    assert list(mj.object_present) == list(tiny.object_present)  # the same seeded frames
    pos = mj[mj.object_present]
    assert pos.correct.all() and not mj[~mj.object_present].detected.any()
    assert pos.pos_error_cm.median() < 0.5 and pos.rot_error_deg.median() < 2.0
    res = runner.invoke(app, ["report", str(tmp_path / "tiny"), str(tmp_path / "mujoco"), "--out", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    md = (tmp_path / "r" / "report.md").read_text()  # frames of two renderers are never pooled
    assert "## Table I: vision and grasping (camera.renderer tiny)" in md
    assert "## Table I: vision and grasping (camera.renderer mujoco)" in md and "MuJoCo (EGL, CPU)" in md


def test_without_an_opengl_platform_the_renderer_is_refused_in_one_line(runner, tmp_path, monkeypatch):
    """MuJoCo aborts a process whose renderer finds no OpenGL: the probe runs in a child, first."""
    from sdlrun.sim.mujoco.importer import rendering_problem

    monkeypatch.setenv("MUJOCO_GL", "osmesa")  # not installed on these machines
    rendering_problem.cache_clear()
    try:
        res = runner.invoke(app, ["evaluate-vision", VISION, "--frames", "2", "--out", str(tmp_path / "o"),
                                  "--set", "camera.renderer=mujoco"])
    finally:
        rendering_problem.cache_clear()
    assert res.exit_code == 2, res.output
    assert res.output.startswith("camera.renderer: mujoco: MuJoCo cannot render here (MUJOCO_GL=osmesa)")
    assert not (tmp_path / "o").exists()
