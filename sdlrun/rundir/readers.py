"""Read finished run directories (``simulate`` and ``evaluate-vision``) for ``sdlrun report``.

Everything is checked before anything is written: a directory that is not a complete sdlrun run
raises :class:`ReportInputError` with one line per problem, naming the file.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import pandas as pd

from sdlrun.control.log import ControlLog, LogFormatError
from sdlrun.experiment.loader import ConfigError, load_experiment
from sdlrun.experiment.schema import Experiment
from sdlrun.metrics import METRIC
from sdlrun.metrics.table import parse_bools, typed
from sdlrun.rundir.checks import ReportInputError, check_written, read_manifest_checked, read_table
from sdlrun.rundir.directory import FILES_KEY
from sdlrun.rundir.safe_files import UnsafeFileError
from sdlrun.rundir.timeseries import check_parquet_log, find_log, read_log
from sdlrun.rundir.trial_files import check_trial_files, scene_boxes_of, stray_trials, timeseries_problem
from sdlrun.rundir.trials import trial_dir

__all__ = ["PairsRun", "SimRun", "SweepRun", "VisionRun", "load_runs"]


@dataclass
class SimRun:
    """A ``simulate`` run: its resolved config, metrics.csv, timing.csv and effort.csv (if any)."""

    path: Path
    exp: Experiment
    metrics: pd.DataFrame
    timing: pd.DataFrame | None
    effort: pd.DataFrame | None
    manifest: dict = field(default_factory=dict, repr=False)  # manifest.json as read by the checks
    planners: pd.DataFrame | None = None  # planners.csv (planner.compare), None without one
    #: what readers derive from the run once per report (e.g. the closed-form column), by name
    derived: dict = field(default_factory=dict, repr=False, compare=False)

    @cached_property
    def trial_logs(self) -> list[tuple[str, ControlLog]]:
        """(outcome, log) of each trial's timeseries.csv as a :class:`ControlLog`, in trial order
        (missing or empty ones skipped); read once per report."""
        out = []
        for t, outcome in zip(self.metrics[METRIC.trial.name], self.metrics[METRIC.outcome.name], strict=True):
            f = find_log(trial_dir(self.path, int(t)))
            if f is not None:
                try:
                    log = read_log(f)
                except (LogFormatError, UnsafeFileError) as e:  # located already
                    raise ReportInputError([str(e)]) from None
                except (ValueError, OSError) as e:  # rows of text, a damaged body
                    raise ReportInputError([f"{f}: not a readable control log ({str(e)[:120]})"]) from None
                if len(log):
                    out.append((str(outcome), log))
        return out

    @property
    def timeseries(self) -> list[ControlLog]:
        """Each trial's log (:attr:`trial_logs`), in trial order."""
        return [log for _, log in self.trial_logs]

    def scene_boxes(self) -> list[dict]:
        """The first trial's scene.json boxes ({name, half_m, T_base}), [] without one; a damaged one
        is refused (ReportInputError naming the box and field)."""
        for t in self.metrics[METRIC.trial.name]:
            f = trial_dir(self.path, int(t)) / "scene.json"
            if os.path.lexists(f):
                return scene_boxes_of(f)
        return []


@dataclass
class VisionRun:
    """An ``evaluate-vision`` run: its resolved config and frames.csv."""

    path: Path
    exp: Experiment
    frames: pd.DataFrame
    manifest: dict = field(default_factory=dict, repr=False)  # manifest.json as read by the checks

    @property
    def recorded_dir(self) -> str | None:
        """``--recorded DIR`` (from the manifest): frames from a camera, not rendered."""
        d = self.manifest.get("recorded_dir")
        return d if isinstance(d, str) else None

    @property
    def source(self) -> str:
        return f"recorded frames from {self.recorded_dir}" if self.recorded_dir else "rendered frames"

    def overlays(self) -> list[Path]:
        return sorted((self.path / "overlays").glob("*.png"))

    def problem_frames(self) -> set[int]:
        """Frames that failed (a positive not correct, a negative detected) or were occluded."""
        f = self.frames
        s = {c: parse_bools(f[c]).fillna(False).astype(bool) for c in ("object_present", "detected", "correct",
                                                                       "occluded", "judged") if c in f.columns}
        judged = s.get("judged", pd.Series(True, index=f.index))
        bad = (s["object_present"] & ((judged & ~s["correct"]) | ~s["detected"])) | \
            (~s["object_present"] & s["detected"])
        if "occluded" in s:
            bad |= s["occluded"]
        return {int(x) for x in f.frame[bad]}


