"""One trial, as every executor runs it: an importable function from (experiment JSON, run dir,
trial id) to a :class:`TrialResult`, whose ``result.json`` is written last and atomically, so a
trial directory without it is incomplete (``--resume`` reruns it)."""

from __future__ import annotations

import tempfile
from functools import lru_cache
from pathlib import Path

from sdlrun.choices import Outcome
from sdlrun.experiment.schema import Experiment
from sdlrun.rundir.trials import TrialResult, fresh_trial_dir, trial_dir, write_result
from sdlrun.tasks.common import trial_seed
from sdlrun.tasks.registry import task_spec

__all__ = ["error_result", "run_trial", "run_trial_json", "run_trial_packed"]

def run_trial(exp: Experiment, trial: int, run_path: Path) -> TrialResult:
    """Run trial ``trial`` of ``exp`` into ``run_path/trials/<id>``; a trial that raises is ``error``."""
    seed = trial_seed(exp.seed, trial)
    tdir = trial_dir(run_path, trial)
    try:
        fresh_trial_dir(tdir)
    except OSError as e:  # the run goes on; the run-level tables record it (runner: no result.json)
        return TrialResult(trial, seed, Outcome.ERROR, f"cannot write the trial directory {tdir}: {e.strerror}")
    try:
        result = task_spec(exp.task).run_trial()(exp, trial, seed, tdir, plots=exp.output.plots.draws(trial))
    except Exception as e:  # a trial that raises is a recorded outcome; the run goes on
        result = TrialResult(trial, seed, Outcome.ERROR, f"{type(e).__name__}: {e}")
    return write_result(result, tdir)


@lru_cache(maxsize=4)
def _experiment(exp_json: str) -> Experiment:
    return Experiment.model_validate_json(exp_json)


def run_trial_json(exp_json: str, run_path: str, trial: int) -> TrialResult:
    """:func:`run_trial` from the experiment's JSON (what executors ship to workers; parsed once per worker)."""
    return run_trial(_experiment(exp_json), trial, Path(run_path))


def run_trial_packed(exp_json: str, trial: int) -> tuple[TrialResult, dict[str, bytes]]:
    """Run a trial in a private scratch directory of the worker and return its files as bytes
    ({path relative to the trial directory: content}): for workers that do not share the driver's
    filesystem (Ray). The driver writes them with :func:`store_packed`."""
    with tempfile.TemporaryDirectory(prefix="sdlrun-trial-") as tmp:
        result = run_trial_json(exp_json, tmp, trial)
        tdir = trial_dir(Path(tmp), trial)
        files = {p.relative_to(tdir).as_posix(): p.read_bytes() for p in sorted(tdir.rglob("*")) if p.is_file()}
    return result, files


def error_result(trial: int, seed: int, reason: str, run_path: Path) -> TrialResult:
    """Record a trial that could not run (its worker died) as outcome ``error``."""
    tdir = trial_dir(run_path, trial)
    tdir.mkdir(parents=True, exist_ok=True)
    return write_result(TrialResult(trial, seed, Outcome.ERROR, reason), tdir)


