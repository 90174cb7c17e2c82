"""What sensing alone changes: configs/hold_step.yaml (12 N for 2 s, M=5, B=50, K=100) with each
F/T sensor profile, against the closed form (the bar: model RMSE ≤ 5 % of the peak with the
noisiest profile). Simulated time, so the figures are deterministic for a seed.

    .venv/bin/python benchmarks/bench_sensors.py [--trials 3]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

import pandas as pd

from sdlrun.campaign.runner import run_experiment
from sdlrun.choices import SensorProfile
from sdlrun.experiment.loader import load_experiment

ROOT = Path(__file__).resolve().parent.parent
COLS = ("model_rmse_pct_of_peak", "max_deviation_cm", "force_tracking_rmse_N", "recovery_time_s", "settling_time_s",
        "damping_ratio", "energy_dissipated_J", "velocity_overshoot_pct", "peak_jerk_m_s3")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=3)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a config override (repeatable)")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for profile in SensorProfile:
            for latency in (0.0, 0.002):
                exp = load_experiment(ROOT / "configs" / "hold_step.yaml", [
                    f"sensor.profile={profile}", f"controller.latency_s={latency}", f"trials.count={args.trials}",
                    "output.plots=false", "effort.enabled=false", *args.set])
                m = run_experiment(exp, out_dir=Path(tmp) / f"{profile}_{latency}").metrics
                row = {"sensor": str(profile), "actuation_latency_s": latency}
                for c in COLS:
                    v = pd.to_numeric(m[c], errors="coerce").dropna()
                    row[c] = statistics.median(v) if len(v) else float("nan")
                    if c == "settling_time_s":
                        row["settled"] = f"{len(v)}/{len(m)}"
                rows.append(row)
    print(pd.DataFrame(rows).to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print("medians over trials; model_rmse_pct_of_peak: RMSE of (x - x_d) - closed form, % of the closed-form peak")


if __name__ == "__main__":
    main()
