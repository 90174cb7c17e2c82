"""MLflow tracking (the ``sdlrun[mlflow]`` extra): one MLflow run per sdlrun run.

``sdlrun simulate ... --mlflow URI`` (or ``output.mlflow_uri``) logs, into the MLflow experiment
named after the sdlrun experiment:

* **params**: the resolved config flattened to dotted keys (``controller.admittance.B_d``; lists as
  JSON), each value cut to MLflow's 6000 characters;
* **metrics**: the run's summary (mean of every numeric ``metrics.csv`` column; ``completion_pct``
  and its Wilson bounds), and each trial's values as steps (step = trial id);
* **artifacts**: the run directory's tables and provenance (CSV, JSON, YAML, planner.log) and the
  per-trial figures (PNG) under ``trials/``;
* **where**: with a ``sqlite:///PATH.db`` store, artifacts go beside the database
  (``PATH_artifacts/``), not into ``./mlruns`` of the current directory;
* **tags**: ``sdlrun.run_dir``, ``sdlrun.task``, ``sdlrun.seed``, ``sdlrun.version``, and the git
  commit (``mlflow.source.git.commit``).

A sweep is a parent run with one nested child per point. mlflow is imported only here.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd

from sdlrun.errors import shown
from sdlrun.metrics import METRIC
from sdlrun.metrics.table import numeric

__all__ = ["MlflowUnavailable", "artifact_location", "check_mlflow", "flatten", "log_run", "log_sweep", "store_uri"]

MAX_PARAM_CHARS = 6000
#: artifacts taken from a run directory: its tables and provenance, and the trials' figures
TABLE_SUFFIXES = (".csv", ".json", ".yaml", ".log", ".tex", ".md", ".html")


class MlflowUnavailable(RuntimeError):
    """mlflow is not installed (pip install 'sdlrun[mlflow]')."""


def quiet_mlflow() -> None:
    """MLflow's and alembic's INFO lines (store migrations, "Creating initial MLflow database") stay out
    of sdlrun's console; their warnings and errors still show."""
    import logging

    for name in ("mlflow", "alembic"):
        logging.getLogger(name).setLevel(logging.WARNING)


#: a tracking *server* (http, https, a database server) gets this long to answer the store check (s),
#: unless SERVER_TIMEOUT_ENV says otherwise: a network bound a busy machine does not hit. A local
#: store (sqlite file, file store) is opened without a time bound: it cannot hang on a network.
SERVER_TIMEOUT_S = 120.0
SERVER_TIMEOUT_ENV = "SDLRUN_MLFLOW_TIMEOUT_S"
#: MLflow 3 refuses a file store unless this is true; sdlrun sets it for a file store it is given
FILE_STORE_OPT_IN = "MLFLOW_ALLOW_FILE_STORE"


def store_uri(uri: str) -> tuple[str, str]:
    """(the tracking URI as MLflow is given it, the store's kind: ``sqlite``, ``file`` or ``server``).
    A bare path (``mlruns``, ``./runs``) is a file store: its absolute ``file://`` URI."""
    if uri.startswith("sqlite:///"):
        return uri, "sqlite"
    if uri.startswith("file:"):
        return uri, "file"
    if "://" not in uri and not uri.startswith(("databricks", "uc:")):
        return Path(uri).expanduser().resolve().as_uri(), "file"
    return uri, "server"


def _local_problem(kind: str, uri: str) -> str | None:
    """Why a local store cannot be written (one line), found on the file system at once, or None: a
    sqlite file is opened for appending (created and removed again when it is not there yet), a file
    store's directory (or the nearest parent that exists) must be a writable directory. A database
    store that cannot write would otherwise retry on its own for minutes."""
    import tempfile
    from urllib.parse import unquote, urlparse

    path = Path(uri[len("sqlite:///"):]) if kind == "sqlite" else Path(unquote(urlparse(uri).path))
    try:
        if kind == "sqlite":
            if not path.parent.is_dir():
                return f"{path.parent}: no such directory"
            if path.exists():
                if not path.is_file():
                    return f"{path} is not a file"
                with open(path, "ab"):
                    pass
            else:
                with open(path, "xb"):
                    pass
                path.unlink()
            return None
        if path.exists() and not path.is_dir():
            return f"{path} is not a directory"
        base = path if path.exists() else next((q for q in path.parents if q.exists()), None)
        if base is None or not base.is_dir():
            return f"{path}: no directory to create it in"
        try:
            with tempfile.TemporaryFile(dir=base):
                pass
        except OSError as e:
            return f"{base}: cannot create a file there ({e.strerror})"
    except OSError as e:
        return f"{e.filename or path}: {e.strerror}"
    return None


