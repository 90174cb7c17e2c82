"""Campaign wall time with 1 and 2 local workers (same config, same seeds), trials per hour, peak
memory per worker process, and the per-trial time split from timing.csv.

Run:  .venv/bin/python benchmarks/bench_campaign.py [--trials 100] [--config configs/paper_sim.yaml]
Peak memory per worker: the largest max-RSS among the worker processes (getrusage of children
is per-process maximum, read via /proc polling of the process tree).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parent.parent


def _tree_rss_mb(pid: int) -> dict[int, float]:
    out = {}
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text().split()
            status = (d / "status").read_text()
        except OSError:
            continue
        if int(stat[3]) == pid or int(d.name) == pid:
            for line in status.splitlines():
                if line.startswith("VmRSS:"):
                    out[int(d.name)] = int(line.split()[1]) / 1024
    return out


def campaign(config: str, trials: int, workers: int, out: Path) -> dict:
    cmd = [sys.executable, "-m", "sdlrun.cli", "simulate", config, "--trials", str(trials), "--out", str(out),
           "--workers", str(workers), "--set", "output.plots=false", "--set", "effort.enabled=false", "--quiet"]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    peak: dict[int, float] = {}
    stop = threading.Event()

    def poll():
        while not stop.is_set():
            for k, v in _tree_rss_mb(proc.pid).items():
                peak[k] = max(peak.get(k, 0.0), v)
            time.sleep(0.5)

    th = threading.Thread(target=poll, daemon=True)
    th.start()
    rc = proc.wait()
    stop.set()
    th.join()
    wall = time.perf_counter() - t0
    workers_rss = [v for k, v in peak.items() if k != proc.pid] or [peak.get(proc.pid, float("nan"))]
    return {"rc": rc, "wall_s": wall, "peak_worker_mb": max(workers_rss), "driver_mb": peak.get(proc.pid),
            "timing": pd.read_csv(out / "timing.csv"), "metrics": out / "metrics.csv"}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--config", default="configs/paper_sim.yaml")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="sdlrun-bench-campaign-"))
    res = {w: campaign(args.config, args.trials, w, tmp / f"w{w}") for w in (1, 2)}
    same = res[1]["metrics"].read_bytes() == res[2]["metrics"].read_bytes()
    for w, r in res.items():
        print(f"workers {w}: exit {r['rc']}, wall {r['wall_s']:.1f} s ({r['wall_s'] / 60:.2f} min), "
              f"{3600 * args.trials / r['wall_s']:.0f} trials/h, peak RSS per worker {r['peak_worker_mb']:.0f} MB")
    print(f"speed-up 2 vs 1 worker: {res[1]['wall_s'] / res[2]['wall_s']:.2f}x; metrics.csv identical: {same}")
    t = res[1]["timing"]
    cols = [c for c in ("setup_s", "render_s", "ik_s", "plan_wall_s", "write_s", "trial_wall_s") if c in t.columns]
    med = {c: statistics.median(t[c].dropna()) for c in cols}
    if "detection_latency_ms" in t.columns:
        med["vision_s"] = statistics.median(t.detection_latency_ms.dropna()) / 1000
    known = sum(v for k, v in med.items() if k != "trial_wall_s")
    med["execute_s (rest)"] = med.get("trial_wall_s", float("nan")) - known
    print("per-trial split, 1 worker (median s): " + ", ".join(f"{k} {v:.3f}" for k, v in med.items()))
    print(f"(cpus: {os.cpu_count()}, run dirs under {tmp})")


if __name__ == "__main__":
    main()
