"""Habits users bring from Hydra: bare KEY=VALUE overrides, and sweep ranges START:STOP:STEP."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from sdlrun.campaign.sweep import SweepError, expand_sweep, range_values
from sdlrun.cli import app, bare_overrides_as_set
from sdlrun.experiment.loader import load_experiment
from tests.conftest import ROOT

HOLD = ROOT / "configs" / "smoke" / "hold_step.yaml"
VALUE_OPTIONS = {"--set", "--out", "--sweep"}


def test_a_bare_override_becomes_a_set_and_nothing_else_does(tmp_path):
    existing = tmp_path / "a=b.yaml"
    existing.write_text("name: x\n")
    args = ["cfg.yaml", "controller.admittance.B_d=20", "--out", "k=v", "--set", "a.b=1", "--out=x=y",
            str(existing), "--", "c.d=2"]
    assert bare_overrides_as_set(args, VALUE_OPTIONS) == [
        "cfg.yaml", "--set", "controller.admittance.B_d=20", "--out", "k=v", "--set", "a.b=1", "--out=x=y",
        str(existing), "--", "c.d=2"]
    assert bare_overrides_as_set(["9x=1", "=1", "a b=1"], VALUE_OPTIONS) == ["9x=1", "=1", "a b=1"]


def test_a_bare_override_through_the_cli_is_read_as_set(tmp_path):
    res = CliRunner().invoke(app, ["simulate", str(HOLD), "controller.admittance.B_d=-5", "--out",
                                   str(tmp_path / "r")])
    assert res.exit_code == 2
    assert res.output.strip().splitlines()[-1].startswith("--set controller.admittance.B_d: ")
    assert not (tmp_path / "r").exists()


def test_ranges_include_both_ends_and_keep_integers():
    assert range_values("20:80:20") == [20, 40, 60, 80]
    assert range_values("1:3") == [1, 2, 3]
    assert range_values("5:1:-2") == [5, 3, 1]
    assert range_values("0.1:0.5:0.1") == [0.1, 0.2, 0.3, 0.4, 0.5]  # rounded: never 0.30000000000000004
    assert range_values("0:1:0.3") == [0.0, 0.3, 0.6, 0.9]  # STOP off the grid: the last value below it
    assert range_values("20,50") is None and range_values("a:b") is None


@pytest.mark.parametrize("text, why", [("1:5:0", "the step 0 does not lead from 1 to 5"),
                                       ("1:5:-1", "the step -1 does not lead from 1 to 5"),
                                       ("0:1:1e-9", "1000000001 values, more than 10000")])
def test_a_range_that_cannot_be_walked_is_refused(text, why):
    with pytest.raises(ValueError, match=why):
        range_values(text)


def test_a_sweep_range_expands_to_its_points():
    exp = load_experiment(HOLD)
    points = expand_sweep(HOLD, [], ["forces.0.magnitude_N=3:12:3"], exp)
    assert [p.params["forces.0.magnitude_N"] for p in points] == [3, 6, 9, 12]
    assert [p.exp.forces[0].magnitude_N for p in points] == [3.0, 6.0, 9.0, 12.0]
    with pytest.raises(SweepError, match="not a range of values: the step 0 does not lead from 3 to 12"):
        expand_sweep(HOLD, [], ["forces.0.magnitude_N=3:12:0"], exp)
