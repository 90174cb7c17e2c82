"""One verdict per trial (issue 39, items 1-2): the analytic verdict is the conjunction of the
free-space and contact loops, with the limiting phase named and the margin signed by the verdict;
the simulated verdict separates a slow decay (settled_late) from a sustained or growing oscillation
(unstable), and the outcome agrees with it. The off-grid cases through `simulate`."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from sdlrun.cli import app
from sdlrun.core.dynamics.contact import oscillation_decay
from sdlrun.core.stability.contact_stability import ContactLoop, analyse

T = 0.002


def test_the_decay_fit_tells_a_held_envelope_from_a_decaying_one():
    t = np.arange(0.0, 4.0, T)
    held = 5.0 + 0.65 * np.sin(2 * np.pi * 26 * t)
    lam, shrink = oscillation_decay(t, held, start_s=0.5, end_s=4.0)
    assert abs(lam) < 0.01 and shrink == pytest.approx(1.0, abs=0.02)
    decaying = 5.0 + 6.0 * np.exp(-0.6 * t) * np.sin(2 * np.pi * 13 * t)
    lam, shrink = oscillation_decay(t, decaying, start_s=0.5, end_s=4.0)
    assert lam == pytest.approx(0.6, rel=0.05) and shrink < 0.2


def test_an_unstable_approach_makes_the_trial_unstable_whatever_the_stiffness():
    """A light admittance behind a delayed sensor (M_d 0.3 kg, 20 ms, 1 kg beyond the sensor) is
    unstable in free space: no contact stiffness can help, so the margin is −1 and the phase named."""
    loop = ContactLoop(M_d=0.3, B_d=10.0, K_d=100.0, K_e=5000.0, D_e=10.0, period_s=T, sensor_delay_periods=10,
                       arm_mass_kg=5.0, sensor_mass_kg=1.0)
    free = analyse(replace(loop, K_e=0.0))
    assert not free.stable and free.free_space_spectral_radius > 1.0
    v = analyse(loop)
    assert not v.stable and v.limiting_phase in ("free space", "free space and contact")
    assert v.margin == -1.0 and math.isnan(v.critical_stiffness_N_m)


def test_the_margin_has_the_verdicts_sign_when_the_boundary_lies_below():
    """Stable at K_e with the boundary at a softer stiffness: the margin is positive (it read −0.76)."""
    loop = ContactLoop(M_d=5.0, B_d=50.0, K_d=100.0, K_e=5000.0, D_e=10.0, period_s=T)
    v = analyse(loop)
    assert v.stable == (v.margin > 0)


def _contact(tmp_path, name: str, *sets: str) -> pd.Series:
    out = tmp_path / name
    args = ["simulate", "configs/contact_stability.yaml", "sweep=null", *sets, "--out", str(out)]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    return pd.read_csv(out / "metrics.csv").iloc[0]


def test_a_contact_limit_cycle_ends_unstable(tmp_path):
    """M_d 1.5 kg, K_e 2·10⁴ N/m, τ 6 ms: a 13 Hz cycle of alternating 20 N and 5.8 N strikes held
    the whole press and ended `ok`; the bounce guard now ends it, and both verdicts agree."""
    r = _contact(tmp_path, "cycle", "controller.admittance.M_d=1.5", "contact.stiffness_N_m=20000",
                 "sensor.latency_s=0.006")
    assert r.outcome == "unstable" and "bounced" in r.reason and r.contact_verdict == "unstable"
    assert not r.contact_stable and not r.predicted_stable and r.predicted_limiting_phase == "contact"


def test_a_slow_decay_is_settled_late_not_unstable(tmp_path):
    """M_d 7 kg, K_e 6000 N/m, τ 8 ms: the oscillation decays (12.4 → 1.7 N over 3.3 s) without
    settling in the window: stable, late, with its decay time; the analytic verdict agrees."""
    r = _contact(tmp_path, "slow", "controller.admittance.M_d=7", "contact.stiffness_N_m=6000",
                 "sensor.latency_s=0.008")
    assert r.outcome == "ok" and r.contact_verdict == "settled_late" and r.contact_stable
    assert 1.0 < r.contact_decay_time_s < 4.0 and r.predicted_stable


def test_a_sustained_small_cycle_is_unstable_and_the_outcome_says_so(tmp_path):
    """M_d 1.5 kg, K_e 6000 N/m, τ 6 ms: a 26 Hz ±0.66 N cycle that neither grows nor decays, below
    the guard's amplitude. The simulated verdict is unstable and so is the outcome (they agreed
    before only by accident); the analytic model predicts stable: a disagreement it keeps."""
    r = _contact(tmp_path, "small", "controller.admittance.M_d=1.5", "contact.stiffness_N_m=6000",
                 "sensor.latency_s=0.006")
    assert r.contact_verdict == "unstable" and r.outcome == "unstable" and not r.contact_stable
    assert r.reason.startswith("unstable: the contact force kept oscillating above the settled band")
    assert r.contact_band_N < 0.2  # σ at rest, not the oscillation's spread (0.66 N)
