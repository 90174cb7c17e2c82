"""The contact stability map's cost and agreement: ``configs/contact_stability.yaml`` (60 points) run
through the CLI with 1 and 2 local workers, each timed against a baseline measured in the same run
(one bare contact trial, the same in every repeat), and the agreement stability.csv reports.

Run:  .venv/bin/python benchmarks/bench_contact_stability.py [--repeats 3]
Prints the median wall time per worker count, its ratio to the single trial, and the agreement
(the same in every repeat: the sweep is deterministic).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "configs" / "contact_stability.yaml"


def _run(args: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "sdlrun.cli", *args], check=True, cwd=ROOT, capture_output=True)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    times: dict[str, list[float]] = {"1 trial (baseline)": [], "sweep, 1 worker": [], "sweep, 2 workers": []}
    agree = None
    with tempfile.TemporaryDirectory() as d:
        for k in range(a.repeats):
            times["1 trial (baseline)"].append(_run(["simulate", str(ROOT / "configs" / "contact.yaml"), "--out",
                                                     f"{d}/one{k}", "--set", "output.plots=none"]))
            for w, key in ((1, "sweep, 1 worker"), (2, "sweep, 2 workers")):
                out = f"{d}/sweep{k}_{w}"
                times[key].append(_run(["simulate", str(CONFIG), "--out", out, "--workers", str(w)]))
                s = pd.read_csv(Path(out) / "stability.csv")
                far = s[s.margin.abs() >= 0.1]
                agree = (int(s.agree.sum()), len(s), int(far.agree.sum()), len(far))
    base = statistics.median(times["1 trial (baseline)"])
    for key, v in times.items():
        med = statistics.median(v)
        print(f"{key:22s} median {med:7.1f} s  ({med / base:5.1f}x the single trial)  runs: "
              + ", ".join(f"{x:.1f}" for x in v))
    print(f"agreement: {agree[0]}/{agree[1]} points, {agree[2]}/{agree[3]} at >= 10 % from the boundary")


if __name__ == "__main__":
    main()
