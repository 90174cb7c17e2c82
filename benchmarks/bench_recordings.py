"""What export and import cost: a hold of ``--seconds`` simulated seconds (500 Hz) is simulated once,
then exported to MCAP and imported back ``--repeats`` times, each timed in-process against the
simulation of the same hold measured in the same run (the baseline). Also prints the round trip's
agreement (peak deviation, identified M, B, K; the same in every repeat: both are deterministic).

Run:  .venv/bin/python benchmarks/bench_recordings.py [--seconds 30] [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import pandas as pd

from sdlrun.api import export_mcap, import_recordings, simulate

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "configs" / "hold_step.yaml"


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    over = [f"sim.max_duration_s={a.seconds}", "output.plots=none", "trials.count=1"]
    times: dict[str, list[float]] = {"simulate (baseline)": [], "export": [], "import": []}
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        for k in range(a.repeats):
            dt, _ = _timed(lambda k=k: simulate(config=CONFIG, overrides=over, out=d / f"sim{k}"))
            times["simulate (baseline)"].append(dt)
            dt, res = _timed(lambda k=k: export_mcap(run_dir=d / f"sim{k}", mcap=d / f"h{k}.mcap"))
            times["export"].append(dt)
            dt, back = _timed(lambda k=k: import_recordings(recordings=[d / f"h{k}.mcap"],
                                                            config=d / f"sim{k}" / "config.resolved.yaml",
                                                            tf="base:tcp", out=d / f"back{k}"))
            times["import"].append(dt)
        size_mb = (d / "h0.mcap").stat().st_size / 1e6
        sim = pd.read_csv(d / "sim0" / "metrics.csv").iloc[0]
        rec = back.metrics.iloc[0]
    n = res.counts["/tf"]
    base = statistics.median(times["simulate (baseline)"])
    print(f"hold of {a.seconds:g} s: {n} control periods, {sum(res.counts.values())} messages, {size_mb:.1f} MB MCAP")
    for key, v in times.items():
        med = statistics.median(v)
        print(f"{key:20s} median {med:6.2f} s ({med / base:4.2f}x the simulation; {n / med:8.0f} periods/s)  runs: "
              + ", ".join(f"{x:.2f}" for x in v))
    for name in ("max_deviation_cm", "apparent_M_kg", "apparent_B_Ns_m", "apparent_K_N_m", "settling_time_s"):
        print(f"round trip {name:18s} simulated {sim[name]:.5g}  imported {rec[name]:.5g}  "
              f"({100 * (rec[name] - sim[name]) / sim[name]:+.2f} %)")


if __name__ == "__main__":
    main()
