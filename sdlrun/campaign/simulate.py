"""What ``simulate`` does with its options, for the CLI and the Python API alike: the overrides its
flags stand for, a resumed run's own config (and sweep), the sweep's points, the MLflow store
checked first, then the run (or the sweep) and its tracking.

Bad input raises :class:`~sdlrun.errors.InputProblems` (one line per problem) before anything is
written; an unavailable executor raises :class:`ExecutorUnavailable` likewise.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from sdlrun.campaign.executors import ExecutorUnavailable
from sdlrun.campaign.progress import Progress
from sdlrun.campaign.sweep import SweepPoint, SweepSummary, expand_sweep, run_sweep
from sdlrun.choices import Executor
from sdlrun.errors import InputProblems
from sdlrun.experiment.loader import ConfigError, experiment_from
from sdlrun.experiment.schema import Experiment
from sdlrun.rundir.directory import read_manifest
from sdlrun.rundir.summary import RunSummary
from sdlrun.tasks.registry import task_spec

__all__ = ["ExecutorUnavailable", "Plan", "SimulateOptions", "flag_overrides", "plan", "run"]

RESUMED_CONFIG = "config.resolved.yaml"


def flag_overrides(overrides: Sequence[str], trials: int | None, seed: int | None, gui: bool) -> list[str]:
    """The ``--set`` strings with what ``--trials``, ``--seed`` and ``--gui`` stand for appended."""
    extra = list(overrides)
    if trials is not None:
        extra.append(f"trials.count={trials}")
    if seed is not None:
        extra.append(f"seed={seed}")
    if gui:
        extra.append("sim.gui=true")
    return extra


@dataclass(frozen=True)
class SimulateOptions:
    """Everything ``simulate`` takes besides the config (the CLI's flags, the API's arguments)."""

    overrides: tuple[str, ...] = ()
    out: Path | None = None
    resume: Path | None = None
    force: bool = False
    sweep: tuple[str, ...] = ()
    executor: Executor = Executor.LOCAL
    workers: int = 1
    address: str | None = None
    mlflow_uri: str | None = None


@dataclass(frozen=True)
class Plan:
    """A checked run: the experiment, its sweep points ([] for one run), where it goes, and how."""

    exp: Experiment
    points: list[SweepPoint]
    out: Path | None
    options: SimulateOptions
    sweep: tuple[str, ...]
    mlflow_uri: str | None


def _resumed(resume: Path, options: SimulateOptions, has_config: bool) -> tuple[Path, tuple[str, ...]]:
    """A resumed run's config file and its recorded ``--sweep`` strings."""
    if has_config or options.overrides or options.sweep:
        raise InputProblems(["--resume takes only the run directory (its config.resolved.yaml); drop CONFIG, "
                             "--set, --trials, --seed, --sweep"])
    config = resume / RESUMED_CONFIG
    if not config.is_file():
        raise InputProblems([f"{config}: missing (not an sdlrun run directory)"])
    recorded = read_manifest(resume).get("sweep")  # a sweep resumes as the sweep it was
    if isinstance(recorded, dict) and isinstance(recorded.get("cli_sweep"), list):
        return config, tuple(str(s) for s in recorded["cli_sweep"])
    return config, ()


def _check_engines(exps: list[Experiment]) -> None:
    """Each engine the run uses loads here, and where its trials render (a grasp trial's eye-in-hand
    frame) its renderer starts: a renderer that cannot may abort the process (MuJoCo without an
    OpenGL platform), so the kit probes it in a child, before anything runs."""
    from sdlrun.sim.engines import engine_problem

    renders: dict[str, bool] = {}
    for e in exps:
        renders[str(e.sim.engine)] = renders.get(str(e.sim.engine), False) or task_spec(e.task).grasps
    for engine, r in renders.items():
        why = engine_problem(engine, renders=r)
        if why:
            raise InputProblems([f"sim.engine: {engine}: {why}"])


def plan(config: str | Path | Experiment | dict | None, options: SimulateOptions) -> Plan:
    """Check everything before anything runs: the config (or the resumed run's), the sweep, MLflow."""
    sweep, out = tuple(options.sweep), options.out
    if options.resume is not None:
        config, sweep = _resumed(Path(options.resume), options, config is not None)
        out = Path(options.resume)
    if config is None:
        raise InputProblems(["missing CONFIG (or --resume RUN_DIR)"])
    exp = experiment_from(config, list(options.overrides))
    points = expand_sweep(config, list(options.overrides), list(sweep), exp) if isinstance(config, (str, Path)) \
        else []
    if not points and exp.sweep is not None:
        raise ConfigError(["sweep: a sweep needs its config as a YAML path (each point is loaded from it)"])
    _check_engines([exp, *(p.exp for p in points)])
    if Executor(options.executor) is Executor.RAY:
        from sdlrun.campaign.executors import check_ray

        check_ray(options.address)  # before anything is written (ExecutorUnavailable: one line, exit 2)
    uri = options.mlflow_uri or exp.output.mlflow_uri
    if uri:
        from sdlrun.campaign.tracking import MlflowUnavailable, check_mlflow

        try:
            uri = check_mlflow(uri)
        except MlflowUnavailable as e:
            raise InputProblems([str(e)]) from None
    return Plan(exp, points, out, options, sweep, uri)


def run(p: Plan, progress: Progress | None = None, echo: Callable[[str], None] | None = None
        ) -> tuple[RunSummary | SweepSummary, str | None]:
    """Run a checked plan; (its summary, the MLflow run id or None)."""
    o = p.options
    from sdlrun.campaign.execution import Execution

    execution = Execution(executor=Executor(o.executor), workers=o.workers, address=o.address,
                          resume=o.resume is not None, force=o.force)
    if p.points:
        summary = run_sweep(p.exp, p.points, out=p.out, progress=progress, echo=echo, execution=execution,
                            cli_sweep=list(p.sweep))
    else:
        from sdlrun.campaign.runner import run_experiment

        summary = run_experiment(p.exp, out_dir=p.out, echo=echo, progress=progress, execution=execution)
    return summary, (_track(p, summary) if p.mlflow_uri else None)


def _track(p: Plan, summary) -> str:
    """Log the finished run (or sweep) to MLflow; its run id."""
    import pandas as pd

    from sdlrun.campaign.tracking import log_run, log_sweep

    if p.points:
        subs = [(summary.run_dir / "points" / q.dirname, q.exp,
                 pd.read_csv(summary.run_dir / "points" / q.dirname / "metrics.csv")) for q in p.points]
        return log_sweep(p.mlflow_uri, summary.run_dir, p.exp, subs)
    return log_run(p.mlflow_uri, summary.run_dir, p.exp, summary.metrics, summary.completion())
