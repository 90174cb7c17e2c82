"""`sdlrun evaluate-vision` on the CI smoke config: files, precision and recall from both classes."""

from pathlib import Path

import pandas as pd

from sdlrun.cli import app

ROOT = Path(__file__).resolve().parent.parent


def test_evaluate_vision_smoke(tmp_path, runner):
    out = tmp_path / "ev"
    res = runner.invoke(app, ["evaluate-vision", str(ROOT / "configs/smoke/vision.yaml"), "--frames", "12",
                              "--out", str(out)])
    assert res.exit_code == 0, res.output
    frames = pd.read_csv(out / "frames.csv")
    assert list(frames.columns[:8]) == ["frame", "object_present", "detected", "correct", "pos_error_cm",
                                        "rot_error_deg", "latency_ms", "inliers"]
    assert len(frames) == 12 and frames.object_present.any() and (~frames.object_present).any()
    s = pd.read_csv(out / "summary.csv").iloc[0]
    assert s.positives + s.negatives == 12 and s.negatives > 0
    assert s.precision == s.correct / s.detected and s.recall == s.correct / s.positives
    assert s.false_positives == 0 and s.recall >= 0.9
    assert s.pos_error_cm_mean < 1.0 and s.rot_error_deg_mean < 3.0


def test_evaluate_vision_bad_config(tmp_path, runner):
    res = runner.invoke(app, ["evaluate-vision", str(ROOT / "configs/smoke/vision.yaml"), "--set", "vision.ratio=2",
                              "--out", str(tmp_path / "x")])
    assert res.exit_code == 2 and "--set vision.ratio" in res.output and not (tmp_path / "x").exists()
