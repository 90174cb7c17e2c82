"""Parquet timeseries and MLflow tracking, against the real libraries (issue 15)."""

from __future__ import annotations

import os

import numpy as np
import pandas as pd
import pytest

from sdlrun.cli import app
from sdlrun.control.log import COLUMNS, ControlLog
from tests.conftest import ROOT

HOLD = str(ROOT / "configs" / "smoke" / "hold_step.yaml")
FAST = ["--quiet", "--set", "effort.enabled=false", "--set", "output.plots=none"]


def test_parquet_round_trip_equals_the_csv_within_float32(tmp_path):
    pytest.importorskip("pyarrow")
    from sdlrun.rundir.timeseries import read_log, write_log

    rng = np.random.default_rng(0)
    data = rng.normal(size=(500, len(COLUMNS))) * 10
    data[:, COLUMNS.index("t_s")] = np.arange(500) * 0.002
    data[:, COLUMNS.index("phase")] = rng.integers(0, 8, 500)
    log = ControlLog(data)
    pq, csv = write_log(tmp_path, log, "parquet"), write_log(tmp_path, log, "csv")
    a, b = read_log(pq).data, read_log(csv).data
    t, ph = COLUMNS.index("t_s"), COLUMNS.index("phase")
    assert np.array_equal(a[:, t], data[:, t]) and np.array_equal(a[:, ph], data[:, ph])
    np.testing.assert_allclose(a, b, rtol=6e-8 * 2, atol=1e-30)  # float32: 24 bits
    assert pq.stat().st_size < csv.stat().st_size


