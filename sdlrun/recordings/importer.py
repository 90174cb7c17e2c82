"""``sdlrun import``: recordings of a real arm scored by the code that scores a simulated hold.

Each recording (a ROS 2 / ROS 1 bag or a ur_rtde CSV log) becomes one trial of a normal run
directory — ``trials/NNNN/timeseries.csv``, ``metrics.csv``, ``summary.csv``, the resolved config
and a manifest whose ``recording`` entry holds each file's provenance and the topic map — so that
``sdlrun report`` puts it beside a simulated run. The config (``task: hold``) supplies the gains of
the closed-form column and the metric settings. Every recording is read and checked before
anything is written.

A trial's outcome is ``unstable`` when the stability guard that watches a simulated execution
(:class:`~sdlrun.core.analysis.oscillation.OscillationGuard`, the config's ``controller.stability_guard``)
fires on the recorded force, else ``ok``.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from sdlrun.choices import Outcome, Task
from sdlrun.control.log import ControlLog
from sdlrun.core.analysis.oscillation import OscillationGuard
from sdlrun.experiment.loader import ConfigError, experiment_from
from sdlrun.experiment.schema import Experiment
from sdlrun.recordings.bag import Topics, read_bag
from sdlrun.recordings.rtde_csv import read_rtde_csv
from sdlrun.recordings.streams import RecordingError, Streams, recording_kind
from sdlrun.recordings.to_log import Frames, recording_log

__all__ = ["ImportOptions", "import_recordings", "read_recording", "recorded_outcome"]


@dataclass(frozen=True)
class ImportOptions:
    """``sdlrun import``'s flags: the topics, the frames (``--tf PARENT:CHILD``) and the sign."""

    topics: Topics = field(default_factory=Topics)
    base_frame: str = "base"
    tool_frame: str = "tool0"
    reaction: bool = False
    tare_s: float = 0.25

    @staticmethod
    def parse_tf(text: str) -> tuple[str, str]:
        parent, sep, child = text.partition(":")
        if not sep or not parent.strip() or not child.strip() or ":" in child:
            raise RecordingError([f"--tf {text!r}: expected PARENT:CHILD, e.g. base:tool0"])
        return parent.strip().lstrip("/"), child.strip().lstrip("/")


def read_recording(path: Path, options: ImportOptions) -> Streams:
    """A recording's streams, read by its kind."""
    path = Path(path)
    return read_bag(path, options.topics) if recording_kind(path) == "bag" else read_rtde_csv(path)


def recorded_outcome(log: ControlLog, exp: Experiment) -> tuple[Outcome, str]:
    """``unstable`` with the guard's reason when the simulated run's stability guard fires on the
    recorded force, else ``ok``."""
    g = exp.controller.stability_guard
    if not g.enabled or len(log) < 3:
        return Outcome.OK, ""
    T = float(np.median(np.diff(log.t_s)))
    guard = OscillationGuard(T, g.amplitude_N, g.min_frequency_hz)
    for t, f in zip(log.t_s, log.f_meas, strict=True):
        why = guard.update(float(t), f)
        if why:
            return Outcome.UNSTABLE, why
    return Outcome.OK, ""


def _sha256(path: Path) -> str | None:
    if path.is_dir():
        return None
    h = hashlib.sha256()
    with path.open("rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def import_recordings(config, overrides: Sequence[str], recordings: Sequence[Path], options: ImportOptions,
                      out: Path | None = None, echo: Callable[[str], None] | None = None, plots: bool = True):
    """Score ``recordings`` (one trial each) into a run directory; its
    :class:`~sdlrun.rundir.summary.RunSummary` and the experiment as resolved. Raises :class:`RecordingError` or
    :class:`~sdlrun.experiment.loader.ConfigError` before anything is written."""
    from sdlrun.rundir.directory import RunDir, default_run_dir
    from sdlrun.rundir.summary import RunSummary
    from sdlrun.rundir.tables import run_warnings, write_run_tables
    from sdlrun.rundir.trials import TrialResult, fresh_trial_dir, trial_dir, write_result
    from sdlrun.tasks.common import trial_seed
    from sdlrun.tasks.hold import write_hold_outputs

    if not recordings:
        raise RecordingError(["missing RECORDING (a ROS 2 bag, .mcap, .db3, .bag or ur_rtde .csv)"])
    exp = experiment_from(config, list(overrides))
    if exp.task is not Task.HOLD:
        raise ConfigError([f"{config}: task: {exp.task}: import scores a hold under pushes; use a task: hold "
                           "config (it supplies the gains and the metric settings)"])
    # one trial per recording; the effort study simulates (it has no recording), so it is off
    exp = exp.model_copy(update={"trials": exp.trials.model_copy(update={"count": len(recordings)}),
                                 "effort": exp.effort.model_copy(update={"enabled": False})})
    frames = Frames(options.base_frame, options.tool_frame, options.reaction, exp.metrics.force_threshold_N,
                    tare_s=options.tare_s)
    logs, provenance, problems = [], [], []
    for p in recordings:
        try:
            st = read_recording(Path(p), options)
            logs.append(recording_log(st, frames))
            provenance.append({"file": str(Path(p).resolve()), "sha256": _sha256(Path(p)), **st.provenance})
        except RecordingError as e:
            problems.extend(e.problems)
    if problems:
        raise RecordingError(problems)
    run = RunDir(Path(out) if out is not None else default_run_dir(exp), exp)
    run.info["recording"] = {"files": provenance, "topics": asdict(options.topics),
                             "frames": {"base": options.base_frame, "tool": options.tool_frame},
                             "wrench_sign": "reaction (flipped)" if options.reaction else "applied (F_ext)",
                             "tare_s": options.tare_s, "push_filter_hz": frames.push_filter_hz}
    results = []
    for i, log in enumerate(logs):
        tdir = trial_dir(run.path, i)
        fresh_trial_dir(tdir)
        metrics = write_hold_outputs(exp, log, tdir, plots).row()
        outcome, reason = recorded_outcome(log, exp)
        results.append(write_result(TrialResult(i, trial_seed(exp.seed, i), outcome, reason, metrics,
                                                {"source": provenance[i]["file"]}), tdir))
        if echo:
            echo(f"trial {i}: {provenance[i]['file']}: {len(log)} samples over {log.t_s[-1]:.2f} s, {outcome}")
    metrics = write_run_tables(run.path, results)
    extra = {"trials": exp.trials.count, "timing": {str(r.trial): r.timing for r in results},
             "warnings": run_warnings(results)}
    for w in extra["warnings"] if echo else []:
        echo(f"warning: {w}")
    run.write_manifest(complete=True, extra=extra)
    run.release()
    return RunSummary(run.path, metrics), exp
