"""Identification through the simulated loop (`simulate configs/hold_step.yaml` with --set gains), not
only on model signals: the controller-side fit recovers the configured law, the apparent fit shows
the loop's lag, and a sensor latency raises the apparent mass as the delayed-loop model says
(sdlrun.core.analysis.apparent). Figures measured by benchmarks/bench_identification.py."""

from __future__ import annotations

import math

import pandas as pd
import pytest
from typer.testing import CliRunner

from sdlrun import api
from sdlrun.cli import app
from sdlrun.core.analysis.apparent import delayed_apparent_mass_kg

#: the force filter (first order, 40 Hz) delays by 1/(2π 40 Hz) = 3.98 ms at low frequency; the
#: sensing adds up to a period either way (measured 3.0–6.0 ms over the six gain sets)
LAG_RANGE_MS = (2.5, 6.5)


def _hold(tmp_path, name: str, sets: list[str]) -> pd.Series:
    out = tmp_path / name
    api.simulate(config="configs/hold_step.yaml", overrides=[*sets, "output.plots=none"], out=out)
    return pd.read_csv(out / "metrics.csv").iloc[0]


@pytest.mark.parametrize("M, K", [(5.0, 100.0), (2.0, 200.0)])
@pytest.mark.parametrize("zeta", [0.3, 1.0, 4.0])
def test_the_controller_side_fit_recovers_the_law_and_the_apparent_one_its_lag(tmp_path, M, K, zeta):
    B = 2 * zeta * math.sqrt(K * M)
    r = _hold(tmp_path, "run", [f"controller.admittance.M_d={M}", f"controller.admittance.B_d={B}",
                                f"controller.admittance.K_d={K}"])
    assert r.outcome == "ok"
    assert r.controller_B_Ns_m == pytest.approx(B, rel=0.02) and r.controller_K_N_m == pytest.approx(K, rel=0.02)
    # M is poorly conditioned at ζ = 4 (a small share of the force): within its SE, or 5 %
    assert abs(r.controller_M_kg - M) <= max(0.05 * M, 2 * r.controller_M_se_kg)
    assert r.apparent_K_N_m == pytest.approx(K, rel=0.01)
    assert r.apparent_M_kg > r.controller_M_kg  # a person feels the loop's lag as mass ...
    assert LAG_RANGE_MS[0] < r.apparent_lag_ms < LAG_RANGE_MS[1]
    # ... and as damping, B_app = B_c + K_c τ at most (the delayed-loop model's first order)
    tau = r.apparent_lag_ms / 1000
    assert r.controller_B_Ns_m * 0.995 < r.apparent_B_Ns_m < r.controller_B_Ns_m + 1.2 * r.controller_K_N_m * tau
    for se in ("apparent_M_se_kg", "apparent_B_se_Ns_m", "apparent_K_se_N_m", "controller_K_se_N_m"):
        assert 0 < r[se] < math.inf, se


def test_a_sensor_latency_raises_the_apparent_mass_as_the_delayed_loop_model_says(tmp_path):
    """8 ms of reading delay: the controller-side fit stays at M_d (it uses the delayed force), the
    apparent mass is M_c + B_c τ + K_c τ²/2 with τ = the zero-latency lag + 8 ms (measured +0.3 %)."""
    base = _hold(tmp_path, "base", [])
    late = _hold(tmp_path, "late", ["sensor.latency_s=0.008"])
    assert late.controller_M_kg == pytest.approx(5.0, rel=0.02)
    tau = base.apparent_lag_ms / 1000 + 0.008
    predicted = delayed_apparent_mass_kg(M_kg=late.controller_M_kg, B_Ns_m=late.controller_B_Ns_m,
                                         K_N_m=late.controller_K_N_m, lag_s=tau)
    assert late.apparent_M_kg == pytest.approx(predicted, rel=0.02)
    assert late.apparent_M_kg > 1.1 * 5.0  # +12.7 %: what a person would feel
    assert late.apparent_lag_ms == pytest.approx(base.apparent_lag_ms + 8.0, abs=1.0)


def test_the_console_prints_each_fitted_gain_with_its_standard_error(tmp_path):
    res = CliRunner().invoke(app, ["simulate", "configs/hold_step.yaml", "--out", str(tmp_path / "c"),
                                   "--set", "output.plots=none", "--set", "sensor.profile=ur5e_builtin"])
    assert res.exit_code == 0, res.output
    for name, unit in (("apparent_M_kg", "kg"), ("apparent_B_Ns_m", "N s/m"), ("apparent_K_N_m", "N/m")):
        line = next(ln for ln in res.output.splitlines() if ln.strip().startswith(name))
        assert " ± " in line and f"(SE) {unit}" in line, line
    assert "peak_jerk_m_s3" in res.output and "at its noise floor" in res.output  # UR5e: jerk is mostly noise
