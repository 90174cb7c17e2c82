"""One schedule for a sweep (issue 41, item 1): every (point, trial) pair in one process pool gives
the serial run's files byte for byte, and --resume of a sweep keeps each point's finished trials."""

from __future__ import annotations

import filecmp

from typer.testing import CliRunner

from sdlrun.cli import app
from tests.conftest import ROOT

HOLD = ROOT / "configs" / "smoke" / "hold_step.yaml"


def _sweep(out, *extra: str):
    res = CliRunner().invoke(app, ["simulate", str(HOLD), "--sweep", "controller.admittance.B_d=30,60,90",
                                   "--trials", "2", "--out", str(out), "--quiet", "effort.enabled=false",
                                   "output.plots=none", *extra])
    assert res.exit_code == 0, res.output


def test_the_pooled_sweep_writes_the_serial_sweeps_files(tmp_path):
    _sweep(tmp_path / "serial")
    _sweep(tmp_path / "pooled", "--workers", "2")
    files = ["sweep.csv"] + [f"points/p00{i}/{f}" for i in range(3) for f in ("metrics.csv", "summary.csv")]
    same, diff, missing = filecmp.cmpfiles(tmp_path / "serial", tmp_path / "pooled", files, shallow=False)
    assert (diff, missing) == ([], []) and len(same) == len(files)


def test_a_pooled_sweep_resumes_pair_by_pair(tmp_path):
    out = tmp_path / "s"
    _sweep(out, "--workers", "2")
    (out / "points" / "p001" / "trials" / "0001" / "result.json").unlink()  # one pair lost
    res = CliRunner().invoke(app, ["simulate", "--resume", str(out), "--workers", "2", "--quiet"])
    assert res.exit_code == 0, res.output
    _sweep(tmp_path / "fresh")
    assert filecmp.cmp(out / "points" / "p001" / "metrics.csv", tmp_path / "fresh" / "points" / "p001" / "metrics.csv",
                       shallow=False)
