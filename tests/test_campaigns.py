"""Campaigns: executors give identical bytes, a SIGKILLed run resumes to the same result, sweeps,
progress output, and the OMPL-format planner log."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from sdlrun.cli import app

ROOT = Path(__file__).resolve().parent.parent
CONFIG = "configs/smoke/hold_step.yaml"
FAST = ["--set", "effort.enabled=false", "--set", "output.plots=false"]


def _simulate(runner, out: Path, *args: str):
    res = runner.invoke(app, ["simulate", CONFIG, "--trials", "3", "--out", str(out), *FAST, *args])
    assert res.exit_code == 0, res.output
    return res


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory) -> Path:
    from typer.testing import CliRunner

    out = tmp_path_factory.mktemp("serial") / "run"
    _simulate(CliRunner(), out)
    return out


def _same_bytes(a: Path, b: Path) -> None:
    for name in ("metrics.csv", "summary.csv"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def test_two_workers_give_identical_bytes(runner, serial_run, tmp_path):
    _simulate(runner, tmp_path / "w2", "--workers", "2")
    _same_bytes(serial_run, tmp_path / "w2")
    s = pd.read_csv(serial_run / "summary.csv").set_index("name")
    assert s.loc["outcome_ok", "count"] == 3 and s.loc["outcome_ok", "n"] == 3 and s.loc["max_deviation_cm", "n"] == 3
    assert s.loc["max_deviation_cm", "unit"] == "cm" and s.loc["outcome_ok", "unit"] == "trials"


def test_ray_gives_identical_bytes(runner, serial_run, tmp_path):
    pytest.importorskip("ray")
    _simulate(runner, tmp_path / "ray", "--executor", "ray")
    _same_bytes(serial_run, tmp_path / "ray")
    assert not (Path.home() / ".ray" / "auth_token").exists() or os.environ.get("RAY_AUTH_TOKEN_PATH")


def test_ray_workers_elsewhere_ship_their_trial_files_back(runner, serial_run, tmp_path, monkeypatch):
    """Workers run in another working directory (a Ray runtime_env) and the driver's run directory is
    relative to the driver's: only shipping the files back can put them there."""
    ray = pytest.importorskip("ray")
    import secrets

    elsewhere = tmp_path / "worker_cwd"
    elsewhere.mkdir()
    (elsewhere / "README").write_text("the workers' working directory\n")
    driver = tmp_path / "driver"
    driver.mkdir()
    monkeypatch.chdir(driver)
    if "RAY_AUTH_TOKEN" not in os.environ:  # Ray keeps the first token a process used
        monkeypatch.setenv("RAY_AUTH_TOKEN", secrets.token_hex(32))
    ray.init(runtime_env={"working_dir": str(elsewhere)}, include_dashboard=False, log_to_driver=False,
             configure_logging=False)
    try:
        worker_cwd = ray.get(ray.remote(lambda: os.getcwd()).remote())  # by value: no test import on workers
        res = runner.invoke(app, ["simulate", str(ROOT / CONFIG), "--trials", "3", "--out", "run", *FAST,
                                  "--executor", "ray"])
    finally:
        ray.shutdown()
    assert res.exit_code == 0, res.output
    assert Path(worker_cwd).resolve() != driver.resolve()
    assert not (Path(worker_cwd) / "run").exists()
    _same_bytes(serial_run, driver / "run")
    assert all((driver / "run" / "trials" / f"{t:04d}" / "timeseries.csv").is_file() for t in range(3))


def test_sigkill_then_resume_matches_an_uninterrupted_run(serial_run, tmp_path, runner):
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "sdlrun.cli", "simulate", CONFIG, "--trials", "3", "--out", str(out), *FAST,
           "--quiet"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    for _ in range(12_000):  # polls, not a wall-clock bound: a busy machine only makes the wait longer
        if (out / "trials" / "0000" / "result.json").exists():
            break
        assert proc.poll() is None, "run ended before the kill"
        time.sleep(0.05)
    else:
        pytest.fail("the first trial never finished")
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert '"complete": false' in (out / "manifest.json").read_text()
    assert not (out / "metrics.csv").exists()
    res = runner.invoke(app, ["simulate", "--resume", str(out), "--quiet"])
    assert res.exit_code == 0, res.output
    _same_bytes(serial_run, out)
    m = pd.read_csv(out / "metrics.csv")
    assert m.trial.tolist() == [0, 1, 2]
    assert all((out / "trials" / f"{t:04d}" / "result.json").is_file() for t in range(3))


