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


def test_plus_appends_and_adds_tilde_deletes_as_in_hydra():
    exp = load_experiment(HOLD, ["+forces={direction: x, magnitude_N: 3, start_s: 2, duration_s: 1}"])
    assert len(exp.forces) == 2 and exp.forces[1].magnitude_N == 3.0
    grown = load_experiment(HOLD, ["+forces.1.magnitude_N=3", "+forces.1.start_s=2", "+forces.1.duration_s=1",
                                   "+forces.1.direction=x"])
    assert grown.forces[1] == exp.forces[1]  # field by field, the same new item
    assert load_experiment(HOLD, ["~forces.0"]).forces == []
    assert load_experiment(HOLD, ["~effort"]).effort.enabled is False  # a deleted section takes its defaults


@pytest.mark.parametrize("override, message", [
    ("+seed=3", "--set +seed: seed is already set; seed=VALUE changes it (+ adds a key that is not there, or "
                "appends to a list)"),
    ("~nothing.here", "--set ~nothing.here: nothing.here is not in the config (nothing to delete)"),
    ("forces.3.magnitude_N=1", "--set forces.3.magnitude_N: index 3 out of range (forces has 1 items) "
                               "(+forces.1... appends one)"),
    ("~seed=3", "--set ~seed=3: expected KEY.PATH=VALUE, +KEY.PATH=VALUE (add or append) or ~KEY.PATH (delete), "
                "e.g. controller.admittance.B_d=40"),
])
def test_override_grammar_refusals_say_what_to_type(override, message):
    res = CliRunner().invoke(app, ["validate", str(HOLD), "--set", override])
    assert res.exit_code == 2 and res.output.splitlines()[0] == message, res.output


def test_validate_prints_the_composed_config_that_simulate_would_run():
    res = CliRunner().invoke(app, ["validate", str(HOLD), "controller.admittance.B_d=20", "--print"])
    assert res.exit_code == 0, res.output
    printed = res.output.split("\n", 1)[1].rsplit("ok ", 1)[0]
    import yaml

    data = yaml.safe_load(printed)
    assert data["controller"]["admittance"]["B_d"] == 20.0
    assert load_experiment(HOLD, ["controller.admittance.B_d=20"]).model_dump(mode="json") == data


def test_bare_plus_and_tilde_overrides_are_read_as_set():
    assert bare_overrides_as_set(["cfg.yaml", "+forces.1.magnitude_N=3", "~effort", "~a=b"], VALUE_OPTIONS) == [
        "cfg.yaml", "--set", "+forces.1.magnitude_N=3", "--set", "~effort", "~a=b"]


def test_every_command_that_prints_results_has_json(tmp_path):
    """--json on simulate, import, evaluate-vision, report and export: one JSON document on stdout."""
    import json

    runner = CliRunner()
    sim = runner.invoke(app, ["simulate", str(HOLD), "--out", str(tmp_path / "run"), "--json", "effort.enabled=false",
                              "output.plots=none"])
    assert sim.exit_code == 0, sim.output
    doc = json.loads(sim.stdout)
    assert doc["run_dir"] == str(tmp_path / "run") and doc["outcomes"] == {"ok": 1}
    rep = runner.invoke(app, ["report", str(tmp_path / "run"), "--out", str(tmp_path / "rep"), "--json"])
    assert rep.exit_code == 0, rep.output
    doc = json.loads(rep.stdout)
    assert doc["out"] == str(tmp_path / "rep") and str(tmp_path / "rep" / "report.md") in doc["files"]
    assert any(r["name"] == "max_deviation_cm" for r in doc["summary"])
    exp = runner.invoke(app, ["export", str(tmp_path / "run"), "--mcap", str(tmp_path / "t.mcap"), "--json"])
    assert exp.exit_code == 0, exp.output
    doc = json.loads(exp.stdout)
    assert doc["trial"] == 0 and doc["counts"]["/tf"] > 1000
    back = runner.invoke(app, ["import", str(tmp_path / "t.mcap"), "--config", str(tmp_path / "run" /
                                                                                   "config.resolved.yaml"),
                               "--tf", "base:tcp", "--out", str(tmp_path / "back"), "--json"])
    assert back.exit_code == 0, back.output
    assert json.loads(back.stdout)["trials"] == 1
    vis = runner.invoke(app, ["evaluate-vision", str(ROOT / "configs" / "smoke" / "vision.yaml"), "--frames", "2",
                              "--out", str(tmp_path / "vis"), "--json"])
    assert vis.exit_code == 0, vis.output
    assert json.loads(vis.stdout)["summary"]["frames"] == 2


def test_shell_completion_offers_config_keys_after_set():
    """bash completion (Typer's protocol) of `--set controller.adm` lists the admittance's keys."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    env = {**os.environ, "_SDLRUN_COMPLETE": "complete_bash",
           "COMP_WORDS": "sdlrun simulate configs/hold_step.yaml --set controller.adm", "COMP_CWORD": "4"}
    out = subprocess.run([str(Path(sys.executable).parent / "sdlrun")], env=env, capture_output=True, text=True,
                         cwd=ROOT).stdout.split()
    assert out == ["controller.admittance.M_d=", "controller.admittance.B_d=", "controller.admittance.K_d=",
                   "controller.admittance.discretisation="]
    from sdlrun.cli_options import complete_key

    assert complete_key("+forces.0.mag") == ["+forces.0.magnitude_N="]
