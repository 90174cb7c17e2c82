"""One grasp trial's cost as a multiple of bare physics, with its split (same process, same run).

    .venv/bin/python benchmarks/bench_trial.py [--trials 10] [--config configs/paper_sim.yaml]

Bare physics: stepSimulation of the same world (arm held by PyBullet's velocity motors), steps/s.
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
from sdlrun.tasks.grasp import run_grasp_trial

ROOT = Path(__file__).resolve().parent.parent
SPLIT = ("setup_s", "render_s", "ik_s", "plan_wall_s", "execute_s", "write_s")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--config", default=str(ROOT / "configs" / "paper_sim.yaml"))
    ap.add_argument("--set", action="append", default=[])
    args = ap.parse_args()
    exp = load_experiment(Path(args.config), ["effort.enabled=false", *args.set])
    settle = int(round(exp.controller.settle_s * exp.controller.rate_hz))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.trials):
            bare = bare_rate(exp, 5000)
            t0 = time.perf_counter()
            r = run_grasp_trial(exp, k, trial_seed(exp.seed, k), Path(tmp) / f"t{k}", plots=exp.output.plots.draws(k))
            wall = time.perf_counter() - t0
            steps = (settle + int(r.metrics.get("steps", 0))) * exp.physics_substeps
            rows.append({"outcome": r.outcome, "wall_s": wall, "bare_steps_per_s": bare, "physics_steps": steps,
                         "multiple": wall * bare / steps, **{s: r.timing.get(s, 0.0) for s in SPLIT}})
    med = {key: statistics.median(r[key] for r in rows) for key in rows[0] if key != "outcome"}
    print(f"{args.trials} trials of {Path(args.config).name} ({', '.join(args.set) or 'as configured'}); outcomes: "
          f"{sorted({str(r['outcome']) for r in rows})}")
    print(f"trial wall time (median)      : {med['wall_s']:.3f} s for {med['physics_steps']:.0f} physics steps")
    print(f"bare physics (same process)   : {med['bare_steps_per_s']:.0f} steps/s")
    print(f"cost / bare physics (median)  : {med['multiple']:.2f}x   (target <= 8x)")
    print("split (median s): " + ", ".join(f"{s[:-2]} {med[s]:.3f}" for s in SPLIT))


if __name__ == "__main__":
    main()