def test_a_parquet_run_reports_like_a_csv_run(runner, tmp_path):
    pytest.importorskip("pyarrow")
    for fmt in ("csv", "parquet"):
        res = runner.invoke(app, ["simulate", HOLD, "--trials", "1", "--out", str(tmp_path / fmt), *FAST,
                                  "--set", f"output.timeseries_format={fmt}"])
        assert res.exit_code == 0, res.output
        assert (tmp_path / fmt / "trials" / "0000" / f"timeseries.{fmt}").is_file()
    a = pd.read_csv(tmp_path / "csv" / "metrics.csv")
    b = pd.read_csv(tmp_path / "parquet" / "metrics.csv")
    pd.testing.assert_frame_equal(a, b)  # the metrics come from the in-memory log either way
    for fmt in ("csv", "parquet"):
        res = runner.invoke(app, ["report", str(tmp_path / fmt), "--out", str(tmp_path / f"rep_{fmt}")])
        assert res.exit_code == 0, res.output
    s1 = pd.read_csv(tmp_path / "rep_csv" / "summary.csv").set_index(["group", "name"])
    s2 = pd.read_csv(tmp_path / "rep_parquet" / "summary.csv").set_index(["group", "name"])
    np.testing.assert_allclose(s1["closed_form"].astype(float), s2["closed_form"].astype(float), rtol=1e-5,
                               equal_nan=True)
    log = tmp_path / "parquet" / "trials" / "0000" / "timeseries.parquet"
    log.write_bytes(log.read_bytes()[: log.stat().st_size // 2])  # cut mid-file: no footer
    res = runner.invoke(app, ["report", str(tmp_path / "parquet"), "--out", str(tmp_path / "rep_cut")])
    assert res.exit_code == 2 and f"{log}: not a readable Parquet file" in res.output, res.output
    assert not (tmp_path / "rep_cut").exists()


@pytest.mark.parametrize("store", ["sqlite", "file"])
def test_mlflow_run_reads_back_params_metrics_artifacts_and_tags(runner, tmp_path, store, monkeypatch):
    pytest.importorskip("mlflow")
    monkeypatch.setenv("MLFLOW_ALLOW_FILE_STORE", "true")  # MLflow 3 keeps the file store behind this opt-in
    from mlflow.tracking import MlflowClient

    uri = f"sqlite:///{tmp_path / 'mlruns.db'}" if store == "sqlite" else (tmp_path / "mlruns").as_uri()
    out = tmp_path / "run"
    res = runner.invoke(app, ["simulate", HOLD, "--trials", "2", "--out", str(out), *FAST, "--mlflow", uri])
    assert res.exit_code == 0, res.output
    c = MlflowClient(tracking_uri=uri)
    exp = c.get_experiment_by_name("smoke_hold_step")
    (run,) = c.search_runs([exp.experiment_id])
    assert run.data.params["controller.admittance.B_d"] == "50.0" and run.data.params["seed"] == "11"
    m = pd.read_csv(out / "metrics.csv")
    assert run.data.metrics["max_deviation_cm"] == pytest.approx(m.max_deviation_cm.mean(), rel=1e-6)
    assert run.data.metrics["completion_pct"] == 100.0
    steps = c.get_metric_history(run.info.run_id, "trial/max_deviation_cm")
    assert sorted(s.step for s in steps) == [0, 1]
    names = {a.path for a in c.list_artifacts(run.info.run_id)}
    assert {"metrics.csv", "summary.csv", "manifest.json", "config.resolved.yaml"} <= names
    assert run.data.tags["sdlrun.run_dir"] == str(out) and run.data.tags["sdlrun.task"] == "hold"
    if store == "sqlite":  # artifacts beside the database, never in ./mlruns of the working directory
        assert run.info.artifact_uri.startswith((tmp_path / "mlruns_artifacts").as_uri())
        assert (tmp_path / "mlruns_artifacts").is_dir()


def test_mlflow_sweep_is_a_parent_with_one_child_per_point(runner, tmp_path):
    pytest.importorskip("mlflow")
    from mlflow.tracking import MlflowClient

    uri = f"sqlite:///{tmp_path / 'mlruns.db'}"
    res = runner.invoke(app, ["simulate", HOLD, "--trials", "1", "--out", str(tmp_path / "sw"), *FAST, "--mlflow", uri,
                              "--sweep", "controller.admittance.B_d=40,60"])
    assert res.exit_code == 0, res.output
    c = MlflowClient(tracking_uri=uri)
    runs = c.search_runs([c.get_experiment_by_name("smoke_hold_step").experiment_id])
    parents = [r for r in runs if "mlflow.parentRunId" not in r.data.tags]
    children = [r for r in runs if "mlflow.parentRunId" in r.data.tags]
    assert len(parents) == 1 and len(children) == 2
    assert {r.data.tags["mlflow.parentRunId"] for r in children} == {parents[0].info.run_id}
    assert sorted(r.data.params["controller.admittance.B_d"] for r in children) == ["40.0", "60.0"]


def test_mlflow_without_the_package_is_refused_before_the_run(runner, tmp_path, monkeypatch):
    import builtins

    real = builtins.__import__

    def no_mlflow(name, *args, **kwargs):
        if name == "mlflow" or name.startswith("mlflow."):
            raise ImportError("no mlflow")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_mlflow)
    res = runner.invoke(app, ["simulate", HOLD, "--out", str(tmp_path / "r"), *FAST, "--mlflow", "sqlite:///x.db"])
    assert res.exit_code == 2 and "pip install 'sdlrun[mlflow]'" in res.output
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("store", ["sqlite_no_dir", "sqlite_a_dir", "file_a_file"])
def test_an_unwritable_local_store_is_refused_at_once_in_one_line(runner, tmp_path, store):
    pytest.importorskip("mlflow")
    (tmp_path / "a_dir.db").mkdir()
    (tmp_path / "a_file").write_text("x")
    uri, why = {"sqlite_no_dir": (f"sqlite:///{tmp_path / 'nodir' / 'x.db'}", "no such directory"),
                "sqlite_a_dir": (f"sqlite:///{tmp_path / 'a_dir.db'}", "is not a file"),
                "file_a_file": ((tmp_path / "a_file").as_uri(), "is not a directory")}[store]
    res = runner.invoke(app, ["simulate", HOLD, "--out", str(tmp_path / "r"), *FAST, "--mlflow", uri])
    assert res.exit_code == 2
    line = res.output.strip().splitlines()[-1]
    assert f"store cannot be written: {tmp_path}" in line and line.endswith(why), line
    assert not (tmp_path / "r").exists()


def test_mlflow_as_people_type_it_a_bare_directory_is_a_file_store(runner, tmp_path, monkeypatch):
    """``--mlflow mlruns``: a file store under the working directory, MLflow's opt-in set by sdlrun."""
    pytest.importorskip("mlflow")
    from mlflow.tracking import MlflowClient

    monkeypatch.delenv("MLFLOW_ALLOW_FILE_STORE", raising=False)
    monkeypatch.chdir(tmp_path)
    try:
        res = runner.invoke(app, ["simulate", HOLD, "--trials", "1", "--out", str(tmp_path / "r"), *FAST,
                                  "--mlflow", "mlruns"])
        assert os.environ.get("MLFLOW_ALLOW_FILE_STORE") == "true"  # set by sdlrun for the file store given
    finally:
        os.environ.pop("MLFLOW_ALLOW_FILE_STORE", None)  # this process's later tests start without it
    assert res.exit_code == 0, res.output
    assert f"at {(tmp_path / 'mlruns').as_uri()}" in res.output
    exp = MlflowClient(tracking_uri=(tmp_path / "mlruns").as_uri()).get_experiment_by_name("smoke_hold_step")
    assert exp is not None


def test_a_file_store_the_user_opted_out_of_is_refused_in_one_whole_line(runner, tmp_path, monkeypatch):
    pytest.importorskip("mlflow")
    monkeypatch.setenv("MLFLOW_ALLOW_FILE_STORE", "false")  # the user's own choice is kept
    res = runner.invoke(app, ["simulate", HOLD, "--out", str(tmp_path / "r"), *FAST, "--mlflow",
                              (tmp_path / "mlruns").as_uri()])
    assert res.exit_code == 2
    line = res.output.strip().splitlines()[-1]
    assert "the tracking store cannot be used: " in line and "..." not in line.split("cannot be used: ")[1]
    assert not (tmp_path / "r").exists()


def test_a_server_that_never_answers_is_a_time_out_that_says_how_to_wait_longer(monkeypatch):
    """Only a network endpoint has a bound (shortened here through its variable; the probe is released
    when the test ends, no wall time is asserted)."""
    import threading

    pytest.importorskip("mlflow")
    from mlflow.tracking import MlflowClient

    from sdlrun.campaign import tracking

    release = threading.Event()
    monkeypatch.setenv(tracking.SERVER_TIMEOUT_ENV, "0.2")
    monkeypatch.setattr(MlflowClient, "search_experiments", lambda self, *a, **k: release.wait(60))
    try:
        with pytest.raises(tracking.MlflowUnavailable) as err:
            tracking.check_mlflow("http://127.0.0.1:9")
        assert str(err.value) == ("--mlflow http://127.0.0.1:9: a time-out: the tracking server did not answer "
                                  "within 0.2 s (set SDLRUN_MLFLOW_TIMEOUT_S to wait longer)")
    finally:
        release.set()


def test_a_slow_local_store_is_waited_for_whatever_the_server_bound(monkeypatch, tmp_path):
    """A local store has no time bound: a store slower than the (shortened) server bound still answers."""
    import threading

    pytest.importorskip("mlflow")
    from mlflow.tracking import MlflowClient

    from sdlrun.campaign import tracking

    monkeypatch.setenv(tracking.SERVER_TIMEOUT_ENV, "0.01")
    monkeypatch.setattr(MlflowClient, "search_experiments", lambda self, *a, **k: threading.Event().wait(0.3))
    uri = f"sqlite:///{tmp_path / 'slow.db'}"
    assert tracking.check_mlflow(uri) == uri
