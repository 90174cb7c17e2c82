"""Parameter sweeps: a ``sweep:`` section (grid or zip over config paths) and ``--sweep path=v1,v2``.

Each point is a complete sub-run ``RUN/points/pNNN`` whose resolved config is the base config with
the point's values set (through the same override machinery as ``--set``, so a bad value names its
path), ``sweep`` removed, and the name ``<name>.pNNN``. ``RUN/sweep.csv`` lists the points; a task that
maps stability (``task: contact``) also gets ``RUN/stability.csv`` (:mod:`.stability_map`).
CLI sweeps form a grid with each other and with the YAML points.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import pandas as pd

from sdlrun.campaign.execution import Execution
from sdlrun.campaign.progress import SweepProgress
from sdlrun.choices import Executor, Outcome, SweepMode
from sdlrun.errors import InputProblems, shown
from sdlrun.experiment.loader import ConfigError, load_experiment
from sdlrun.experiment.schema import Experiment
from sdlrun.metrics import METRIC
from sdlrun.metrics.definitions import SWEEP
from sdlrun.rundir.directory import OutputDirError, RunDir, default_run_dir, write_csv_atomic
from sdlrun.rundir.stability import COLUMNS as STABILITY_COLUMNS
from sdlrun.rundir.stability import agreement, stability_row
from sdlrun.rundir.trials import RESULT_FILE, trial_dir
from sdlrun.tasks.registry import task_spec
from sdlrun.yaml_input import YamlInputError, load_value

__all__ = ["SweepError", "SweepPoint", "SweepSummary", "expand_sweep", "range_values", "run_sweep"]


class SweepError(InputProblems):
    """Bad sweep specification or a point whose values do not validate."""


@dataclass
class SweepPoint:
    index: int
    params: dict[str, Any]
    exp: Experiment

    @property
    def dirname(self) -> str:
        return f"p{self.index:03d}"


#: config paths a sweep may not vary: each point gets its own name, directory and no sweep of its own
NOT_SWEEPABLE = ("name", "output.dir", "sweep")


def _not_sweepable(key: str) -> str | None:
    k = key.strip()
    if any(k == n or k.startswith(n + ".") for n in NOT_SWEEPABLE):
        return (f"{k}: a sweep sets this for each point itself (its name, its directory points/pNNN, no sweep "
                "inside); sweep another key")
    return None


_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
#: a range of values, START:STOP:STEP (both ends included; STEP 1 when left out)
RANGE = re.compile(rf"^\s*({_NUMBER})\s*:\s*({_NUMBER})\s*(?::\s*({_NUMBER})\s*)?$")


def range_values(text: str) -> list[int | float] | None:
    """The values of ``START:STOP[:STEP]`` — START, START + STEP, … up to STOP included (integers when
    all three are) — or None when ``text`` is no range. ValueError for a step of 0, of the wrong sign,
    or one that gives more than MAX_SWEEP_POINTS values."""
    m = RANGE.match(text)
    if m is None:
        return None
    a, b, step = m.group(1), m.group(2), m.group(3) or "1"
    ints = all(re.fullmatch(r"[-+]?\d+", v) for v in (a, b, step))
    start, stop, d = (int(v) if ints else float(v) for v in (a, b, step))
    if d == 0 or (stop - start) * d < 0:
        raise ValueError(f"the step {step} does not lead from {a} to {b}")
    q = (stop - start) / d  # steps to STOP; a relative tolerance keeps a STOP on the grid in it
    n = int(math.floor(q + 1e-9 * max(1.0, abs(q)))) + 1
    if n > MAX_SWEEP_POINTS:
        raise ValueError(f"{n} values, more than {MAX_SWEEP_POINTS}")
    return [start + i * d if ints else round(start + i * d, 12) for i in range(n)]


def _cli_axes(specs: list[str]) -> dict[str, list[Any]]:
    axes, problems = {}, []
    for given in specs:
        key, sep, values = given.partition("=")
        raw = shown(given)
        if not sep or not key.strip() or not values.strip():
            problems.append(f"--sweep {raw}: expected PATH=V1,V2,... or PATH=START:STOP:STEP, e.g. "
                            "controller.admittance.B_d=20,50,80 or controller.admittance.B_d=20:80:30")
            continue
        if key.strip() in axes:
            problems.append(f"--sweep {raw}: {key.strip()} is swept twice; give its values once (V1,V2,...)")
            continue
        why = _not_sweepable(key)
        if why:
            problems.append(f"--sweep {raw}: {why}")
            continue
        try:
            span = range_values(values)
        except ValueError as e:
            problems.append(f"--sweep {raw}: not a range of values: {e}")
            continue
        if span is not None:
            axes[key.strip()] = span
            continue
        try:
            axes[key.strip()] = [load_value(v) for v in values.split(",")]
        except YamlInputError:
            problems.append(f"--sweep {raw}: values must be YAML scalars separated by commas")
    if problems:
        raise SweepError(problems)
    return axes


def _combos(mode: SweepMode, axes: dict[str, list[Any]]) -> list[dict[str, Any]]:
    if not axes:
        return [{}]
    keys = list(axes)
    if SweepMode(mode) is SweepMode.ZIP:
        return [dict(zip(keys, vals, strict=True)) for vals in zip(*axes.values(), strict=True)]
    return [dict(zip(keys, vals, strict=True)) for vals in itertools.product(*axes.values())]


#: sweep points at most: each is a run directory, validated before anything runs (a 10⁶-point grid
#: once expanded without bound: 607 MB after 90 s)
MAX_SWEEP_POINTS = 10_000


def _count(mode: SweepMode, axes: dict[str, list[Any]]) -> int:
    """How many points ``_combos`` would give, without building them."""
    if not axes:
        return 1
    sizes = [len(v) for v in axes.values()]
    return min(sizes) if SweepMode(mode) is SweepMode.ZIP else math.prod(sizes)


def sweep_size(exp: Experiment) -> int:
    """The points of the config's own sweep (``sweep.parameters``; 1 without one)."""
    return _count(exp.sweep.mode, dict(exp.sweep.parameters)) if exp.sweep else 1


