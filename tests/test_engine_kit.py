"""A third engine is one package and one registry line: the rigid-body kit of :mod:`tests.rigid_kit`
(pinocchio's forward dynamics) runs ``task: hold`` through the real ``sdlrun simulate``."""

from __future__ import annotations

import json

import pandas as pd
import pytest
from typer.testing import CliRunner

from sdlrun.cli import app
from sdlrun.sim import engines
from sdlrun.sim.engines import EngineEntry, register


@pytest.fixture
def rigid(monkeypatch):
    """The registry with the rigid engine in it, restored after the test."""
    monkeypatch.setattr(engines, "_ENTRIES", dict(engines._ENTRIES))
    monkeypatch.setattr(engines, "_KITS", dict(engines._KITS))
    register(EngineEntry(name="rigid", kit="tests.rigid_kit", package="pin"))  # the one line
    return "rigid"


def _simulate(tmp_path, *sets: str):
    out = tmp_path / "run"
    args = ["simulate", "configs/smoke/hold_step.yaml", "--quiet", "--out", str(out), "--set", "effort.enabled=false",
            "--set", "output.plots=none", *(a for s in sets for a in ("--set", s))]
    return CliRunner().invoke(app, args), out


def test_a_registered_kit_runs_a_hold_through_the_cli_and_tracks_the_closed_form(rigid, tmp_path):
    res, out = _simulate(tmp_path, f"sim.engine={rigid}")
    assert res.exit_code == 0, res.output
    m = pd.read_csv(out / "metrics.csv")
    assert list(m["outcome"]) == ["ok"]
    # the 12 N push on M 5, B 50, K 100 (ζ 1.118): the rigid arm under the admittance follows the model
    assert 9.0 < m["max_deviation_cm"].iloc[0] < 11.0
    assert m["model_rmse_pct_of_peak"].iloc[0] < 1.0  # 0.23 % measured (PyBullet: 0.29 %)
    assert abs(m["max_deviation_cm"].iloc[0] - m["model_peak_deviation_cm"].iloc[0]) < 0.2
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["engine"] == "rigid"


def test_an_engine_not_registered_is_refused_in_one_line(tmp_path):
    res, out = _simulate(tmp_path, "sim.engine=rigid")
    assert res.exit_code == 2
    assert res.output.strip().splitlines()[-1] == "--set sim.engine: Input should be 'pybullet' or 'mujoco'"
    assert not out.exists()


def test_the_registry_knows_its_choices_without_loading_an_engine(rigid):
    assert engines.engine_names() == ["pybullet", "mujoco", "rigid"]
    assert engines.renderer_names() == ["tiny", "mujoco"]  # the rigid kit draws nothing
    assert engines.renderer_engine("tiny") == "pybullet"
    assert engines.entry("rigid").gui is False


def test_an_engine_whose_kit_does_not_load_is_refused_before_anything_runs(rigid, tmp_path):
    register(EngineEntry(name="ghost", kit="tests.no_such_kit", package="ghost-engine",
                         install_hint="pip install ghost-engine"))
    res, out = _simulate(tmp_path, "sim.engine=ghost")
    assert res.exit_code == 2
    assert res.output.strip().splitlines()[-1] == ("sim.engine: ghost: its kit does not load here (pip install "
                                                   "ghost-engine): No module named 'tests.no_such_kit'")
    assert not out.exists()