@dataclass
class SweepRun:
    """A sweep's parent directory: sweep.csv (point, parameters, run_dir) and its points' runs."""

    path: Path
    exp: Experiment
    table: pd.DataFrame
    points: list[SimRun]
    stability: pd.DataFrame | None = None  # stability.csv of a contact sweep (sdlrun.rundir.stability)

    @property
    def parameters(self) -> list[str]:
        return list(self.exp.sweep.parameters) if self.exp.sweep else \
            [c for c in self.table.columns if "." in c]


@dataclass
class PairsRun:
    """An ``evaluate-vision --pairs`` run: pairs.csv (one row per pair) and its overlays."""

    path: Path
    exp: Experiment
    pairs: pd.DataFrame
    manifest: dict

    def overlay(self, pair: int) -> Path | None:
        """The pair's overlay, when it is a regular file inside the run directory."""
        f = self.path / "overlays" / f"pair_{int(pair):03d}.png"
        return f if f.is_file() and not f.is_symlink() else None


_PAIRS = {"pair": "int", "scene": "str", "estimated": "bool", "detected": "bool", METRIC.reason.name: "str",
          "corner_error_px": "num", "transfer_error_px": "num", METRIC.inliers.name: "int", "latency_ms": "num"}
_FRAMES = {"frame": "int", "object_present": "bool", "detected": "bool", "correct": "bool", "pos_error_cm": "num",
           METRIC.rot_error_deg.name: "num", "latency_ms": "num"}
_STABILITY = {"point": "int", "M_d_kg": "num", "K_e_N_m": "num", "tau_s": "num", METRIC.predicted_stable.name: "bool",
              "stable": "bool", "margin": "num", "agree": "bool", METRIC.outcome.name: "str"}
_PLANNERS = {METRIC.trial.name: "int", "problem": "int", METRIC.planner.name: "str", "solved": "bool", "status": "str",
             "time_to_first_solution_s": "num", "planning_time_s": "num", "length_rad": "num", "clearance_m": "num",
             "iterations": "int", "collision_checks": "int"}
_SWEEP_RUN_DIR = re.compile(r"^points/p\d{3,}$")


def _sim_run(path: Path, exp: Experiment, m: dict, problems: list[str]) -> SimRun | None:
    metrics = read_table(path / "metrics.csv", problems, {METRIC.trial.name: "int",
                         METRIC.outcome.name: "outcome_value"})
    if metrics is None:
        return None
    ids = [int(t) for t in metrics[METRIC.trial.name]]
    n = m.get("trials")
    if ids != list(range(len(ids))):
        problems.append(f"{path / 'metrics.csv'}: trial ids are not 0..{len(ids) - 1} in order")
        return None
    if isinstance(n, int) and n != len(ids):
        problems.append(f"{path / 'metrics.csv'}: {len(ids)} trials, the manifest says {n}")
        return None
    before = len(problems)
    strays = stray_trials(path, len(ids))
    if strays:
        problems.append(f"{strays[0]}: not one of metrics.csv's trials 0..{len(ids) - 1} (a trial of another run?)")
    for t in ids:
        d = trial_dir(path, t)
        linked = [f for f in (d, d / "timeseries.csv", d / "timeseries.parquet", d / "scene.json") if f.is_symlink()]
        if linked:
            problems.append(f"{linked[0]}: a symlink (a report reads only the run directory's own files)")
        elif not d.is_dir():
            problems.append(f"{d}: missing (metrics.csv lists trial {t})")
        else:
            n_before = len(problems)
            if (d / "timeseries.csv").is_file():
                why = timeseries_problem(d / "timeseries.csv")
                if why:
                    problems.append(why)
            elif (d / "timeseries.parquet").is_file():
                try:
                    check_parquet_log(d / "timeseries.parquet")
                except LogFormatError as e:
                    problems.append(str(e))
            if len(problems) == n_before:
                check_trial_files(d, problems)
    if len(problems) > before:
        return None
    timing = read_table(path / "timing.csv", problems,
                        {METRIC.trial.name: "int"}) if (path / "timing.csv").is_file() else None
    effort = read_table(path / "effort.csv", problems, {"mode": "str", "work_J": "num"}) \
        if (path / "effort.csv").is_file() else None
    planners = read_table(path / "planners.csv", problems, _PLANNERS, unit_columns_numeric=False) \
        if (path / "planners.csv").is_file() else None
    if len(problems) > before:
        return None
    return SimRun(path, exp, typed(metrics), timing, effort, m, planners)


