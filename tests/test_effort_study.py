"""The effort study: a minimum-jerk reach, named baselines with their numbers, the reduction curve over
the baseline's damping, a headline whose definition no other option moves, and a bouncing hand
flagged (sdlrun.tasks.effort)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from sdlrun.core.stats import reduction_pct
from sdlrun.experiment.loader import ConfigError, load_experiment
from sdlrun.tasks.effort.baselines import CURVE_MODE, MODES
from sdlrun.tasks.effort.hand import OperatorHand, min_jerk
from sdlrun.tasks.effort.measures import hand_oscillation, pull_measures
from sdlrun.tasks.effort.study import run_effort_study
from tests.conftest import ROOT

HOLD = ROOT / "configs" / "smoke" / "hold_step.yaml"


def test_the_minimum_jerk_profile_and_its_derivative():
    taus = np.linspace(0, 1, 201)
    s = np.array([min_jerk(t)[0] for t in taus])
    ds = np.array([min_jerk(t)[1] for t in taus])
    assert s[0] == 0 and s[-1] == pytest.approx(1.0) and min_jerk(1.7) == (1.0, 0.0)
    assert ds.max() == pytest.approx(1.875)  # the peak speed of a minimum-jerk reach: 1.875 d / T
    assert np.allclose(np.gradient(s, taus), ds, atol=2e-3)  # the derivative is the profile's


def test_the_hand_tracks_its_target_and_saturates_at_its_limit():
    hand = OperatorHand(x0_m=np.zeros(3), direction=np.array([0.0, -1.0, 0.0]), distance_m=0.05, duration_s=1.0,
                        t_start_s=0.0, stiffness_N_m=2000.0, damping_Ns_m=100.0, force_limit_N=30.0, period_s=0.002)
    a, a_dot = hand.target(0.5)
    assert a == pytest.approx([0, -0.025, 0]) and a_dot == pytest.approx([0, -0.05 * 1.875, 0])
    assert hand.at(0.5, a, a_dot) == pytest.approx(np.zeros(3))  # on target: no force
    f = hand.at(1.0, np.zeros(3), np.zeros(3))  # held back 5 cm: 100 N asked, 30 N given
    assert np.linalg.norm(f) == pytest.approx(30.0) and hand.saturated_s == pytest.approx(0.002)


def test_the_work_of_a_constant_force_over_a_known_path():
    t = np.linspace(0, 1, 501)
    x = np.zeros((t.size, 3))
    x[:, 1] = -0.05 * t
    F = np.tile([0.0, -4.0, 0.0], (t.size, 1))
    m = pull_measures(t_s=t, x_m=x, F_hand_N=F, x0_m=np.zeros(3), u=np.array([0.0, -1.0, 0.0]), distance_m=0.05)
    assert m.work_J == pytest.approx(0.2) and m.mean_force_N == pytest.approx(4.0) and m.reached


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


def test_the_stiff_servo_cannot_be_the_baseline():
    with pytest.raises(ConfigError, match="stiff cannot be the baseline: a hand cannot move a position servo"):
        load_experiment(HOLD, ["effort.enabled=true", "effort.baseline=stiff"])


def test_modes_curve_and_a_headline_no_other_option_moves(tmp_path):
    exp = load_experiment(HOLD, ["effort.enabled=true", "effort.curve_damping_Ns_m=[50, 100, 200]"])
    out = run_effort_study(exp, tmp_path / "a")
    e = pd.read_csv(tmp_path / "a" / "effort.csv")
    assert list(e["mode"]) == [*MODES, CURVE_MODE, CURVE_MODE, CURVE_MODE]
    main = e[e["mode"] != CURVE_MODE].set_index("mode")
    w = main["work_J"]
    assert out["effort_baseline"] == "high_damping"
    assert out["effort_baseline_definition"] == "a high-damping admittance (B_d = 200 N s/m, M_d and K_d as configured)"
    assert out["effort_reduction_pct"] == pytest.approx(reduction_pct(w["admittance"], w["high_damping"]))
    assert w["high_damping"] > w["admittance"] > w["free_drive"] > 0  # the damper's work grows with B_d
    assert main.loc["paper_gains", "work_J"] == pytest.approx(w["admittance"])  # the smoke config is the paper's
    assert not bool(main.loc["stiff", "reached"]) and abs(main.loc["stiff", "distance_m"]) < 1e-3
    # the curve: the configured damping gives 0 %, more damping a larger reduction, B = 200 the headline's
    curve = dict(out["effort_curve"])
    assert curve[50.0] == pytest.approx(0.0, abs=1e-9) and 0 < curve[100.0] < curve[200.0]
    assert curve[200.0] == pytest.approx(out["effort_reduction_pct"])
    # options that are not the baseline leave the headline alone
    other = load_experiment(HOLD, ["effort.enabled=true", "effort.curve_damping_Ns_m=[300]",
                                   "effort.guide_switch_s=0.6", "effort.paper_gains.B_d=80",
                                   "effort.hands=[{stiffness_N_m: 400, damping_Ns_m: 20}]"])
    again = run_effort_study(other, tmp_path / "b")
    assert again["effort_reduction_pct"] == out["effort_reduction_pct"]
    assert again["effort_baseline_definition"] == out["effort_baseline_definition"]
    assert not math.isclose(again["effort_reduction_vs_stop_and_guide_pct"],
                            out["effort_reduction_vs_stop_and_guide_pct"])  # what changed did change


def test_retired_effort_keys_are_refused_in_a_config_and_dropped_from_an_earlier_run(tmp_path):
    cfg = tmp_path / "old.yaml"
    text = HOLD.read_text()
    assert "\neffort:\n" in text
    cfg.write_text(text.replace("\neffort:\n", "\neffort:\n  high_damping_factor: 4.0\n"))
    line = cfg.read_text().splitlines().index("  high_damping_factor: 4.0") + 1
    with pytest.raises(ConfigError) as e:
        load_experiment(cfg)
    assert e.value.problems == [f"{cfg}:{line}:3: effort.high_damping_factor: retired (the high-damping baseline's "
                                "damping is a number now: effort.high_damping_B_Ns_m)"]
    assert load_experiment(cfg, drop_retired=True).effort.high_damping_B_Ns_m == 200.0