def test_resume_rejects_extra_options(runner, serial_run):
    res = runner.invoke(app, ["simulate", "--resume", str(serial_run), "--trials", "5"])
    assert res.exit_code == 2 and "--resume takes only the run directory" in res.output


def test_sweep_2x2_four_subruns_and_report(runner, tmp_path):
    out = tmp_path / "sweep"
    res = runner.invoke(app, ["simulate", CONFIG, "--out", str(out), *FAST, "--sweep",
                              "controller.admittance.B_d=30,60", "--sweep", "forces.0.magnitude_N=6,12"])
    assert res.exit_code == 0, res.output
    table = pd.read_csv(out / "sweep.csv")
    assert len(table) == 4 and sorted(table["controller.admittance.B_d"]) == [30, 30, 60, 60]
    for _, row in table.iterrows():
        sub = out / row.run_dir
        cfg = (sub / "config.resolved.yaml").read_text()
        assert f"B_d: {float(row['controller.admittance.B_d'])}" in cfg and "sweep: null" in cfg
        assert (sub / "metrics.csv").is_file()
    # larger damping, smaller deviation; double force, double deviation (linear target model)
    dev = table.set_index(["controller.admittance.B_d", "forces.0.magnitude_N"]).max_deviation_cm_mean
    assert dev[(60, 12)] < dev[(30, 12)]
    assert dev[(60, 12)] / dev[(60, 6)] == pytest.approx(2.0, rel=0.03)
    rep = tmp_path / "rep"
    res = runner.invoke(app, ["report", str(out), "--out", str(rep)])
    assert res.exit_code == 0, res.output
    assert (rep / "figures" / "sweep0_metrics.png").stat().st_size > 10_000
    assert "metrics vs controller.admittance.B_d" in (rep / "report.md").read_text()


def test_bad_sweep_value_names_the_point_and_path(runner, tmp_path):
    res = runner.invoke(app, ["simulate", CONFIG, "--out", str(tmp_path / "x"), "--sweep",
                              "controller.admittance.M_d=5,-1"])
    assert res.exit_code == 2
    assert "sweep point 1 (controller.admittance.M_d=-1): --set controller.admittance.M_d" in res.output
    assert not (tmp_path / "x").exists()


def test_plain_progress_lines_when_not_a_terminal(runner, tmp_path):
    res = _simulate(runner, tmp_path / "p")
    assert "trial 2 done (3/3): ok" in res.output and "failures 0" in res.output
    quiet = runner.invoke(app, ["simulate", CONFIG, "--trials", "1", "--out", str(tmp_path / "q"), *FAST, "--quiet"])
    assert "trial 0 done" not in quiet.output and "results:" in quiet.output


def test_grasp_trials_serial_and_parallel_identical(runner, tmp_path):
    """Two grasp trials: serially the second runs in a process that already detected and planned once;
    in parallel each runs in a fresh worker. Vision, planning and physics must not depend on that."""
    args = ["simulate", "configs/smoke/grasp.yaml", "--trials", "2", "--set", "output.plots=false", "--quiet"]
    for name, extra in (("serial", []), ("w2", ["--workers", "2"])):
        res = runner.invoke(app, [*args, "--out", str(tmp_path / name), *extra])
        assert res.exit_code == 0, res.output
    _same_bytes(tmp_path / "serial", tmp_path / "w2")
    assert (tmp_path / "serial" / "planner.log").is_file()


def crash_on_trial_1(exp_json: str, run_path: str, trial: int):
    """A stand-in trial function for the executor test: trial 1 kills its worker process."""
    from sdlrun.rundir.trials import TrialResult

    if trial == 1:
        os._exit(3)
    return TrialResult(trial, 0, "ok", "fake trial")


def test_a_crashing_worker_is_retried_then_recorded_and_others_survive(tmp_path):
    from sdlrun.campaign.executors import _local

    results = {r.trial: r for r in _local('{"seed": 3}', tmp_path, [0, 1, 2, 3], workers=2, retries=1,
                                          task=crash_on_trial_1)}
    assert sorted(results) == [0, 1, 2, 3]
    assert results[1].outcome == "error" and results[1].reason == "worker process died (2 attempts)"
    assert all(results[t].outcome == "ok" for t in (0, 2, 3))
    assert '"outcome": "error"' in (tmp_path / "trials" / "0001" / "result.json").read_text()
