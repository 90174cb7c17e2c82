"""The stability guard: growing or sustained oscillations of the measured force end the execution as
``unstable``; noise, pushes, impacts and a decaying ringing never do."""

from __future__ import annotations

import math
import re

import numpy as np
import pandas as pd
import pytest

from sdlrun.core.analysis.oscillation import OscillationGuard
from tests.conftest import ROOT

T = 0.002


def _run(force_y: np.ndarray) -> tuple[str | None, float]:
    guard = OscillationGuard(T, amplitude_N=5.0, min_frequency_hz=5.0)
    for k, f in enumerate(force_y):
        why = guard.update(k * T, (0.0, float(f), 0.0))
        if why:
            return why, k * T
    return None, math.nan


def _oscillation(freq_hz: float, growth_per_half: float, start_N: float, t_end: float = 3.0) -> np.ndarray:
    t = np.arange(0.0, t_end, T)
    rate = math.log(growth_per_half) * 2 * freq_hz  # amplitude × growth every half period
    return start_N * np.exp(rate * t) * np.sin(2 * math.pi * freq_hz * t)


def test_a_growing_oscillation_is_caught_with_its_frequency_before_it_is_large():
    why, t = _run(_oscillation(20.0, 1.1, 1.0))
    assert why is not None and "growing 20.0 Hz oscillation of the measured force along y" in why
    amplitude_then = 1.0 * 1.1 ** (2 * 20.0 * t)
    assert amplitude_then < 10.0  # caught a few half-cycles after passing 5 N


def test_explosive_growth_is_caught_within_four_half_cycles_of_the_threshold():
    why, t = _run(_oscillation(24.0, 9.0, 1e-4))
    assert why is not None and re.search(r"growing 2[34]\.\d Hz .*×(8\.[89]|9\.[01])\d per half-cycle", why)
    assert 1e-4 * 9.0 ** (2 * 24.0 * t) < 9.0 * 5.0 * 2  # at most one half-cycle past 5 N


def test_a_sustained_limit_cycle_is_named_sustained():
    why, _ = _run(6.0 * np.sin(2 * math.pi * 15.0 * np.arange(0.0, 2.0, T)))
    assert why is not None and re.match(r"unstable: a sustained 1[45]\.\d Hz oscillation", why)


@pytest.mark.parametrize("signal", ["decaying", "slow", "noise", "step", "impact", "small"])
def test_stable_signals_never_trip_the_guard(signal):
    rng = np.random.default_rng(5)
    t = np.arange(0.0, 10.0, T)
    f = {
        "decaying": 30.0 * np.exp(-8.0 * t) * np.sin(2 * math.pi * 20.0 * t),  # ×0.82 per half-cycle
        "slow": 20.0 * np.sin(2 * math.pi * 1.0 * t),  # the target's own motion: below 5 Hz
        "noise": rng.normal(0.0, 1.0, t.size),
        "step": 12.0 * (t > 1.0) + rng.normal(0.0, 0.7, t.size),
        "impact": 25.0 * np.exp(-30.0 * np.clip(t - 2.0, 0, None)) * np.cos(2 * math.pi * 60.0 * (t - 2.0)) * (t > 2.0)
        + rng.normal(0.0, 0.3, t.size),
        "small": 4.0 * np.sin(2 * math.pi * 20.0 * t),  # sustained but below the amplitude threshold
    }[signal]
    assert _run(f) == (None, pytest.approx(math.nan, nan_ok=True))


@pytest.mark.slow
@pytest.mark.parametrize("sets, outcome", [
    (["sensor.latency_s=0.01", "controller.admittance.M_d=0.5"], "unstable"),  # delay vs a tool heavier than M_d
    (["sensor.latency_s=0.002", "controller.admittance.M_d=0.5"], "ok"),  # its stable neighbour
    (["sensor.latency_s=0.02", "controller.pid.kp=30"], "unstable"),  # 20 ms of sensor delay, a soft joint loop
    (["sensor.latency_s=0.02"], "ok"),  # its stable neighbour
])
def test_unstable_loops_end_as_unstable_and_their_neighbours_complete(tmp_path, sets, outcome):
    import sdlrun

    run = sdlrun.simulate(config=str(ROOT / "configs" / "smoke" / "hold_step.yaml"), trials=1, out=tmp_path / "r",
                          overrides=[*sets, "effort.enabled=false", "output.plots=none"])
    m = run.metrics.iloc[0]
    assert m.outcome == outcome, m.reason
    if outcome == "unstable":
        assert "Hz oscillation of the measured force" in m.reason
        s = pd.read_csv(run.run_dir / "summary.csv").set_index("name")
        assert s.loc["outcome_unstable", "count"] == 1  # a result, counted like any outcome


def test_joint_loop_radius_against_closed_forms_and_the_recurrence():
    from sdlrun.core.stability.joint_loop import joint_loop_radius

    assert joint_loop_radius(300.0, 0.0, 0.002, 0) == pytest.approx(0.4)  # |1 − K_P T|
    assert joint_loop_radius(1200.0, 0.0, 0.002, 0) == pytest.approx(1.4)  # K_P T = 2.4 > 2
    for kp, ki, T, d in ((300.0, 22500.0, 0.002, 0), (300.0, 22500.0, 0.002, 2), (300.0, 22500.0, 0.008, 0)):
        rho = joint_loop_radius(kp, ki, T, d)
        v, integral, u_hist = [0.0], 0.0, [0.0] * (d + 1)  # simulate the loop's recurrence to a unit step
        for _ in range(4000):
            e = 1.0 - v[-1]
            integral += e * T
            u_hist.append(kp * e + ki * integral)
            v.append(v[-1] + T * u_hist[-1 - d])
        err = abs(v[-1] - 1.0) + abs(v[-2] - 1.0)
        assert (rho < 1.0) == (err < 1e-6), (kp, ki, T, d, rho, err)


@pytest.mark.parametrize("sets, radius", [(["controller.rate_hz=125"], "2.419"),
                                          (["controller.latency_s=0.004"], "1.066")])
def test_validation_refuses_a_joint_loop_without_margin(sets, radius):
    from sdlrun.errors import InputProblems
    from sdlrun.experiment.loader import load_experiment

    with pytest.raises(InputProblems) as e:
        load_experiment(ROOT / "configs" / "hold_step.yaml", sets)
    (line,) = e.value.problems
    assert "controller.pid.kp: the joint velocity loop is unstable" in line and f"spectral radius {radius}" in line
    load_experiment(ROOT / "configs" / "hold_step.yaml", ["controller.latency_s=0.002"])  # 1 period: stable
