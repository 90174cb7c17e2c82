"""Planners compared on the same problems: ``configs/bench_lab.yaml`` (the workcell) with
``planner.compare`` = RRT*, RRTConnect, BIT*, Informed RRT* and no straight line first, over ``--trials``
trials; per planner the problems solved and the planning time (median, p95), time to the first
solution, path length and clearance, from the run's planners.csv. Times are quoted also as ratios to
RRTConnect's median in the same run (the machine's speed cancels).

Run:  .venv/bin/python benchmarks/bench_planners.py [--trials 40] [--workers 2]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent
PLANNERS = ["rrt_star", "rrt_connect", "bit_star", "informed_rrt_star"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=40)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "run"
        subprocess.run([sys.executable, "-m", "sdlrun.cli", "simulate", str(ROOT / "configs" / "bench_lab.yaml"),
                        "--trials", str(a.trials), "--workers", str(a.workers), "--out", str(out), "--quiet",
                        "--set", f"planner.compare=[{','.join(PLANNERS)}]", "--set",
                        "planner.straight_line_first=false", "--set", "output.plots=none"],
                       check=True, cwd=ROOT, capture_output=True)
        t = pd.read_csv(out / "planners.csv")
        m = pd.read_csv(out / "metrics.csv")
    ok = t[t.solved.astype(bool)]
    base = float(ok[ok.planner == "rrt_connect"].planning_time_s.median())
    print(f"{t.groupby(['trial', 'problem']).ngroups} problems from {a.trials} trials "
          f"({int((m.outcome == 'success').sum())} grasped)")
    print(f"{'planner':18s} {'solved':>9s} {'time median':>12s} {'p95':>9s} {'x RRTConnect':>12s} "
          f"{'first sol.':>10s} {'length':>8s} {'clearance':>9s}")
    for name in PLANNERS:
        g, s = t[t.planner == name], ok[ok.planner == name]
        med = float(s.planning_time_s.median())
        p95 = 1e3 * np.percentile(s.planning_time_s, 95)
        print(f"{name:18s} {len(s):4d}/{len(g):<4d} {1e3 * med:9.1f} ms {p95:6.1f} ms "
              f"{med / base:11.2f}x {1e3 * s.time_to_first_solution_s.median():7.1f} ms "
              f"{s.length_rad.median():6.3f} rad {1e3 * s.clearance_m.median():6.1f} mm")


if __name__ == "__main__":
    main()