def check_mlflow(uri: str | None = None) -> str | None:
    """mlflow importable and, with ``uri``, its tracking store usable (before anything runs); the URI
    to log to (:func:`store_uri`). A file store gets MLflow's opt-in (FILE_STORE_OPT_IN) unless the
    environment sets it already."""
    try:
        from mlflow.tracking import MlflowClient
    except ImportError:
        raise MlflowUnavailable("--mlflow needs mlflow: pip install 'sdlrun[mlflow]'") from None
    quiet_mlflow()
    if uri is None:
        return None
    import os

    given = shown(uri)
    target, kind = store_uri(uri)
    if kind != "server":
        why = _local_problem(kind, target)
        if why:
            raise MlflowUnavailable(f"--mlflow {given}: the {kind} store cannot be written: {why}")
        if kind == "file":
            os.environ.setdefault(FILE_STORE_OPT_IN, "true")
    limit = _server_timeout_s() if kind == "server" else None
    failure = _probe(MlflowClient, target, limit)
    if failure is _TIMED_OUT:
        raise MlflowUnavailable(f"--mlflow {given}: a time-out: the tracking server did not answer within "
                                f"{limit:g} s (set {SERVER_TIMEOUT_ENV} to wait longer)")
    if failure is not None:
        first = (str(failure).strip().splitlines() or [type(failure).__name__])[0]
        raise MlflowUnavailable(f"--mlflow {given}: the tracking store cannot be used: {first}")
    return target


_TIMED_OUT = TimeoutError("store check timed out")


def _server_timeout_s() -> float:
    import os

    try:
        limit = float(os.environ.get(SERVER_TIMEOUT_ENV, SERVER_TIMEOUT_S))
    except ValueError:
        raise MlflowUnavailable(f"{SERVER_TIMEOUT_ENV}={shown(os.environ[SERVER_TIMEOUT_ENV])}: not a number of "
                                "seconds") from None
    return limit if limit > 0 else SERVER_TIMEOUT_S


def _probe(client_class, uri: str, limit_s: float | None) -> BaseException | None:
    """Ask the store for one experiment: the error it raised, _TIMED_OUT when a server did not answer
    within ``limit_s`` (a daemon thread, abandoned then), None when it answered. A local store
    (``limit_s`` None) is asked in this thread, without a bound."""
    if limit_s is None:
        try:
            client_class(tracking_uri=uri).search_experiments(max_results=1)
        except Exception as e:  # noqa: BLE001 - any store error is the user's URI or setup
            return e
        return None
    import logging
    import threading

    from sdlrun.campaign.environ import temporary_env

    limits = {"MLFLOW_HTTP_REQUEST_TIMEOUT": f"{limit_s:g}", "MLFLOW_HTTP_REQUEST_MAX_RETRIES": "0"}
    failure: list[BaseException] = []

    def probe() -> None:
        try:
            with temporary_env(limits):
                client_class(tracking_uri=uri).search_experiments(max_results=1)
        except Exception as e:  # noqa: BLE001
            failure.append(e)

    log = logging.getLogger("mlflow")
    level = log.level
    log.setLevel(logging.ERROR)  # its retry warnings: the one line of the caller says what happened
    worker = threading.Thread(target=probe, name="sdlrun-mlflow-check", daemon=True)
    worker.start()
    worker.join(limit_s)
    if worker.is_alive():
        return _TIMED_OUT
    log.setLevel(level)
    return failure[0] if failure else None


def flatten(data, prefix: str = "") -> dict[str, str]:
    """{"a.b.c": value as text} of a nested mapping (lists kept whole, as JSON)."""
    out: dict[str, str] = {}
    if isinstance(data, dict):
        for k, v in data.items():
            out.update(flatten(v, f"{prefix}{k}."))
    else:
        text = data if isinstance(data, str) else json.dumps(data)
        out[prefix[:-1]] = text[:MAX_PARAM_CHARS]
    return out


def _numeric_columns(m: pd.DataFrame) -> dict[str, pd.Series]:
    """The metrics MLflow logs: every numeric metric of the registry (:func:`sdlrun.metrics.table.numeric`)."""
    out = {}
    for c in m.columns:
        s = numeric(c, m[c])
        if s is not None:
            out[c] = s
    return out


