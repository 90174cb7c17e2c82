"""The report's planner table: ``planner.compare`` runs (planners.csv) summarised per planner over the
same planning problems (reads written files only)."""

from __future__ import annotations

import numpy as np

from sdlrun.metrics import METRIC

__all__ = ["planner_lines"]


def _med(values, scale: float = 1.0, fmt: str = "{:.3g}") -> str:
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return fmt.format(scale * float(np.median(v))) if v.size else "n/a"


def _p95(values, scale: float = 1.0) -> str:
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return f"{scale * float(np.percentile(v, 95)):.3g}" if v.size else "n/a"


def planner_lines(sims) -> list[str]:
    """One table per run with planners.csv: per planner, the problems solved, the median time to
    the first solution and planning time (median, p95), the median path length and clearance, all
    over the solved problems; every planner saw the same problems (scene, start, goal, seed)."""
    md = []
    for r in sims:
        t = r.planners
        if t is None or t.empty:
            continue
        problems = t.groupby([METRIC.trial.name, "problem"]).ngroups
        rows = []
        for name, g in t.groupby(METRIC.planner.name, sort=False):
            ok = g[g.solved.astype(bool)]
            rows.append(f"| {name} | {len(ok)}/{len(g)} | {_med(ok.time_to_first_solution_s, 1e3)} | "
                        f"{_med(ok.planning_time_s, 1e3)} | {_p95(ok.planning_time_s, 1e3)} | "
                        f"{_med(ok.length_rad)} | {_med(ok.clearance_m, 1e3)} |")
        md += [f"## Planners compared: {r.exp.name}", "",
               f"Each planner of `planner.compare` on the same {problems} planning problem(s) (scene, start, goal, "
               "seed and iteration budget; no straight line first); the configured planner was executed. Medians "
               "over the solved problems; wall-clock times depend on the machine. Every run is in `planner.log` "
               "(Planner Arena) and `planners.csv`.", "",
               "| Planner | solved | first solution (ms) | planning time (ms) | p95 (ms) | path length (rad) | "
               "clearance (mm) |", "|---|---|---|---|---|---|---|", *rows, ""]
    return md
