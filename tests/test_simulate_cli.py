"""`sdlrun simulate` end to end for task: hold: run directory, files, determinism, refusals."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
import yaml

from sdlrun.cli import app
from sdlrun.control.log import COLUMNS

ROOT = Path(__file__).resolve().parent.parent
SMOKE = ROOT / "configs" / "smoke" / "hold_step.yaml"


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    from typer.testing import CliRunner

    outs = []
    for i in range(2):
        out = tmp_path_factory.mktemp(f"run{i}")
        res = CliRunner().invoke(app, ["simulate", str(SMOKE), "--out", str(out), "--set", "sim.max_duration_s=2.5",
                                       "--set", "sensor.noise_std_N=0.2"])
        assert res.exit_code == 0, res.output
        outs.append((out, res.output))
    return outs


def test_run_directory_contents(two_runs):
    out, output = two_runs[0]
    assert f"results: {out}" in output
    for name in ("config.resolved.yaml", "manifest.json", "metrics.csv"):
        assert (out / name).is_file()
    t = out / "trials" / "0000"
    for name in ("timeseries.csv", "force.png", "displacement.png", "result.json"):
        assert (t / name).is_file()
    ts = pd.read_csv(t / "timeseries.csv")
    assert tuple(ts.columns[: len(COLUMNS)]) == COLUMNS
    assert len(ts) == int(2.5 * 500) + 1
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["complete"] is True and manifest["seed"] == 11
    assert manifest["versions"]["pybullet"] and manifest["versions"]["numpy"]
    resolved = yaml.safe_load((out / "config.resolved.yaml").read_text())
    assert resolved["sim"]["max_duration_s"] == 2.5 and resolved["sensor"]["noise_std_N"] == 0.2
    m = pd.read_csv(out / "metrics.csv")
    assert list(m.columns[:4]) == ["trial", "seed", "outcome", "reason"]
    assert m.loc[0, "outcome"] == "ok" and m.loc[0, "max_deviation_cm"] > 5.0
    assert m.loc[0, "final_deviation_cm"] < 0.2 * m.loc[0, "max_deviation_cm"]  # recovering after release


def test_same_config_and_seed_give_identical_bytes(two_runs):
    (a, _), (b, _) = two_runs
    for rel in ("trials/0000/timeseries.csv", "metrics.csv"):
        assert (a / rel).read_bytes() == (b / rel).read_bytes()


def test_bad_gains_never_reach_simulator(tmp_path, runner, monkeypatch):
    from sdlrun.sim.bullet import world

    def boom(*_a, **_k):
        raise AssertionError("World built for a refused config")

    monkeypatch.setattr(world.World, "__init__", boom)
    res = runner.invoke(app, ["simulate", str(SMOKE), "--out", str(tmp_path / "r"),
                              "--set", "controller.admittance.B_d=0"])
    assert res.exit_code == 2 and "eq14 requires B_d > 0" in res.output
    assert not (tmp_path / "r").exists()


def test_trial_exception_is_recorded_and_run_goes_on(tmp_path, runner, monkeypatch):
    from sdlrun.tasks import hold

    calls = []

    def flaky(exp, trial, seed, trial_dir, plots=True):
        calls.append(trial)
        raise RuntimeError("simulated crash")

    monkeypatch.setattr(hold, "run_hold_trial", flaky)
    res = runner.invoke(app, ["simulate", str(SMOKE), "--out", str(tmp_path / "r"), "--trials", "2", "--quiet"])
    assert res.exit_code == 1
    m = pd.read_csv(tmp_path / "r" / "metrics.csv")
    assert list(m["outcome"]) == ["error", "error"] and calls == [0, 1]
    assert m.loc[0, "reason"] == "RuntimeError: simulated crash"


def test_fast_log_writer_matches_pandas_bytes(tmp_path):
    import numpy as np
    import pandas as pd

    from sdlrun.rundir.directory import write_array_csv_atomic, write_csv_atomic

    rng = np.random.default_rng(1)
    a = rng.normal(size=(50, 4)) * [1e-6, 1.0, 1e4, 3.0]
    a[3, 2], a[7, 0] = np.nan, 2.0
    cols = ["t_s", "x_m", "big", "phase"]
    write_array_csv_atomic(tmp_path / "fast.csv", cols, a)
    write_csv_atomic(tmp_path / "pandas.csv", pd.DataFrame(a, columns=cols))
    assert (tmp_path / "fast.csv").read_bytes() == (tmp_path / "pandas.csv").read_bytes()
    write_array_csv_atomic(tmp_path / "empty.csv", cols, np.zeros((0, 4)))
    write_csv_atomic(tmp_path / "empty_pd.csv", pd.DataFrame(np.zeros((0, 4)), columns=cols))
    assert (tmp_path / "empty.csv").read_bytes() == (tmp_path / "empty_pd.csv").read_bytes()
