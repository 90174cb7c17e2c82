"""Identification through the simulated loop (issue 38's acceptance table): `hold_step` at ζ = 0.3,
1 and 4 for (M_d, K_d) = (5, 100) and (2, 200), ideal and ``ur5e_builtin`` sensing, and the paper's
gains with a sensor latency, through :func:`sdlrun.api.simulate` (the CLI's path).

Prints, per case, the apparent and controller-side M̂, B̂, K̂ (± SE) as % of the configured gains, the
apparent lag, and for the latency cases the delayed-loop model's apparent mass
M_c + B_c τ + K_c τ²/2 with τ = the zero-latency lag + the latency.

    .venv/bin/python benchmarks/bench_identification.py [--trials N] [--out DIR]
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

import pandas as pd

from sdlrun import api
from sdlrun.core.analysis.apparent import delayed_apparent_mass_kg

GAINS = ((5.0, 100.0), (2.0, 200.0))
ZETAS = (0.3, 1.0, 4.0)
SENSING = ("ideal", "ur5e_builtin")


def _run(out: Path, overrides: list[str], trials: int) -> pd.DataFrame:
    api.simulate(config="configs/hold_step.yaml", overrides=[*overrides, "output.plots=none", f"trials.count={trials}"],
                 out=out)
    return pd.read_csv(out / "metrics.csv")


def _pct(v: float, ref: float) -> str:
    return "  n/a " if not math.isfinite(v) else f"{100 * (v / ref - 1):+6.1f}"


def _row(label: str, m: pd.DataFrame, M: float, B: float, K: float) -> str:
    r = m.iloc[0] if len(m) == 1 else m.mean(numeric_only=True)
    parts = [f"{label:<34}"]
    for side in ("apparent", "controller"):
        for sym, tag, ref in (("M", "kg", M), ("B", "Ns_m", B), ("K", "N_m", K)):
            v, se = float(r[f"{side}_{sym}_{tag}"]), float(r[f"{side}_{sym}_se_{tag}"])
            parts.append(f"{sym} {_pct(v, ref)}% ±{100 * se / ref:4.1f}")
        parts.append("|")
    parts.append(f"lag {float(r['apparent_lag_ms']):5.2f} ± {float(r['apparent_lag_se_ms']):.2f} ms")
    return " ".join(parts)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=1, help="trials per case (their mean is shown)")
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args()
    root = a.out or Path(tempfile.mkdtemp(prefix="bench_ident_"))
    print("% of the configured gain (± SE as % of it); apparent | controller-side; lag of the apparent fit")
    for M, K in GAINS:
        for z in ZETAS:
            B = 2 * z * math.sqrt(K * M)
            for sensing in SENSING:
                sets = [f"controller.admittance.M_d={M}", f"controller.admittance.B_d={B}",
                        f"controller.admittance.K_d={K}", f"sensor.profile={sensing}"]
                m = _run(root / f"M{M}_K{K}_z{z}_{sensing}", sets, a.trials)
                print(_row(f"M={M:g} K={K:g} ζ={z:g} B={B:.1f} {sensing}", m, M, B, K))
    base = _run(root / "paper_0ms", [], 1).iloc[0]
    lag0 = float(base["apparent_lag_ms"]) / 1000
    print(_row("paper gains, ideal, latency 0 ms", pd.DataFrame([base]), 5.0, 50.0, 100.0))
    for lat in (0.004, 0.008):
        r = _run(root / f"paper_{lat * 1000:g}ms", [f"sensor.latency_s={lat}"], 1).iloc[0]
        pred = delayed_apparent_mass_kg(M_kg=float(r["controller_M_kg"]), B_Ns_m=float(r["controller_B_Ns_m"]),
                                        K_N_m=float(r["controller_K_N_m"]), lag_s=lag0 + lat)
        print(_row(f"paper gains, ideal, latency {lat * 1000:g} ms", pd.DataFrame([r]), 5.0, 50.0, 100.0),
              f"| apparent M {float(r['apparent_M_kg']):.3f} kg, delayed-loop model {pred:.3f} kg "
              f"({100 * (float(r['apparent_M_kg']) / pred - 1):+.1f} %)")
    print(f"runs: {root}")


if __name__ == "__main__":
    main()
