"""The sweep console (issue 41, item 2): the run directory said at the start, one sweep-wide
progress line, a closing table with each point's outcomes (and verdicts for a stability map), the
same in --json, and Ctrl-C saying where the run is and how to resume it."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pandas as pd
from typer.testing import CliRunner

from sdlrun.cli import app
from tests.conftest import ROOT

HOLD = ROOT / "configs" / "smoke" / "hold_step.yaml"


def test_a_sweep_says_its_directory_then_one_progress_line_then_a_table_of_points(tmp_path):
    res = CliRunner().invoke(app, ["simulate", str(HOLD), "--sweep", "controller.admittance.B_d=20:60:20",
                                   "--out", str(tmp_path / "s"), "effort.enabled=false", "output.plots=none"])
    assert res.exit_code == 0, res.output
    lines = res.output.splitlines()
    assert lines[0] == f"run directory: {tmp_path / 's'} (3 points)"
    progress = [ln for ln in lines if ln.startswith(("sweep:", "trial "))]
    assert progress and all(ln.startswith("sweep: point ") for ln in progress)  # never a point's own line
    assert progress[-1].startswith("sweep: point 3/3, trials 3/3; not completed: none")
    table = pd.read_csv(tmp_path / "s" / "sweep.csv")
    assert list(table["outcomes"]) == ["ok 1"] * 3


def test_a_stability_sweeps_expected_unstable_points_are_not_failures_and_carry_their_verdicts(tmp_path):
    res = CliRunner().invoke(app, ["simulate", "configs/contact_stability.yaml", "sweep=null",
                                   "contact.stiffness_N_m=20000", "sensor.latency_s=0.006",
                                   "--sweep", "controller.admittance.M_d=1.5", "--out", str(tmp_path / "m"), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    point = doc["points"][0]
    assert point["outcomes"] == "unstable 1" and point["contact_verdict"] == "unstable"
    assert point["predicted_stable"] is False and point["stable"] is False
    assert "not completed: unstable (expected) 1" in res.stderr


def test_ctrl_c_says_where_the_run_is_and_resume_completes_it(tmp_path):
    out = tmp_path / "r"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    cmd = [str(Path(sys.executable).parent / "sdlrun"), "simulate", str(HOLD), "--trials", "6", "--out", str(out),
           "effort.enabled=false", "output.plots=none"]
    # a shell without job control starts background jobs with SIGINT ignored, and a child inherits
    # that: give the run the default disposition, as a terminal's Ctrl-C finds it
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, cwd=ROOT,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    seen = []
    for line in proc.stdout:  # no clock: the first finished trial is the cue
        seen.append(line.rstrip())
        if line.startswith("trial "):
            proc.send_signal(signal.SIGINT)
            break
    rest, _ = proc.communicate()
    seen += rest.splitlines()
    assert proc.returncode == 130, seen
    assert seen[0] == f"run directory: {out}"
    assert f"interrupted: {out} keeps the finished trials; `sdlrun simulate --resume {out}` completes it" in seen
    assert not any("Traceback" in ln for ln in seen), seen
    done = pd.read_csv(out / "metrics.csv") if (out / "metrics.csv").is_file() else None
    assert done is None or len(done) < 6  # it did stop early
    res = CliRunner().invoke(app, ["simulate", "--resume", str(out)])
    assert res.exit_code == 0, res.output
    assert len(pd.read_csv(out / "metrics.csv")) == 6
