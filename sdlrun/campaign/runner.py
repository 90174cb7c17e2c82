"""Run an experiment's trials (any executor), resume an interrupted run, and write the run-level files.

The run-level CSVs are always rebuilt from the trials' ``result.json`` files in trial-id order, so
serial, ``--workers N``, Ray and resumed runs give byte-identical ``metrics.csv`` and
``summary.csv``: trial seeds derive from (run seed, trial id), never from completion order.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from sdlrun.campaign.execution import Execution
from sdlrun.campaign.executors import run_trials
from sdlrun.campaign.planner_log import write_planner_log, write_planner_table
from sdlrun.campaign.progress import Progress
from sdlrun.choices import Outcome
from sdlrun.experiment.schema import Experiment
from sdlrun.rundir.directory import RunDir, default_run_dir
from sdlrun.rundir.summary import RunSummary
from sdlrun.rundir.tables import run_warnings, write_run_tables
from sdlrun.rundir.trials import TrialResult, load_result
from sdlrun.tasks.common import trial_seed
from sdlrun.tasks.registry import task_spec

__all__ = ["finish_run", "run_experiment"]


def finish_run(run: RunDir, exp: Experiment, echo: Callable[[str], None] | None) -> RunSummary:
    """Rebuild the run-level files from the trials' result.json files, write the final manifest, unlock."""
    results = [load_result(run.path, t) or TrialResult(t, trial_seed(exp.seed, t), Outcome.ERROR,
                                                       "no result.json: the trial's directory could not be written")
               for t in range(exp.trials.count)]
    metrics = write_run_tables(run.path, results)
    if task_spec(exp.task).plans:
        write_planner_log(run.path / "planner.log", exp, results)
        write_planner_table(run.path / "planners.csv", results)
    extra = {"trials": exp.trials.count, "timing": {str(r.trial): r.timing for r in results},
             "warnings": run_warnings(results)}
    for w in extra["warnings"] if echo else []:
        echo(f"warning: {w}")
    if exp.effort.enabled:
        from sdlrun.tasks.effort.study import headline, run_effort_study

        extra["effort"] = run_effort_study(exp, run.path)
        if echo:
            e = extra["effort"]
            echo(headline(exp, e))
            for w in e["oscillating_pulls"]:
                echo(f"warning: effort study: the hand oscillated: {w}")
    run.write_manifest(complete=True, extra=extra)
    run.release()
    return RunSummary(run.path, metrics)


def run_experiment(exp: Experiment, *, out_dir: Path | None = None, echo: Callable[[str], None] | None = None,
                   progress: Progress | None = None, execution: Execution = Execution(),
                   announce: bool = True) -> RunSummary:
    """Run (or, with ``execution.resume``, complete) the trials of ``exp`` into a run directory.

    With ``resume`` the directory must exist; trials with a readable ``result.json`` are kept and the
    rest rerun (their partial files removed first). A config edited since the start is refused
    unless ``force`` (:class:`~sdlrun.rundir.directory.RunDir`). With ``announce`` the run directory
    is said when the run starts; Ctrl-C says it again with the ``--resume`` command.
    """
    path = Path(out_dir) if out_dir is not None else default_run_dir(exp)
    resume = execution.resume
    run = RunDir(path, exp, resume=resume, force=execution.force)
    trials = list(range(exp.trials.count))
    done = [t for t in trials if resume and load_result(run.path, t) is not None]
    todo = [t for t in trials if t not in done]
    if resume and not todo and run.was_complete and echo:
        echo(f"{run.path}: nothing to do, all {len(trials)} trial(s) are recorded (the summary below is "
             "the recorded one)")
    if announce and echo:
        echo(f"run directory: {run.path}")
    if progress is not None:
        progress.start(len(trials), len(done))
    exp_json = exp.model_dump_json()
    try:
        for r in run_trials(exp_json, run.path, todo, execution.executor, execution.workers, execution.address):
            if progress is not None:
                progress.advance(r)
    except KeyboardInterrupt:
        run.release()
        if announce and echo:
            from sdlrun.campaign.sweep import interrupted_line

            echo(interrupted_line(run.path))
        raise
    finally:
        if progress is not None:
            progress.close()
    return finish_run(run, exp, echo)
