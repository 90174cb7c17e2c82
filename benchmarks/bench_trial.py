"""One grasp trial's cost as a multiple of bare physics, with its split (same process, same run), per engine.

    .venv/bin/python benchmarks/bench_trial.py [--trials 10] [--config configs/paper_sim.yaml]
        [--engine pybullet|mujoco|both]

Bare physics: the engine stepping the same world alone (``bench_hold.bare_rate``), steps/s, measured
before each trial. With ``--engine both`` the engines alternate trial by trial (the same seeds in
each), so both see the same machine load, and MuJoCo's trial wall time is also given as a multiple
of PyBullet's.
A trial's physics steps: (settle + logged control periods) × substeps. Its cost multiple is
trial_wall_s × bare steps/s ÷ physics steps: 1 would be a trial that costs only its physics.
Figures are medians over trials; the machine is shared, so compare multiples, not seconds.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from bench_hold import bare_rate  # the same bare-stepping baseline (script directory on sys.path)

from sdlrun.experiment.loader import load_experiment
from sdlrun.tasks.common import trial_seed
from sdlrun.tasks.grasp.trial import run_grasp_trial

ROOT = Path(__file__).resolve().parent.parent
SPLIT = ("setup_s", "render_s", "ik_s", "plan_wall_s", "execute_s", "write_s")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--config", default=str(ROOT / "configs" / "paper_sim.yaml"))
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--engine", choices=("pybullet", "mujoco", "both"), default="pybullet")
    args = ap.parse_args()
    engines = ("pybullet", "mujoco") if args.engine == "both" else (args.engine,)
    exps = {e: load_experiment(Path(args.config), ["effort.enabled=false", *args.set, f"sim.engine={e}"])
            for e in engines}
    rows: dict[str, list[dict]] = {e: [] for e in engines}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.trials):
            for e in engines:  # alternating: both engines see the same machine load
                exp = exps[e]
                settle = int(round(exp.controller.settle_s * exp.controller.rate_hz))
                bare = bare_rate(exp, 5000)
                t0 = time.perf_counter()
                r = run_grasp_trial(exp, k, trial_seed(exp.seed, k), Path(tmp) / f"{e}{k}",
                                    plots=exp.output.plots.draws(k))
                wall = time.perf_counter() - t0
                steps = (settle + int(r.metrics.get("steps", 0))) * exp.physics_substeps
                rows[e].append({"outcome": r.outcome, "wall_s": wall, "bare_steps_per_s": bare, "physics_steps": steps,
                                "multiple": wall * bare / steps, **{s: r.timing.get(s, 0.0) for s in SPLIT}})
    print(f"{args.trials} trials of {Path(args.config).name} ({', '.join(args.set) or 'as configured'})")
    for e in engines:
        med = {key: statistics.median(r[key] for r in rows[e]) for key in rows[e][0] if key != "outcome"}
        print(f"[{e}] outcomes: {sorted({str(r['outcome']) for r in rows[e]})}")
        print(f"  trial wall time (median)      : {med['wall_s']:.3f} s for {med['physics_steps']:.0f} physics steps")
        print(f"  bare physics (same process)   : {med['bare_steps_per_s']:.0f} steps/s")
        print(f"  cost / bare physics (median)  : {med['multiple']:.2f}x   (target <= 8x)")
        print("  split (median s): " + ", ".join(f"{s[:-2]} {med[s]:.3f}" for s in SPLIT))
    if len(engines) == 2:
        ratio = statistics.median(m["wall_s"] / p["wall_s"] for p, m in zip(rows["pybullet"], rows["mujoco"],
                                                                             strict=True))
        print(f"mujoco / pybullet trial wall time (median of per-trial ratios): {ratio:.2f}x")


if __name__ == "__main__":
    main()
