"""A trial's files in a run directory: where they go (``trials/<id>``), its record
(:class:`TrialResult`, ``result.json``, written last and atomically, so a trial directory without
it is incomplete and ``--resume`` reruns it), and reading that record back."""

from __future__ import annotations

import json
import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path

from sdlrun.choices import Outcome
from sdlrun.metrics import METRIC
from sdlrun.metrics.aborted import finite_only, void_aborted
from sdlrun.metrics.table import parse_list
from sdlrun.rundir.directory import FILES_KEY, write_atomic, written_sizes
from sdlrun.rundir.safe_files import is_regular_file, loads_bounded

__all__ = ["PLANS_KEY", "RESULT_FILE", "TrialResult", "fresh_trial_dir", "load_result", "store_packed", "trial_dir",
           "write_result"]

RESULT_FILE = "result.json"
#: the entry of a record's ``timing`` that holds the statistics of each of its plans (a list)
PLANS_KEY = "plans"


@dataclass
class TrialResult:
    """A trial's recorded outcome. ``metrics`` holds the metrics.csv row (deterministic values only);
    ``timing`` wall-clock figures (kept out of metrics.csv so that it is byte-reproducible)."""

    trial: int
    seed: int
    outcome: Outcome
    reason: str
    metrics: dict = field(default_factory=dict)
    timing: dict = field(default_factory=dict)

    def __post_init__(self):
        self.metrics = finite_only(void_aborted(self.metrics, self.outcome))  # no timing of an aborted run, no inf

    def row(self) -> dict:
        return {METRIC.trial.name: self.trial, METRIC.seed.name: self.seed, METRIC.outcome.name: self.outcome,
                METRIC.reason.name: self.reason, **self.metrics}

    @property
    def warnings(self) -> list[str]:
        """The trial's warnings (a list: metric ``force_warnings``), e.g. a pulse that outlasted its phase."""
        return parse_list(self.metrics.get(METRIC.force_warnings.name))



def trial_dir(run_path: Path, trial: int) -> Path:
    return Path(run_path) / "trials" / f"{trial:04d}"


def fresh_trial_dir(tdir: Path) -> None:
    """An empty trial directory (the leftovers of an interrupted attempt, or a file in its place,
    removed first)."""
    if tdir.is_symlink() or (tdir.exists() and not tdir.is_dir()):
        tdir.unlink()
    elif tdir.exists():
        shutil.rmtree(tdir)
    tdir.mkdir(parents=True)


def write_result(result: TrialResult, tdir: Path) -> TrialResult:
    """Write the trial's ``result.json`` (last, atomically: the trial is then complete)."""
    payload = {**result.row(), "timing": result.timing,
               FILES_KEY: written_sizes(tdir, exclude=(RESULT_FILE,))}  # what report checks it reads
    write_atomic(tdir / RESULT_FILE, json.dumps(payload, indent=2, default=_json_default) + "\n")
    return result


def _json_default(v):
    if hasattr(v, "item"):  # numpy scalars
        return v.item()
    if hasattr(v, "tolist"):
        return v.tolist()
    raise TypeError(f"not JSON serialisable: {type(v).__name__}")


def store_packed(run_path: Path, trial: int, files: dict[str, bytes]) -> None:
    """Write a packed trial's files into ``run_path/trials/<id>`` (atomically, ``result.json`` last)."""
    tdir = trial_dir(run_path, trial)
    fresh_trial_dir(tdir)
    for rel in sorted(files, key=lambda r: r == RESULT_FILE):
        if Path(rel).is_absolute() or ".." in Path(rel).parts:
            raise ValueError(f"packed trial file outside its directory: {rel!r}")
        write_atomic(tdir / rel, files[rel])


def load_result(run_path: Path, trial: int) -> TrialResult | None:
    """The trial's recorded result, or None when it is missing, unreadable, not a regular file in its
    own directory, or records another trial id (an incomplete trial: ``--resume`` reruns it)."""
    f = trial_dir(run_path, trial) / RESULT_FILE
    if f.parent.is_symlink() or not is_regular_file(f):  # never a link out of the run, a FIFO or a device
        return None
    try:
        d = loads_bounded(f.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(d, dict):
        return None
    timing = d.pop("timing", {})
    d.pop(FILES_KEY, None)
    keys = (METRIC.trial.name, METRIC.seed.name, METRIC.outcome.name, METRIC.reason.name)
    if not all(k in d for k in keys):
        return None
    base = [d.pop(k) for k in keys]
    try:
        outcome = Outcome(str(base[2]))
        if int(base[0]) != trial or isinstance(base[0], bool):  # the id is the directory's
            return None
        int(base[1])
    except (ValueError, TypeError, OverflowError):
        return None
    metrics = {k: (math.nan if v is None else v) for k, v in d.items()}
    if METRIC.force_warnings.name in metrics:  # a list (written before lists: a '; '-joined string)
        metrics[METRIC.force_warnings.name] = parse_list(metrics[METRIC.force_warnings.name])
    return TrialResult(int(base[0]), int(base[1]), outcome, str(base[3]), metrics, timing)
