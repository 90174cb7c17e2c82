"""What a user sees and gets: a quiet console, readable files, the end-of-run summary and its JSON."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pandas as pd
import pytest

from sdlrun.rundir.units import unit_of
from tests.conftest import ROOT

HOLD = str(ROOT / "configs" / "smoke" / "hold_step.yaml")
GRASP = str(ROOT / "configs" / "smoke" / "grasp.yaml")


def run_cli(*args, umask: int = 0o022) -> subprocess.CompletedProcess:
    """The CLI in a fresh process (C-level output is only visible there), under ``umask``."""
    code = f"import os, sys; os.umask({umask}); from sdlrun.cli import app; sys.argv = ['sdlrun'] + sys.argv[1:]; app()"
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, cwd=ROOT, timeout=600)


@pytest.fixture(scope="module")
def quiet_grasp(tmp_path_factory):
    out = tmp_path_factory.mktemp("console") / "g"
    return out, run_cli("simulate", GRASP, "--out", str(out), "--quiet", "--set", "output.plots=first")


def test_a_quiet_run_prints_only_its_summary_and_no_pybullet_lines(quiet_grasp):
    out, p = quiet_grasp
    assert p.returncode == 0, p.stderr
    text = p.stdout + p.stderr
    for noise in ("b3Warning", "pybullet build time", "No inertial data", "base_link"):
        assert noise not in text, noise
    assert p.stderr == ""
    lines = p.stdout.splitlines()
    assert lines[0] == "outcomes: success 1; completed 100 % (1/1; Wilson 95 %: 20.7–100 %)"  # the report's spelling
    assert lines[-1] == f"results: {out}"
    assert not any(line.startswith("trial ") for line in lines)  # per-trial rows only with --verbose


def test_output_files_and_directories_follow_the_umask(quiet_grasp):
    out, _ = quiet_grasp
    files = [p for p in out.rglob("*") if p.is_file()]
    dirs = [out] + [p for p in out.rglob("*") if p.is_dir()]
    assert any(p.suffix == ".png" for p in files) and any(p.suffix == ".csv" for p in files)
    assert {oct(p.stat().st_mode & 0o777) for p in files} == {oct(0o644)}
    assert {oct(p.stat().st_mode & 0o777) for p in dirs} == {oct(0o755)}


def test_umask_077_keeps_files_private(tmp_path):
    from sdlrun.rundir.directory import write_atomic

    old = os.umask(0o077)
    try:
        p = write_atomic(tmp_path / "a" / "x.csv", "a,b\n")
    finally:
        os.umask(old)
    assert p.stat().st_mode & 0o777 == 0o600


def test_json_summary_on_stdout_and_everything_else_on_stderr(tmp_path):
    p = run_cli("simulate", HOLD, "--out", str(tmp_path / "h"), "--trials", "2", "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["run_dir"] == str(tmp_path / "h") and d["trials"] == 2 and d["outcomes"] == {"ok": 2}
    assert d["completion"]["completed"] == 2 and d["completion"]["pct"] == 100.0
    lo, hi = d["completion"]["wilson95_pct"]
    assert 34.0 < lo < 35.0 and hi == 100.0  # Wilson, k = n = 2: n / (n + z^2) = 34.2 %
    m = pd.read_csv(tmp_path / "h" / "metrics.csv")  # 9 significant digits
    assert d["metrics"]["max_deviation_cm"]["mean"] == pytest.approx(m.max_deviation_cm.mean(), rel=1e-8)
    assert d["metrics"]["max_deviation_cm"]["unit"] == "cm"
    assert "trial 1 done (2/2)" in p.stderr


def test_verbose_adds_one_row_per_trial(tmp_path):
    p = run_cli("simulate", HOLD, "--out", str(tmp_path / "h"), "--trials", "2", "--quiet", "--verbose")
    assert p.returncode == 0, p.stderr
    rows = [line.split() for line in p.stdout.splitlines()]
    assert rows[0][:2] == ["trial", "outcome"] and rows[1][:2] == ["0", "ok"] and rows[2][:2] == ["1", "ok"]


def test_summary_csv_has_units_and_counts_in_their_own_columns(tmp_path):
    from sdlrun.rundir.summary import SUMMARY_FILE_COLUMNS, run_summary_frame

    m = pd.DataFrame({"trial": [0, 1, 2], "outcome": ["success", "no_detection", "success"],
                      "grasp_success": [True, False, True], "settling_time_s": [1.0, float("nan"), 2.0]})
    s = run_summary_frame(m).set_index("name")
    assert tuple(s.reset_index().columns) == SUMMARY_FILE_COLUMNS
    assert s.loc["outcome_success", "count"] == 2 and s.loc["outcome_no_detection", "count"] == 1
    assert pd.isna(s.loc["outcome_success", "mean"]) and s.loc["outcome_success", "n"] == 3
    assert s.loc["settling_time_s", "unit"] == "s" and s.loc["settling_time_s", "n"] == 2
    assert s.loc["settling_time_s", "mean"] == 1.5 and pd.isna(s.loc["settling_time_s", "count"])
    assert s.loc["grasp_success", "mean"] == pytest.approx(2 / 3)


@pytest.mark.parametrize("name, unit", [("peak_jerk_m_s3", "m/s³"), ("force_tracking_rmse_N", "N"),
                                        ("apparent_K_N_m", "N/m"), ("apparent_B_Ns_m", "N s/m"),
                                        ("settling_time_s", "s"), ("max_deviation_cm", "cm"),
                                        ("peak_speed_m_s", "m/s"), ("model_rmse_pct_of_peak", "% of peak"),
                                        ("steps", ""), ("damping_ratio", ""), ("tau1_Nm", "N m")])
def test_units_come_from_the_name(name, unit):
    assert unit_of(name) == unit


def test_gui_without_a_display_is_refused_before_anything_runs(tmp_path, runner, monkeypatch):
    from sdlrun.cli import app

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    res = runner.invoke(app, ["simulate", HOLD, "--gui", "--out", str(tmp_path / "g")])
    assert res.exit_code == 2 and "--gui needs a display" in res.output
    assert not (tmp_path / "g").exists()


def test_help_shows_clean_placeholders_and_examples_that_fit_the_command(runner):
    from sdlrun.cli import app

    sim = runner.invoke(app, ["simulate", "--help"], env={"COLUMNS": "200"}).output
    for placeholder in ("KEY=VALUE", "local|ray", "RUN_DIR", "HOST:PORT"):
        assert placeholder in sim, placeholder
    assert "list[str]" not in sim and "<int range>" not in sim
    assert "<bool>" not in sim  # no flag shows a value placeholder, Typer's own --help included
    vis = runner.invoke(app, ["evaluate-vision", "--help"], env={"COLUMNS": "200"}).output
    assert "--set vision.detector=orb" in vis and "controller.admittance" not in vis
    top = runner.invoke(app, ["--help"], env={"COLUMNS": "200"}).output
    assert "--install-completion" in top and "<bool>" not in top


def test_a_metric_some_trials_lack_says_why_in_the_summary():
    """``settling_time_s 1.1 ± 0.14 s (n=2)`` gave no reason for the third trial (issue 29)."""
    from pathlib import Path

    from sdlrun.metrics import lookup
    from sdlrun.rundir.summary import RunSummary

    m = pd.DataFrame({"trial": [0, 1, 2], "outcome": ["ok", "ok", "ok"], "settling_time_s": [1.0, float("nan"), 1.2]})
    line = next(x for x in RunSummary(Path("r"), m).table().splitlines() if "settling_time_s" in x)
    assert line.endswith(f"(n=2 of 3; 1 empty: {lookup('settling_time_s').missing})"), line
    full = pd.DataFrame({"trial": [0, 1], "outcome": ["ok", "ok"], "settling_time_s": [1.0, 1.2]})
    line = next(x for x in RunSummary(Path("r"), full).table().splitlines() if "settling_time_s" in x)
    assert line.endswith("(n=2)"), line


def test_verbose_rows_are_one_line_each_however_wide():
    """Every --verbose column on one line per trial (pandas would wrap a frame at its display width)."""
    from pathlib import Path

    from sdlrun.rundir.summary import TRIAL_COLUMNS, RunSummary

    cols = [c for c in TRIAL_COLUMNS if c not in ("trial", "outcome")]
    m = pd.DataFrame({"trial": [0, 1], "outcome": ["success", "success"], **{c: [1.5, 2.5] for c in cols}})
    lines = RunSummary(Path("r"), m).table(verbose=True).splitlines()
    assert len(lines[0]) > 120 and lines[0].split()[:2] == ["trial", "outcome"]
    assert [x.split()[:2] for x in lines[1:3]] == [["0", "success"], ["1", "success"]] and lines[3] == ""