def _load_one(path: Path, problems: list[str], depth: int = 0) -> SimRun | VisionRun | SweepRun | PairsRun | None:
    if not path.is_dir():
        problems.append(f"{path}: not a directory")
        return None
    m = read_manifest_checked(path, problems)
    if m is None:
        return None
    before = len(problems)
    run = _load_contents(path, m, problems, depth)
    if run is not None:  # the contents hold; are they all the run wrote? (a cut at a row boundary)
        check_written(path, m.get(FILES_KEY), problems)
    return run if len(problems) == before else None


def _load_contents(path: Path, m: dict, problems: list[str], depth: int
                   ) -> SimRun | VisionRun | SweepRun | PairsRun | None:
    try:
        exp = load_experiment(path / "config.resolved.yaml", drop_retired=True)  # an earlier sdlrun's run reads
    except ConfigError as e:
        problems.extend(e.problems)
        return None
    if (path / "sweep.csv").is_file():
        table = read_table(path / "sweep.csv", problems, {"point": "int", "run_dir": "str"},
                           unit_columns_numeric=False)
        if table is None:
            return None
        bad = [str(d) for d in table.run_dir if not _SWEEP_RUN_DIR.match(str(d))]
        if bad or depth > 0:
            problems.append(f"{path / 'sweep.csv'}: run_dir {bad[0][:60]!r} is not a point directory "
                            "(points/pNNN)" if bad else f"{path}: a sweep inside a sweep")
            return None
        points = [_load_one(path / d, problems, depth + 1) for d in table.run_dir]
        if any(not isinstance(p, SimRun) for p in points):
            return None
        stability = None
        if (path / "stability.csv").is_file():
            stability = read_table(path / "stability.csv", problems, _STABILITY, unit_columns_numeric=False)
            if stability is None:
                return None
            if len(stability) != len(points):
                problems.append(f"{path / 'stability.csv'}: {len(stability)} rows for {len(points)} sweep points")
                return None
        return SweepRun(path, exp, table, points, stability)
    if (path / "frames.csv").is_file():
        frames = read_table(path / "frames.csv", problems, _FRAMES)
        return None if frames is None else VisionRun(path, exp, frames, m)
    if (path / "metrics.csv").is_file():
        return _sim_run(path, exp, m, problems)
    if (path / "pairs.csv").is_file():
        table = read_table(path / "pairs.csv", problems, _PAIRS, unit_columns_numeric=False)
        return None if table is None else PairsRun(path, exp, table, m)
    problems.append(f"{path}: neither metrics.csv (simulate) nor frames.csv (evaluate-vision)")
    return None


def load_runs(paths: list[Path]) -> tuple[list[SimRun], list[VisionRun], list[SweepRun], list[PairsRun]]:
    """Load every directory (a sweep contributes its points to the simulate runs); raise
    :class:`ReportInputError` listing all problems at once."""
    problems: list[str] = []
    sims: list[SimRun] = []
    visions: list[VisionRun] = []
    sweeps: list[SweepRun] = []
    pair_runs: list[PairsRun] = []
    seen: dict[str, Path] = {}
    for p in paths:
        real = os.path.realpath(p)
        if real in seen:
            problems.append(f"{p}: given twice (the same run as {seen[real]}); a run is counted once")
            continue
        seen[real] = Path(p)
        r = _load_one(Path(p), problems)
        if isinstance(r, SimRun):
            sims.append(r)
        elif isinstance(r, VisionRun):
            visions.append(r)
        elif isinstance(r, SweepRun):
            sweeps.append(r)
            sims.extend(r.points)
        elif isinstance(r, PairsRun):
            pair_runs.append(r)
    if problems:
        raise ReportInputError(problems)
    return sims, visions, sweeps, pair_runs