def expand_sweep(config: Path, overrides: list[str], cli: list[str], exp: Experiment) -> list[SweepPoint]:
    """The sweep's points, each validated; [] when neither the config nor the CLI sweeps anything."""
    bad = [f"{config}: sweep.parameters.{why}" for k in (exp.sweep.parameters if exp.sweep else {})
           if (why := _not_sweepable(k))]
    if bad:
        raise SweepError(bad)
    axes = _cli_axes(cli)
    both = [k for k in axes if exp.sweep and k in exp.sweep.parameters]
    if both:
        raise SweepError([f"--sweep {k}: also swept by the config's sweep.parameters; sweep it in one place"
                          for k in both])
    n = sweep_size(exp) * _count(SweepMode.GRID, axes)
    if n > MAX_SWEEP_POINTS:
        raise SweepError([f"{config}: the sweep has {n} points, more than {MAX_SWEEP_POINTS} (each is a run "
                          "directory); sweep fewer values or split it"])
    yaml_points = _combos(exp.sweep.mode, dict(exp.sweep.parameters)) if exp.sweep else [{}]
    cli_points = _combos(SweepMode.GRID, axes)
    combos = [{**a, **b} for a in yaml_points for b in cli_points]
    if combos == [{}]:
        return []
    points, problems = [], []
    for i, params in enumerate(combos):
        sets = [f"{k}={json.dumps(v)}" for k, v in params.items()] + ["sweep=null", f"name={exp.name}.p{i:03d}"]
        try:
            points.append(SweepPoint(i, params, load_experiment(config, list(overrides) + sets)))
        except ConfigError as e:
            label = ", ".join(f"{k}={v}" for k, v in params.items())
            problems += [f"sweep point {i} ({label}): {line}" for line in e.problems]
    if problems:
        raise SweepError(problems)
    return points


@dataclass
class SweepSummary:
    run_dir: Path
    points: pd.DataFrame
    failed_runs: int

    def table(self, verbose: bool = False) -> str:
        """One row per point (each point's run directory holds its own summary)."""
        from sdlrun.core.numbers import fmt

        return self.points.to_string(index=False, float_format=fmt)

    def to_json(self) -> str:
        import json

        return json.dumps({"run_dir": str(self.run_dir), "points": json.loads(self.points.to_json(orient="records"))},
                          indent=2)


def _recorded(path: Path, exp: Experiment) -> int:
    """Trials of a point's run directory that finished (their result.json exists)."""
    return sum((trial_dir(path, t) / RESULT_FILE).is_file() for t in range(exp.trials.count))


