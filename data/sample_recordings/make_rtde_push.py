"""Write ur_rtde_push.csv: a synthetic ur_rtde ``startFileRecording`` log of the paper's push.

The target model M ẍ + B ẋ + K x = F (M 5 kg, B 50 N s/m, K 100 N/m: configs/hold_step.yaml) under
12 N along -y for 2 s (50 ms ramps), sampled at 125 Hz (RTDE's CB-series rate) for 6 s, with 0.2 N of
white noise and a 0.3 N bias on the force, 30 µm of noise on the TCP position. A stand-in for a real
recording, so that ``sdlrun import`` can be tried without a robot; seeded, so it is reproducible.

    python data/sample_recordings/make_rtde_push.py [OUT.csv]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from sdlrun.core.dynamics.model import predict_deviation

M, B, K = 5.0, 50.0, 100.0
RATE_HZ, DURATION_S = 125.0, 6.0
P0_M = np.array([-0.13, 0.49, 0.45])
Q0_RAD = np.array([1.57, -1.57, 1.57, -1.57, -1.57, 0.0])


def main(out: Path) -> None:
    rng = np.random.default_rng(2026)
    t = np.arange(0.0, DURATION_S, 1.0 / RATE_HZ)
    s = np.clip((t - 1.0) / 0.05, 0, 1) - np.clip((t - 3.0) / 0.05, 0, 1)
    F = 12.0 * s[:, None] * np.array([0.0, -1.0, 0.0])
    x = P0_M + predict_deviation(M, B, K, t, F) + 30e-6 * rng.standard_normal((t.size, 3))
    F_meas = F + 0.2 * rng.standard_normal((t.size, 3)) + np.array([0.3, -0.1, 0.2])
    cols = ["timestamp", *(f"actual_q_{i}" for i in range(6)), *(f"actual_qd_{i}" for i in range(6)),
            *(f"actual_TCP_pose_{i}" for i in range(6)), *(f"actual_TCP_force_{i}" for i in range(6))]
    rows = []
    for k in range(t.size):
        pose = [*x[k], 0.0, 3.1416, 0.0]  # the position, then the rotation vector (tool pointing down)
        wrench = [*F_meas[k], 0.0, 0.0, 0.0]
        rows.append([1000.0 + t[k], *Q0_RAD, *np.zeros(6), *pose, *wrench])
    out.write_text(",".join(cols) + "\n" + "\n".join(",".join(f"{v:.6f}" for v in r) for r in rows) + "\n")
    print(f"wrote {out} ({len(rows)} rows)")


if __name__ == "__main__":
    if len(sys.argv) > 2 or (len(sys.argv) == 2 and sys.argv[1] in ("-h", "--help")):
        print(__doc__)
        sys.exit(0 if len(sys.argv) == 2 else 2)
    main(Path(sys.argv[1]) if len(sys.argv) == 2 else Path(__file__).with_name("ur_rtde_push.csv"))
