"""The effort study compares with compliant baselines, sweeps hand models and flags a bouncing hand."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from sdlrun.core.stats import reduction_pct
from sdlrun.experiment.loader import load_experiment
from sdlrun.tasks.effort import MODES, hand_oscillation, run_effort_study
from tests.conftest import ROOT

HOLD = ROOT / "configs" / "smoke" / "hold_step.yaml"


def test_a_bouncing_hand_is_flagged_and_a_steady_pull_is_not():
    exp = load_experiment(HOLD)
    u = np.array([0.0, -1.0, 0.0])
    t = np.arange(0.0, 0.5, 0.002)
    steady = np.zeros((t.size, 3))
    steady[:, 1] = -8.0 * (1 - np.exp(-t / 0.05))
    assert hand_oscillation(t, steady, u, exp) == ""
    bounce = np.zeros((t.size, 3))
    bounce[:, 1] = -(9.0 + 20.0 * np.exp(-3 * t) * np.cos(2 * np.pi * 7.0 * t))  # 29 N down to −7 N along u
    why = hand_oscillation(t, bounce, u, exp)
    assert why.startswith("bounced: the hand's force along the pull swung from 29.0 N to -")


@pytest.mark.slow
def test_modes_hands_baseline_and_flags(tmp_path):
    exp = load_experiment(HOLD, ["effort.enabled=true", "effort.hands=[{stiffness_N_m: 20000, damping_Ns_m: 20}]"])
    out = run_effort_study(exp, tmp_path)
    e = pd.read_csv(tmp_path / "effort.csv")
    assert list(e["mode"]) == list(MODES) * 2 and list(e["hand"]) == [0] * 5 + [1] * 5
    main = e[e.hand == 0].set_index("mode")
    assert out["effort_baseline"] == "high_damping"
    assert out["effort_reduction_pct"] == pytest.approx(reduction_pct(main.loc["admittance", "effort_N"],
                                                                      main.loc["high_damping", "effort_N"]))
    eff = main["effort_N"]
    assert eff["high_damping"] > eff["admittance"] > eff["free_drive"]
    assert eff["stop_and_guide"] > eff["free_drive"]  # the stop costs the hand a push before it can guide
    assert main.loc["stop_and_guide", "peak_force_N"] > main.loc["free_drive", "peak_force_N"]
    assert not main.hand_oscillates.any()
    stiff_hand = e[e.hand == 1].set_index("mode")
    assert bool(stiff_hand.loc["admittance", "hand_oscillates"])  # 2·10⁴ N/m, 20 N s/m: it rings against 5 kg
    assert any("with hand 1 (20000 N/m): bounced" in w for w in out["oscillating_pulls"])
    assert (tmp_path / "effort" / "admittance_hand1_timeseries.csv").is_file()
