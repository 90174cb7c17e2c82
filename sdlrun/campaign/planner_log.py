"""Planner results of a run in the text log format of ``ompl::tools::Benchmark`` (``planner.log``).

Every plan of every trial is one run of its planner. The file opens in Planner Arena (or
``ompl_benchmark_statistics.py planner.log -d planner.db``). Layout, as that parser reads it::

    OMPL version <v>
    Experiment <name>
    Running on <host>
    Starting at <date>
    <<<| setup text |>>>
    <seed> is the random seed
    <t> seconds per run
    <m> MB per run
    <n> runs per planner
    <T> seconds spent to collect the data
    0 enum types
    <k> planners
    geometric_<Planner>
    <c> common properties          then c lines "name = value"
    <p> properties for each run    then p lines "name TYPE"
    <r> runs                       then r lines "v1; v2; ...; "
    .
"""

from __future__ import annotations

import datetime as _dt
import math
import socket
from importlib import metadata
from pathlib import Path

from sdlrun.choices import PlannerAlgorithm
from sdlrun.experiment.schema import Experiment
from sdlrun.metrics import METRIC
from sdlrun.planning.rrt import OMPL_PLANNERS, STRAIGHT_LINE
from sdlrun.rundir.directory import write_atomic
from sdlrun.rundir.trials import PLANS_KEY, TrialResult

__all__ = ["TABLE_COLUMNS", "write_planner_log", "write_planner_table"]

#: (log property, type, PlanResult.row() key)
_PROPS = (
    ("time", "REAL", "planning_time_s"),
    ("solved", "BOOLEAN", "solved"),
    ("approximate solution", "BOOLEAN", None),
    ("correct solution", "BOOLEAN", "solved"),
    ("time to first solution", "REAL", "time_to_first_solution_s"),
    ("first solution length", "REAL", "length_first_rad"),
    ("solution length", "REAL", "length_raw_rad"),
    ("simplified solution length", "REAL", "length_rad"),
    ("graph states", "INTEGER", "states"),
    ("iterations", "INTEGER", "iterations"),
    ("collision checks", "INTEGER", "collision_checks"),
    ("attempts", "INTEGER", "attempts"),
    ("clearance", "REAL", "clearance_m"),
    (METRIC.trial.name, "INTEGER", METRIC.trial.name),
    ("problem", "INTEGER", "problem"),
)
#: planners.csv: one row per (trial, problem, planner) of planner.compare
TABLE_COLUMNS = (METRIC.trial.name, "problem", METRIC.planner.name, "solved", "status", "time_to_first_solution_s",
                 "planning_time_s",
                 "length_rad", "clearance_m", "iterations", "collision_checks")


def _value(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float) and not math.isfinite(v):
        return ""
    return f"{v:.9g}" if isinstance(v, float) else str(v)


def _compared(results: list[TrialResult]) -> list[dict]:
    """Every planner.compare run of the trials, with its trial id."""
    return [{**c, METRIC.trial.name: r.trial} for r in results for c in (r.timing.get("compare") or [])]


def write_planner_table(path: Path, results: list[TrialResult]) -> Path | None:
    """planners.csv (:data:`TABLE_COLUMNS`) of the planner.compare runs; None (nothing written) without any."""
    import pandas as pd

    from sdlrun.rundir.directory import write_csv_atomic

    rows = _compared(results)
    if not rows:
        return None
    return write_csv_atomic(path, pd.DataFrame([{k: r.get(k) for k in TABLE_COLUMNS} for r in rows],
                                               columns=list(TABLE_COLUMNS)))


def write_planner_log(path: Path, exp: Experiment, results: list[TrialResult]) -> Path:
    """Every executed plan of every trial, and every planner.compare run (``problem``: the plan's
    index in its trial, so runs of the same problem line up across planners)."""
    by_planner: dict[str, list[dict]] = {}
    total = 0.0
    for r in results:
        for i, p in enumerate(r.timing.get(PLANS_KEY) or []):
            by_planner.setdefault(p.get(METRIC.planner.name, exp.planner.algorithm), []).append({**p,
                                  METRIC.trial.name: r.trial,
                                                                                       "problem": i})
            t = p.get("planning_time_s")
            total += t if isinstance(t, float) and math.isfinite(t) else 0.0
    for c in _compared(results):
        planner = c.get(METRIC.planner.name)
        key = f"compare:{planner}" if planner in by_planner else str(planner)
        by_planner.setdefault(key, []).append(c)
        t = c.get("planning_time_s")
        total += t if isinstance(t, float) and math.isfinite(t) else 0.0
    pl = exp.planner
    try:
        version = metadata.version("ompl")
    except metadata.PackageNotFoundError:
        version = "unknown"
    runs = max((len(v) for v in by_planner.values()), default=0)
    lines = [f"OMPL version {version}", f"Experiment sdlrun_{exp.name}", f"Running on {socket.gethostname()}",
             f"Starting at {_dt.datetime.now(_dt.UTC).strftime('%Y-%m-%d %H:%M:%S')}", "<<<|",
             f"UR5e joint space (6 DOF), grasp transit of task {exp.task}; seed {exp.seed}; "
             f"trials {exp.trials.count}", "|>>>", f"{exp.seed} is the random seed",
             f"{pl.time_limit_s:g} seconds per run", "0 MB per run", f"{runs} runs per planner",
             f"{total:.6g} seconds spent to collect the data", "0 enum types", f"{len(by_planner)} planners"]
    for name, plans in by_planner.items():
        common = {"range": pl.range_rad, "goal_bias": pl.goal_bias, "max_iterations": pl.max_iterations,
                  "refine_iterations": pl.refine_iterations, "check_resolution_rad": pl.check_resolution_rad}
        plain = name.removeprefix("compare:")
        log_name = "StraightLine" if plain == STRAIGHT_LINE else OMPL_PLANNERS[PlannerAlgorithm(plain)]
        if name != plain:  # the executed planner's own runs (with its restarts) beside its compare runs
            log_name += "_compare"
        lines += [f"geometric_{log_name}", f"{len(common)} common properties"]
        lines += [f"{k} = {v}" for k, v in common.items()]
        lines += [f"{len(_PROPS)} properties for each run"] + [f"{n} {t}" for n, t, _ in _PROPS]
        lines += [f"{len(plans)} runs"]
        lines += ["".join(f"{_value(False if key is None else p.get(key))}; " for _, _, key in _PROPS) for p in plans]
        lines += ["."]
    return write_atomic(path, "\n".join(lines) + "\n")
