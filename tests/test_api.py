"""The Python API mirrors the commands and returns DataFrames."""

from __future__ import annotations

import pandas as pd
import pytest

import sdlrun
from sdlrun.errors import InputProblems
from sdlrun.experiment.loader import load_experiment
from tests.conftest import ROOT

HOLD = ROOT / "configs" / "smoke" / "hold_step.yaml"


@pytest.fixture(scope="module")
def hold_run(tmp_path_factory):
    return sdlrun.simulate(config=str(HOLD), overrides=["forces.0.magnitude_N=6"], trials=2,
                           out=tmp_path_factory.mktemp("api") / "hold")


def test_simulate_returns_the_run_as_dataframes(hold_run):
    from sdlrun import simulate  # the documented import

    assert simulate is sdlrun.api.simulate
    assert isinstance(hold_run.metrics, pd.DataFrame) and list(hold_run.metrics.trial) == [0, 1]
    assert set(hold_run.metrics.outcome) == {"ok"}
    assert hold_run.experiment.forces[0].magnitude_N == 6.0
    s = hold_run.summary.set_index("name")
    assert s.loc["outcome_ok", "count"] == 2 and s.loc["max_deviation_cm", "unit"] == "cm"
    # 6 N on K = 100 N/m: about 6 cm of peak deviation (half the smoke's 12 N)
    assert 4.0 < s.loc["max_deviation_cm", "mean"] < 7.0
    assert "trial_wall_s" in hold_run.timing.columns or "execute_s" in hold_run.timing.columns
    c = hold_run.completion()
    assert c["completed"] == 2 and c["trials"] == 2


def test_simulate_takes_an_experiment_object_and_gives_the_same_bytes(hold_run, tmp_path):
    exp = load_experiment(HOLD, ["forces.0.magnitude_N=6", "trials.count=2"])
    again = sdlrun.simulate(config=exp, out=tmp_path / "again")
    assert (again.run_dir / "metrics.csv").read_bytes() == (hold_run.run_dir / "metrics.csv").read_bytes()


def test_bad_input_raises_with_the_lines_the_cli_prints(tmp_path):
    with pytest.raises(InputProblems) as e:
        sdlrun.simulate(config=str(HOLD), overrides=["controller.admittance.B_d=-5"], out=tmp_path / "x")
    assert e.value.problems == ["--set controller.admittance.B_d: eq14 requires B_d > 0 (finite) on every axis, "
                                "got -5.0"]
    assert not (tmp_path / "x").exists()


def test_evaluate_vision_on_the_sample_pairs_and_report(hold_run, tmp_path):
    v = sdlrun.evaluate_vision(config=str(ROOT / "configs" / "smoke" / "vision.yaml"),
                               pairs=ROOT / "data" / "sample_pairs",
                               out=tmp_path / "pairs")
    assert len(v.frames) == 2 and v.frames.detected.all()
    assert (v.frames.corner_error_px < 3.0).all()
    r = sdlrun.report(run_dirs=[hold_run.run_dir], out=tmp_path / "rep")
    assert (tmp_path / "rep" / "report.html").is_file() and r.failures.empty
    assert "max_deviation_cm" in set(r.summary.name)


def test_evaluate_vision_saves_and_reads_recorded_frames(tmp_path):
    vision = str(ROOT / "configs" / "smoke" / "vision.yaml")
    a = sdlrun.evaluate_vision(config=vision, overrides=["vision.overlays=0"], frames=3, out=tmp_path / "a",
                               save_frames=tmp_path / "frames")
    b = sdlrun.evaluate_vision(config=vision, overrides=["vision.overlays=0"], out=tmp_path / "b",
                               recorded=tmp_path / "frames")
    assert list(a.frames.detected) == list(b.frames.detected) and len(b.frames) == 3
    with pytest.raises(InputProblems, match="exclude one another"):
        sdlrun.evaluate_vision(config=vision, recorded=tmp_path / "frames", save_frames=tmp_path / "x")


def test_report_refuses_an_unreadable_reference_before_writing(hold_run, tmp_path):
    bad = tmp_path / "ref.yaml"
    bad.write_text("table1: [1, 2]\n")
    with pytest.raises(InputProblems) as e:
        sdlrun.report(run_dirs=[hold_run.run_dir], out=tmp_path / "rep", reference=bad)
    assert e.value.problems[0].startswith(f"{bad}: cannot read the paper's figures")
    assert not (tmp_path / "rep").exists()


def test_simulate_runs_a_sweep_and_resumes_like_the_command(hold_run, tmp_path):
    run = sdlrun.simulate(config=str(HOLD), trials=1, out=tmp_path / "sw", sweep=["forces.0.magnitude_N=3,6"],
                          overrides=["output.plots=none"])
    table = run.result.points
    assert list(table["forces.0.magnitude_N"]) == [3, 6] and run.failed_runs == 0
    # the deviation follows the push (x ≈ F/K at K = 100 N/m): the 6 N point deviates about twice as far
    d3, d6 = table.max_deviation_cm_mean
    assert 1.6 < d6 / d3 < 2.4
    again = sdlrun.simulate(config=None, resume=run.run_dir)  # resumes as the sweep it was, nothing left to run
    assert (again.run_dir / "sweep.csv").read_bytes() == (run.run_dir / "sweep.csv").read_bytes()
    with pytest.raises(InputProblems) as e:
        sdlrun.simulate(config=str(HOLD), resume=run.run_dir)
    assert e.value.problems == ["--resume takes only the run directory (its config.resolved.yaml); drop CONFIG, "
                                "--set, --trials, --seed, --sweep"]
    with pytest.raises(InputProblems) as e:
        sdlrun.simulate(config=None)
    assert e.value.problems == ["missing CONFIG (or --resume RUN_DIR)"]
