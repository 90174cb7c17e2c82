"""RRT* vs RRTConnect on seeded grasp scenes (observation pose → pre-grasp), same problems, same run.

Each scene is built exactly as a grasp trial builds it (seeded book pose, rendered frame, detection,
IK, planning scene from the detected book); then each planner solves it in a forked, seeded child.

Run:  .venv/bin/python benchmarks/bench_plan.py [--scenes 50] [--config configs/paper_sim.yaml]
                                                 [--set planner.max_iterations=500 ...]
Prints per planner: solve rate, time to first solution (median, p95), iterations to first solution,
cost (path length) at first solution vs after the full budget and after simplification, collision
checks per second; and the wall time of one full grasp trial (median of 3).
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from sdlrun.experiment.loader import load_experiment
from sdlrun.experiment.settings.planning import planner_settings
from sdlrun.experiment.settings.sim import world_spec
from sdlrun.planning.restarts import plan_with_restarts
from sdlrun.sim.bullet.planning_scene import BulletCollisionScene
from sdlrun.sim.bullet.world import World
from sdlrun.tasks.common import trial_seed
from sdlrun.tasks.grasp import setup as gs
from sdlrun.tasks.grasp.trial import GraspTrial, TrialFailed, run_grasp_trial

ROOT = Path(__file__).resolve().parent.parent


def problems(exp, n: int):
    for i in range(n):
        seed = trial_seed(exp.seed, i)
        with World(world_spec(exp)) as w:
            tr = GraspTrial(exp, seed, w)
            try:
                T_B_book = tr.observe(tr.setup())
                targets = tr.targets(T_B_book)
            except TrialFailed as e:
                print(f"scene {i}: {e.outcome} ({e.reason}); skipped")
                continue
            boxes = gs.planning_boxes(w, T_B_book, exp.object.size_m)
            yield i, seed, w.urdf, boxes, w.read_arm().q, targets.q_pre, tr.lo, tr.hi


def pct(v, q):
    return float(np.percentile(v, q)) if len(v) else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenes", type=int, default=50)
    ap.add_argument("--config", default=str(ROOT / "configs" / "paper_sim.yaml"))
    ap.add_argument("--set", action="append", default=[])
    args = ap.parse_args()
    exp = load_experiment(Path(args.config), args.set)
    base = replace(planner_settings(exp), straight_line_first=False)
    variants = {"straight line first (default)": replace(base, straight_line_first=True),
                "rrt_star, refine 300": replace(base, algorithm="rrt_star", refine_iterations=300),
                "rrt_star, refine 0": replace(base, algorithm="rrt_star", refine_iterations=0),
                "rrt_connect": replace(base, algorithm="rrt_connect")}
    stats = {name: [] for name in variants}
    for i, seed, urdf, boxes, q0, q1, lo, hi in problems(exp, args.scenes):
        with BulletCollisionScene(urdf, boxes, exp.planner.collision_margin_m, exp.gripper.stroke_m) as scene:
            for name, s in variants.items():
                r = plan_with_restarts(scene, q0, q1, lower=lo, upper=hi, settings=s, seed=seed,
                                       attempts=exp.planner.attempts)
                r.scene = i
                stats[name].append(r)
    for name, rs in stats.items():
        ok = [r for r in rs if r.solved]
        first = [r.time_to_first_solution_s * 1e3 for r in ok]
        print(f"\n{name}: solved {len(ok)}/{len(rs)} ({100 * len(ok) / max(len(rs), 1):.1f} %)")
        if not ok:
            continue
        print(f"  time to first solution: median {statistics.median(first):.1f} ms, p95 {pct(first, 95):.1f} ms")
        print(f"  iterations to first: median {statistics.median([r.iterations_to_first_solution for r in ok])}")
        print(f"  planning time (full budget): median {statistics.median([r.planning_time_s for r in ok]):.3f} s")
        print(f"  cost first {statistics.median([r.length_first_rad for r in ok]):.3f} rad -> at budget "
              f"{statistics.median([r.length_raw_rad for r in ok]):.3f} -> simplified "
              f"{statistics.median([r.length_rad for r in ok]):.3f} (medians)")
        print(f"  searches (attempts): {sum(r.attempts for r in rs)} for {len(rs)} scenes; planners: "
              f"{sorted({r.planner for r in rs})}")
        print(f"  collision checks/s: median {statistics.median([r.checks_per_s for r in ok]):.0f}")
        fails = [f"scene {r.scene}: {r.reason} ({r.iterations} iterations)" for r in rs if not r.solved]
        if fails:
            print(f"  failures: {fails}")
    walls = []
    for k in range(3):
        t0 = time.perf_counter()
        res = run_grasp_trial(exp, k, trial_seed(exp.seed, k), Path("/tmp") / f"sdlrun-bench-trial-{k}", plots=False)
        walls.append(time.perf_counter() - t0)
        print(f"full trial {k}: {res.outcome} in {walls[-1]:.2f} s")
    print(f"full grasp trial wall time: median {statistics.median(walls):.2f} s")


if __name__ == "__main__":
    main()
