"""No value where none exists, through the CLI (`simulate configs/hold_step.yaml --set ...`, then
`report`): each case of issue 38 leaves the metric empty with its reason in metrics.csv, the
console, summary.csv and the report's Table II, never a substitute."""

from __future__ import annotations

import math

import pandas as pd
import pytest
from typer.testing import CliRunner

from sdlrun.cli import app
from sdlrun.metrics.table import parse_list


def _simulate(tmp_path, name: str, *sets: str) -> tuple[pd.Series, str]:
    out = tmp_path / name
    args = ["simulate", "configs/hold_step.yaml", "--out", str(out), "--set", "output.plots=none"]
    for s in sets:
        args += ["--set", s]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    return pd.read_csv(out / "metrics.csv", keep_default_na=True).iloc[0], res.output


def _reasons(row: pd.Series) -> dict[str, str]:
    return dict(n.split(": ", 1) for n in parse_list(row.undefined_metrics))


def test_without_stiffness_there_is_no_damping_ratio_recovery_or_overshoot(tmp_path):
    row, console = _simulate(tmp_path, "k0", "controller.admittance.K_d=0")
    why = _reasons(row)
    for name in ("damping_ratio", "damping_ratio_fit", "damping_ratio_design", "recovery_time_s",
                 "deviation_overshoot_pct", "apparent_K_N_m", "controller_K_N_m"):
        assert math.isnan(row[name]) and why[name].startswith("no stiffness"), name
    assert row.apparent_B_Ns_m == pytest.approx(50.0, rel=0.04)  # what exists is still measured
    assert "damping_ratio" not in [ln.split()[0] for ln in console.splitlines() if ln.startswith("  ") and "±" in ln]
    assert "no stiffness ×1" in console


def test_a_negative_damping_fit_is_not_published(tmp_path):
    """M 2, B 4, K 5000 under a step: the controller-side fit gives B̂ < 0 (−37 N s/m) while the
    response decays; it is refused with its reason, and no identified value is negative."""
    row, _ = _simulate(tmp_path, "stiff", "controller.admittance.M_d=2", "controller.admittance.B_d=4",
                       "controller.admittance.K_d=5000", "forces.0.shape=step")
    why = _reasons(row)
    assert why["controller_B_Ns_m"].startswith(("non-physical fit: B̂ = -", "not identified: B̂ = -"))
    for side in ("apparent", "controller"):
        for name in (f"{side}_M_kg", f"{side}_B_Ns_m", f"{side}_K_N_m"):
            assert math.isnan(row[name]) or row[name] > 0, name


def test_an_unstable_trial_is_never_timed_anywhere(tmp_path):
    row, console = _simulate(tmp_path, "unstable", "controller.admittance.M_d=1.0", "sensor.latency_s=0.006")
    assert row.outcome == "unstable"
    why = _reasons(row)
    for name in ("settling_time_s", "recovery_time_s"):
        assert math.isnan(row[name]) and why[name].startswith("unstable trial"), name
    assert "settling_time_s — unstable trial ×1" in console.replace("recovery_time_s, ", "")
    summary = pd.read_csv(tmp_path / "unstable" / "summary.csv").set_index("name")
    assert summary.loc["settling_time_s", "n"] == 0 and math.isnan(summary.loc["settling_time_s", "mean"])
    res = CliRunner().invoke(app, ["report", str(tmp_path / "unstable"), "--out", str(tmp_path / "rep")])
    assert res.exit_code == 0, res.output
    table = (tmp_path / "rep" / "report.md").read_text()
    for label in ("Recovery time", "Settling time"):
        line = next(ln for ln in table.splitlines() if ln.startswith(f"| {label} |"))
        cells = [c.strip() for c in line.split("|")]
        assert cells[3] == "not defined (1 unstable trial)", line
        assert cells[5] != "0", line  # the closed form is the configured push's, not the truncated log's


def test_a_half_sine_push_has_no_plateau_to_overshoot(tmp_path):
    row, _ = _simulate(tmp_path, "hs", "forces.0.shape=half_sine")
    assert math.isnan(row.deviation_overshoot_pct)
    assert _reasons(row)["deviation_overshoot_pct"].startswith("no plateau: the push held within 5 % of its peak")
    ramp, _ = _simulate(tmp_path, "ramp")
    assert ramp.deviation_overshoot_pct == pytest.approx(0.66, abs=0.2)  # ζ = 1.118 held 2 s: a small overshoot