def _point_row(p: SweepPoint, m: pd.DataFrame) -> dict:
    """A point's row of sweep.csv: its parameters, its trials' outcomes, the sweep metrics' means."""
    counts = m[METRIC.outcome.name].value_counts().sort_index() if len(m) else pd.Series(dtype=int)
    row = {"point": p.index, **dict(p.params.items()), "run_dir": f"points/{p.dirname}", "trials": len(m),
           "outcomes": "; ".join(f"{k} {v}" for k, v in counts.items())}
    for col in (metric.name for metric in SWEEP):
        if col in m.columns:
            row[f"{col}_mean"] = float(pd.to_numeric(m[col], errors="coerce").astype(float).mean())
    return row


def interrupted_line(path: Path) -> str:
    """What Ctrl-C prints: where the finished trials are and how to complete the run."""
    return (f"interrupted: {path} keeps the finished trials; `sdlrun simulate --resume {path}` completes it")


def run_sweep(exp: Experiment, points: list[SweepPoint], *, out: Path | None, progress=None, echo=None,
              execution: Execution = Execution(), cli_sweep: list[str] | None = None) -> SweepSummary:
    """Run every point as a sub-run ``points/pNNN``. The ``--sweep`` strings (``cli_sweep``) are kept
    in the parent's manifest, so ``--resume`` of the parent resumes the same sweep."""
    from sdlrun.campaign.runner import run_experiment

    resume, force = execution.resume, execution.force
    run = RunDir(Path(out) if out is not None else default_run_dir(exp), exp, resume=resume, force=force)
    spec = {"points": len(points), "parameters": list(points[0].params), "cli_sweep": list(cli_sweep or [])}
    spec["sha256"] = hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()
    recorded = run.info.get("sweep", {}).get("sha256") if resume else spec["sha256"]
    if recorded != spec["sha256"] and not force:  # the config's fingerprint does not cover --sweep
        run.release()
        why = "has no sha256" if recorded is None else f"was edited since the start ({spec['sha256'][:12]} != " \
            f"{str(recorded)[:12]})"
        raise OutputDirError([f"{run.path / 'manifest.json'}: the sweep's specification {why}; resuming would "
                              "mix two sweeps in one run (--force resumes anyway)"])
    run.info["sweep"] = spec
    run.write_manifest(complete=False)
    rows, failed, stability = [], 0, []
    maps = task_spec(exp.task).maps_stability
    if echo:
        echo(f"run directory: {run.path} ({len(points)} points)")
    sweep_progress = None if progress is None else SweepProgress(
        progress, points=len(points), expected=frozenset({Outcome.UNSTABLE.value}) if maps else frozenset())
    if sweep_progress is not None:
        sweep_progress.start(sum(p.exp.trials.count for p in points),
                             sum(_recorded(run.path / "points" / p.dirname, p.exp) for p in points) if resume else 0)
    try:
        if Executor(execution.executor) is Executor.LOCAL and execution.workers > 1:  # one queue for every pair
            from sdlrun.campaign.schedule import run_points_pooled

            by_point = run_points_pooled(points, run.path, workers=execution.workers, resume=resume, force=force,
                                         progress=sweep_progress, echo=echo)
        else:
            by_point = {}
            for p in points:
                sub = run.path / "points" / p.dirname
                by_point[p.index] = run_experiment(
                    p.exp, out_dir=sub, echo=echo, announce=False,
                    progress=None if sweep_progress is None else sweep_progress.point(p.index),
                    execution=replace(execution, resume=resume and (sub / "manifest.json").is_file()))
        for p in points:
            s = by_point[p.index]
            failed += s.failed_runs
            rows.append(_point_row(p, s.metrics))
            if maps:
                stability.append(stability_row(p.index, p.exp, s.metrics, f"points/{p.dirname}"))
    except KeyboardInterrupt:
        run.release()
        if echo:
            echo(interrupted_line(run.path))
        raise
    finally:
        if sweep_progress is not None:
            sweep_progress.close()
    table = pd.DataFrame(rows)
    if maps:  # the closing table carries each point's verdicts
        verdicts = pd.DataFrame(stability)[["point", METRIC.predicted_stable.name, "stable",
                                            METRIC.contact_verdict.name]]
        table = table.merge(verdicts, on="point", how="left")
    write_csv_atomic(run.path / "sweep.csv", table)
    if maps:
        smap = pd.DataFrame(stability, columns=list(STABILITY_COLUMNS))
        write_csv_atomic(run.path / "stability.csv", smap)
        if echo:
            ok, n = agreement(smap)
            echo(f"stability map: analytic and simulated verdicts agree on {int(smap['agree'].sum())}/{len(smap)} "
                 f"points, {ok}/{n} of those >= 10 % from the boundary (stability.csv)")
    run.write_manifest(complete=True)
    run.release()
    return SweepSummary(run.path, table, failed)
