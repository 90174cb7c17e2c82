"""The run-level tables, rebuilt from the trials' records in trial-id order (so every executor and
a resumed run write the same bytes): ``metrics.csv`` (one row per trial), ``timing.csv`` (its
wall-clock figures, kept apart so that ``metrics.csv`` is reproducible) and ``summary.csv``
(:func:`sdlrun.rundir.summary.run_summary_frame`)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from sdlrun.metrics import METRIC
from sdlrun.metrics.table import metrics_frame
from sdlrun.rundir.directory import write_csv_atomic
from sdlrun.rundir.summary import run_summary_frame
from sdlrun.rundir.trials import PLANS_KEY, TrialResult

__all__ = ["run_warnings", "timing_row", "write_run_tables"]


def timing_row(r: TrialResult) -> dict:
    """The wall-clock figures of a trial (timing.csv): scalar timings, and the first plan's."""
    row = {METRIC.trial.name: r.trial, METRIC.seed.name: r.seed}
    row.update({k: v for k, v in r.timing.items() if isinstance(v, (int, float))})
    plans = r.timing.get(PLANS_KEY) or []
    if plans:
        row["time_to_first_solution_s"] = plans[0]["time_to_first_solution_s"]
        row["planning_time_s"] = sum(p["planning_time_s"] for p in plans)
        row["collision_checks_per_s"] = plans[0]["checks_per_s"]
    return row


def run_warnings(results: list[TrialResult]) -> list[str]:
    """Every trial's warnings (e.g. a phase-tied push that outlasted its phase), one line each."""
    return [f"trial {r.trial}: {w}" for r in results for w in r.warnings]


def write_run_tables(run_path: Path, results: list[TrialResult]) -> pd.DataFrame:
    """Write metrics.csv, timing.csv and summary.csv of ``results`` (in trial order); the metrics."""
    metrics = metrics_frame([r.row() for r in results])
    write_csv_atomic(Path(run_path) / "metrics.csv", metrics)
    write_csv_atomic(Path(run_path) / "timing.csv", pd.DataFrame([timing_row(r) for r in results]))
    write_csv_atomic(Path(run_path) / "summary.csv", run_summary_frame(metrics))
    return metrics
