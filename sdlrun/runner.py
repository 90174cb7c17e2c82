"""Run an experiment's trials and write the run directory (serial executor)."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from sdlrun.config import Experiment
from sdlrun.results import RunDir, default_run_dir, write_atomic, write_csv_atomic
from sdlrun.tasks.common import TrialResult, trial_seed

SUMMARY_COLUMNS = ("trial", "outcome", "grasp_success", "pose_error_cm", "rot_error_deg", "path_length_rad",
                   "max_deviation_cm", "recovered_deviation_cm", "final_deviation_cm", "model_rmse_pct_of_peak")


@dataclass
class RunSummary:
    run_dir: Path
    metrics: pd.DataFrame

    @property
    def failed_runs(self) -> int:
        """Trials whose software failed (outcome ``error``); other outcomes are results."""
        return int((self.metrics["outcome"] == "error").sum()) if len(self.metrics) else 0

    def table(self) -> str:
        cols = [c for c in SUMMARY_COLUMNS if c in self.metrics.columns]
        return self.metrics[cols].to_string(index=False, float_format=lambda v: f"{v:.3f}")


def _run_trial(exp: Experiment, trial: int, run: RunDir) -> TrialResult:
    seed = trial_seed(exp.seed, trial)
    tdir = run.trial_dir(trial)
    try:
        if exp.task == "hold":
            from sdlrun.tasks.hold import run_hold_trial

            result = run_hold_trial(exp, trial, seed, tdir, plots=exp.output.plots)
        else:
            from sdlrun.tasks.grasp import run_grasp_trial

            result = run_grasp_trial(exp, trial, seed, tdir, plots=exp.output.plots)
    except Exception as e:  # a trial that raises is a recorded outcome; the run goes on
        result = TrialResult(trial, seed, "error", f"{type(e).__name__}: {e}")
    write_atomic(tdir / "result.json", json.dumps({**result.row(), "timing": result.timing}, indent=2) + "\n")
    return result


def timing_row(r: TrialResult) -> dict:
    """The wall-clock figures of a trial (timing.csv): scalar timings, and the first plan's."""
    row = {"trial": r.trial, "seed": r.seed}
    row.update({k: v for k, v in r.timing.items() if isinstance(v, (int, float))})
    plans = r.timing.get("plans") or []
    if plans:
        row["time_to_first_solution_s"] = plans[0]["time_to_first_solution_s"]
        row["planning_time_s"] = sum(p["planning_time_s"] for p in plans)
        row["collision_checks_per_s"] = plans[0]["checks_per_s"]
    return row


def run_experiment(exp: Experiment, out_dir: Path | None = None,
                   echo: Callable[[str], None] | None = None) -> RunSummary:
    run = RunDir(out_dir or default_run_dir(exp), exp)
    results: list[TrialResult] = []
    for trial in range(exp.trials.count):
        r = _run_trial(exp, trial, run)
        results.append(r)
        if echo:
            echo(f"trial {trial + 1}/{exp.trials.count}: {r.outcome} ({r.reason})")
    metrics = pd.DataFrame([r.row() for r in results])
    write_csv_atomic(run.path / "metrics.csv", metrics)
    write_csv_atomic(run.path / "timing.csv", pd.DataFrame([timing_row(r) for r in results]))
    timing = {str(r.trial): r.timing for r in results}
    extra = {"trials": exp.trials.count, "timing": timing}
    if exp.effort.enabled:
        from sdlrun.tasks.effort import run_effort_study

        extra["effort"] = run_effort_study(exp, run.path)
        if echo:
            echo(f"effort study: reduction {extra['effort']['effort_reduction_pct']:.1f} % (effort.csv)")
    run.write_manifest(complete=True, extra=extra)
    return RunSummary(run.path, metrics)
