"""The Python API: the three commands as functions, each returning its run as DataFrames.

    from sdlrun import simulate, evaluate_vision, report

    run = simulate(config="configs/paper_sim.yaml", overrides=["trials.count=2"], out="results/nb")
    run.metrics          # metrics.csv as a DataFrame (one row per trial)
    run.summary          # summary.csv (name, unit, mean, std, n, p95, count)
    run.timing           # timing.csv (wall clock)
    run.completion()     # {completed, trials, pct, wilson95_pct}

Each mirrors its command (``sdlrun simulate``, ``evaluate-vision``, ``report``) and takes keyword
arguments only: the config is a YAML
path, an :class:`~sdlrun.experiment.schema.Experiment` or a mapping, ``overrides`` are ``--set`` strings, ``out``
is the run directory (default ``results/<name>/<time>``). Bad input raises
:class:`~sdlrun.errors.InputProblems` (``ConfigError``, ``ReportInputError``, …), whose ``problems``
are the lines the CLI would print; nothing is printed unless ``echo`` is given.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd

from sdlrun.choices import Executor
from sdlrun.experiment.schema import Experiment

if TYPE_CHECKING:
    from sdlrun.campaign.progress import Progress
    from sdlrun.campaign.sweep import SweepSummary
    from sdlrun.rundir.summary import RunSummary

__all__ = ["ReportResult", "SimulateRun", "VisionResult", "evaluate_vision", "export_mcap", "import_recordings",
           "report", "simulate"]


def _csv(path: Path) -> pd.DataFrame:
    return pd.read_csv(path) if path.is_file() else pd.DataFrame()


@dataclass
class SimulateRun:
    """A finished ``simulate`` run directory and its tables (read when first used); ``result`` the
    run's (or the sweep's) summary as the console prints it, ``mlflow_run_id`` where it was logged."""

    run_dir: Path
    experiment: Experiment
    result: RunSummary | SweepSummary | None = field(default=None, repr=False)
    mlflow_run_id: str | None = None
    mlflow_uri: str | None = None

    @cached_property
    def metrics(self) -> pd.DataFrame:
        return _csv(self.run_dir / "metrics.csv")

    @cached_property
    def summary(self) -> pd.DataFrame:
        return _csv(self.run_dir / "summary.csv")

    @cached_property
    def timing(self) -> pd.DataFrame:
        return _csv(self.run_dir / "timing.csv")

    def completion(self) -> dict:
        """Completed trials over all, with the Wilson 95 % interval (:mod:`sdlrun.rundir.summary`)."""
        from sdlrun.rundir.summary import RunSummary

        return RunSummary(self.run_dir, self.metrics).completion()

    @property
    def failed_runs(self) -> int:
        """Trials whose software failed (outcome ``error``), over every point of a sweep."""
        return self.result.failed_runs if self.result is not None else 0


@dataclass
class VisionResult:
    """A finished ``evaluate-vision`` run: ``frames`` (frames.csv or pairs.csv) and ``summary``."""

    run_dir: Path
    summary: pd.DataFrame
    frames: pd.DataFrame = field(repr=False)


@dataclass
class ReportResult:
    """What ``report`` wrote: the files, and its ``summary`` and ``failures`` tables."""

    out: Path
    files: list[Path]

    @cached_property
    def summary(self) -> pd.DataFrame:
        return _csv(self.out / "summary.csv")

    @cached_property
    def failures(self) -> pd.DataFrame:
        return _csv(self.out / "failures.csv")


def simulate(*, config: str | Path | Experiment | dict | None = None, overrides: Sequence[str] = (),
             out: str | Path | None = None, trials: int | None = None, seed: int | None = None, workers: int = 1,
             executor: Executor | str = Executor.LOCAL, address: str | None = None,
             echo: Callable[[str], None] | None = None, mlflow_uri: str | None = None,
             resume: str | Path | None = None, force: bool = False, sweep: Sequence[str] = (),
             gui: bool = False, progress: Progress | None = None) -> SimulateRun:
    """Run an experiment's trials (``sdlrun simulate``): its ``sweep:`` section and ``sweep``
    (``PATH=V1,V2`` strings) as a sweep of sub-runs when ``config`` is a YAML path; ``resume`` a run
    directory to complete (then no config, overrides or sweep: the run's own are used);
    ``mlflow_uri`` (or ``output.mlflow_uri``) logs the run to MLflow (:mod:`sdlrun.campaign.tracking`).
    Everything is checked before anything runs (:func:`sdlrun.campaign.simulate.plan`)."""
    from sdlrun.campaign.simulate import SimulateOptions, flag_overrides, plan, run

    options = SimulateOptions(tuple(flag_overrides(overrides, trials, seed, gui)),
                              Path(out) if out is not None else None, Path(resume) if resume is not None else None,
                              force, tuple(sweep), Executor(executor), workers, address, mlflow_uri)
    checked = plan(config, options)
    result, run_id = run(checked, progress, echo)
    return SimulateRun(result.run_dir, checked.exp, result, run_id, checked.mlflow_uri)


def evaluate_vision(*, config: str | Path | Experiment | dict, overrides: Sequence[str] = (),
                    out: str | Path | None = None, frames: int | None = None,
                    pairs: str | Path | None = None, recorded: str | Path | None = None,
                    save_frames: str | Path | None = None, allow_absolute_paths: bool = False,
                    camera_topics: tuple[str, str, str] | None = None) -> VisionResult:
    """Detection and pose on rendered frames (``save_frames``: also written in the recorded format),
    on ``recorded`` RGB-D frames (a directory, or a ROS bag whose colour, aligned-depth and
    camera_info topics are ``camera_topics``), or with ``pairs`` the homography on image pairs
    (``sdlrun evaluate-vision``; the three modes exclude one another)."""
    from sdlrun.experiment.loader import ConfigError, experiment_from
    from sdlrun.rundir.directory import default_run_dir

    if sum(x is not None for x in (pairs, recorded, save_frames)) > 1:
        raise ConfigError(["--pairs, --recorded and --save-frames exclude one another (--save-frames writes "
                           "rendered frames)"])
    extra = list(overrides) + ([f"vision.frames={frames}"] if frames is not None else [])
    exp = experiment_from(config, extra)
    where = Path(out) if out is not None else default_run_dir(exp)
    if pairs is not None:
        from sdlrun.tasks.vision.pairs import run_pairs_eval

        path, summary = run_pairs_eval(exp, Path(pairs), where, allow_absolute_paths)
        return VisionResult(path, summary, _csv(path / "pairs.csv"))
    if recorded is not None:
        from sdlrun.tasks.vision.recorded import run_recorded_eval

        topics = None
        if camera_topics is not None:
            from sdlrun.recordings.bag_frames import CameraTopics

            topics = CameraTopics(*camera_topics)
        path, summary = run_recorded_eval(exp, Path(recorded), where, allow_absolute_paths, topics)
        return VisionResult(path, summary, _csv(path / "frames.csv"))
    from sdlrun.tasks.vision.rendered import run_vision_eval

    path, summary = run_vision_eval(exp, where, exp.vision.frames,
                                    Path(save_frames) if save_frames is not None else None)
    return VisionResult(path, summary, _csv(path / "frames.csv"))


def report(*, run_dirs: Sequence[str | Path], out: str | Path | None = None,
           reference: str | Path | None = None) -> ReportResult:
    """Aggregate run directories into report.md, report.html, report.tex, summary.csv and
    failures.csv (``sdlrun report``; ``out`` defaults to ``RUN_DIR/report`` for one run, else
    ``results/report/<time>``). The runs, the reference and ``out`` are checked before anything is
    written."""
    from sdlrun.reporting.render import write_report
    from sdlrun.reporting.tables import default_reference_path, load_reference
    from sdlrun.rundir.checks import ReportInputError
    from sdlrun.rundir.readers import load_runs

    paths = [Path(p) for p in run_dirs]
    if not paths:
        raise ReportInputError(["report: no run directories given"])
    sims, visions, sweeps, pair_runs = load_runs(paths)
    ref_path = Path(reference) if reference is not None else default_reference_path()
    try:
        ref = load_reference(ref_path)
    except (OSError, ValueError, KeyError) as e:
        raise ReportInputError([f"{ref_path}: cannot read the paper's figures ({e})"]) from None
    if out is None:
        if len(paths) == 1:
            out = paths[0] / "report"
        else:
            import datetime as _dt

            out = Path("results") / "report" / _dt.datetime.now(_dt.UTC).strftime("%Y%m%dT%H%M%SZ")
    if (Path(out) / "manifest.json").is_file() or (Path(out) / "metrics.csv").is_file():
        raise ReportInputError([f"{out}: a run directory (its manifest.json or metrics.csv would be overwritten); "
                                "report into a directory of its own (default: RUN_DIR/report)"])
    files = write_report(sims, visions, Path(out), ref, sweeps, pair_runs)  # creates out once all is read
    return ReportResult(Path(out), files)


def import_recordings(*, recordings: Sequence[str | Path], config: str | Path | Experiment | dict,
                      overrides: Sequence[str] = (), wrench_topic: str = "/force_torque_sensor_broadcaster/wrench",
                      tf: str = "base:tool0", pose_topic: str | None = None, reference_topic: str | None = None,
                      joint_states_topic: str | None = None, reaction: bool = False, out: str | Path | None = None,
                      echo: Callable[[str], None] | None = None, tare_s: float = 0.25) -> SimulateRun:
    """Score recordings of a real arm (``sdlrun import``; :mod:`sdlrun.recordings.importer`): one trial
    each, in a run directory ``sdlrun report`` reads beside simulated runs. ``tf`` is
    ``PARENT:CHILD`` (base and tool frames); ``joint_states_topic`` None reads ``/joint_states`` when
    the recording has it; ``tare_s`` the span at the start whose mean force is taken as zero. Every
    recording is checked before anything is written."""
    from sdlrun.recordings.bag import Topics
    from sdlrun.recordings.importer import ImportOptions
    from sdlrun.recordings.importer import import_recordings as run

    base, tool = ImportOptions.parse_tf(tf)
    topics = Topics(wrench=wrench_topic, pose=pose_topic, reference=reference_topic,
                    joint_states=joint_states_topic or "/joint_states",
                    joint_states_required=joint_states_topic is not None)
    options = ImportOptions(topics, base, tool, reaction, tare_s)
    summary, exp = run(config, list(overrides), [Path(p) for p in recordings], options,
                       Path(out) if out is not None else None, echo)
    return SimulateRun(summary.run_dir, exp, summary)


def export_mcap(*, run_dir: str | Path, mcap: str | Path, trial: int = 0):
    """Write one trial of a simulated run as a ROS 2 MCAP (``sdlrun export``;
    :mod:`sdlrun.recordings.export`); an :class:`~sdlrun.recordings.export.ExportResult`."""
    from sdlrun.recordings.export import export_mcap as run

    return run(Path(run_dir), Path(mcap), trial)