def _clean(name: str) -> str:
    """A metric name MLflow accepts (letters, digits, _ - . / and spaces)."""
    return "".join(ch if ch.isalnum() or ch in "_-./ " else "_" for ch in name)


def artifact_location(uri: str) -> str | None:
    """Where a new experiment keeps its artifacts: beside a sqlite database (``<db stem>_artifacts/``),
    never MLflow's default ``./mlruns`` in whatever directory sdlrun was started from. ``None`` (the
    store's own default) for a file store (inside it) or a server (its artifact root)."""
    if not uri.startswith("sqlite:///"):
        return None
    db = Path(uri[len("sqlite:///"):]).resolve()
    return (db.parent / f"{db.stem}_artifacts").as_uri()


def log_run(uri: str, run_dir: Path, exp, metrics: pd.DataFrame, completion: dict | None = None,
            parent_run_id: str | None = None, experiment_name: str | None = None) -> str:
    """Log one finished run directory (module docstring); returns the MLflow run id."""
    import mlflow
    from mlflow.entities import Metric
    from mlflow.tracking import MlflowClient

    from sdlrun import __version__
    from sdlrun.rundir.directory import read_manifest

    client = MlflowClient(tracking_uri=uri)
    name = experiment_name or exp.name
    got = client.get_experiment_by_name(name)
    exp_id = got.experiment_id if got is not None else client.create_experiment(
        name, artifact_location=artifact_location(uri))
    manifest = read_manifest(run_dir)
    tags = {"sdlrun.run_dir": str(run_dir), "sdlrun.task": str(exp.task), "sdlrun.seed": str(exp.seed),
            "sdlrun.version": __version__, "mlflow.runName": Path(run_dir).name if not parent_run_id else exp.name}
    if manifest.get("git_commit"):
        tags["mlflow.source.git.commit"] = str(manifest["git_commit"])
    if parent_run_id:
        tags["mlflow.parentRunId"] = parent_run_id
    run = client.create_run(exp_id, tags=tags)
    rid = run.info.run_id
    params = flatten(exp.model_dump(mode="json"))
    items = list(params.items())
    for i in range(0, len(items), 100):
        client.log_batch(rid, params=[mlflow.entities.Param(k, v) for k, v in items[i:i + 100]])
    batch: list[Metric] = []
    ts = int(pd.Timestamp.now(tz="UTC").timestamp() * 1000)
    for col, s in _numeric_columns(metrics).items():
        vals = s.astype(float)
        finite = [v for v in vals if math.isfinite(v)]
        if finite:
            batch.append(Metric(_clean(col), sum(finite) / len(finite), ts, 0))
        trial_ids = metrics[METRIC.trial.name].astype(int).tolist()
        batch += [Metric(_clean(f"trial/{col}"), float(v), ts, t) for t, v in zip(trial_ids, vals, strict=True)
                  if math.isfinite(v)]
    if completion:
        batch.append(Metric("completion_pct", float(completion["pct"]), ts, 0))
        lo, hi = completion["wilson95_pct"]
        batch += [Metric("completion_wilson95_low_pct", float(lo), ts, 0),
                  Metric("completion_wilson95_high_pct", float(hi), ts, 0)]
    for i in range(0, len(batch), 1000):
        client.log_batch(rid, metrics=batch[i:i + 1000])
    run_dir = Path(run_dir)
    for f in sorted(run_dir.iterdir()):
        if f.is_file() and f.suffix in TABLE_SUFFIXES:
            client.log_artifact(rid, str(f))
    for f in sorted(run_dir.glob("trials/*/*.png")):
        client.log_artifact(rid, str(f), artifact_path=f"trials/{f.parent.name}")
    client.set_terminated(rid, "FINISHED")
    return rid


def log_sweep(uri: str, sweep_dir: Path, exp, points: list[tuple[Path, object, pd.DataFrame]]) -> str:
    """A sweep: a parent run (its config, sweep.csv) with one nested child run per point."""
    from mlflow.tracking import MlflowClient

    parent = log_run(uri, sweep_dir, exp, pd.DataFrame({METRIC.trial.name: []}))
    client = MlflowClient(tracking_uri=uri)
    client.set_tag(parent, "sdlrun.sweep_points", str(len(points)))
    for run_dir, p_exp, metrics in points:
        log_run(uri, run_dir, p_exp, metrics, parent_run_id=parent, experiment_name=exp.name)
    return parent
