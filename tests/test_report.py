"""`sdlrun report` on CI smoke runs; the effort study; paper-vs-physics computed; bad input."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from sdlrun.cli import app
from sdlrun.loader import load_experiment
from sdlrun.report.physics import paper_vs_physics
from sdlrun.report.render import SUMMARY_COLUMNS
from sdlrun.report.runs import SimRun
from sdlrun.report.tables import load_reference

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def smoke_runs(tmp_path_factory) -> dict[str, Path]:
    from typer.testing import CliRunner

    r = CliRunner()
    base = tmp_path_factory.mktemp("runs")
    out = {}
    for name, args in (("hold", ["simulate", "configs/smoke/hold_step.yaml"]),
                       ("grasp", ["simulate", "configs/smoke/grasp.yaml", "--set", "output.plots=false"]),
                       ("vision", ["evaluate-vision", "configs/smoke/vision.yaml", "--frames", "12"])):
        out[name] = base / name
        res = r.invoke(app, [*args, "--out", str(out[name])] + (["--quiet"] if args[0] == "simulate" else []))
        assert res.exit_code == 0, res.output
    return out


@pytest.fixture(scope="module")
def report_dir(smoke_runs, tmp_path_factory) -> Path:
    from typer.testing import CliRunner

    out = tmp_path_factory.mktemp("report")
    res = CliRunner().invoke(app, ["report", *map(str, smoke_runs.values()), "--out", str(out)])
    assert res.exit_code == 0, res.output
    return out


def test_report_writes_both_files_with_every_row_filled_or_na(report_dir):
    md = (report_dir / "report.md").read_text()
    html = (report_dir / "report.html").read_text()
    assert "## Table I" in md and "## Table II" in md and "## Paper vs physics" in md
    assert html.count("data:image/png;base64,") >= 3 and 'src="figures/' not in html  # self-contained
    s = pd.read_csv(report_dir / "summary.csv")
    assert tuple(s.columns) == SUMMARY_COLUMNS
    ref = load_reference()
    for table in ("table1", "table2"):
        assert set(ref[table]) <= set(s[s.table == table].name)
    for _, row in s.iterrows():
        assert row.n > 0 or str(row.note).startswith("n/a: "), (row.group, row.name)
    t1 = s[s.table == "table1"].set_index("name")
    for key in ("grasp_success_pct", "pose_error_cm", "precision_pct", "recall_pct", "detection_latency_ms", "fps"):
        assert t1.loc[key, "n"] > 0, key
    hold = s[(s.table == "table2") & (s.group == "smoke_hold_step")].set_index("name")
    assert hold.loc["damping_ratio", "mean"] == pytest.approx(hold.loc["damping_ratio", "closed_form"], rel=0.05)
    assert hold.loc["max_deviation_cm", "mean"] == pytest.approx(hold.loc["max_deviation_cm", "closed_form"], rel=0.02)
    assert hold.loc["effort_reduction_pct", "n"] == 1
    grasp = s[(s.table == "table2") & (s.group == "smoke_grasp")].set_index("name")
    assert grasp.loc["effort_reduction_pct", "note"].startswith("n/a: no effort study")


def test_effort_reduction_positive_from_two_simulations(smoke_runs):
    e = pd.read_csv(smoke_runs["hold"] / "effort.csv").set_index("mode")
    assert set(e.index) == {"admittance", "stiff"}
    assert bool(e.loc["admittance", "reached"]) and e.loc["admittance", "distance_m"] >= 0.05
    assert e.loc["stiff", "distance_m"] < 0.01  # the joint PID holds the plan
    assert e.loc["stiff", "peak_force_N"] == pytest.approx(30.0, rel=1e-6)  # the hand saturates
    assert 0 < 1 - e.loc["admittance", "effort_Ns"] / e.loc["stiff", "effort_Ns"] < 1
    for mode in ("admittance", "stiff"):
        log = pd.read_csv(smoke_runs["hold"] / "effort" / f"{mode}_timeseries.csv")
        assert len(log) == round(e.loc[mode, "duration_s"] * 500)


def test_metrics_csv_has_table2_columns_in_the_documented_set(smoke_runs):
    text = (ROOT / "docs" / "metrics.md").read_text() + (ROOT / "docs" / "outputs.md").read_text()
    for name in ("hold", "grasp"):
        for col in pd.read_csv(smoke_runs[name] / "metrics.csv").columns:
            assert f"`{col}`" in text, col
    for col in SUMMARY_COLUMNS:
        assert f"`{col}`" in (ROOT / "docs" / "metrics.md").read_text(), col


def test_paper_vs_physics_is_computed_from_the_gains():
    exp = load_experiment(ROOT / "configs" / "paper_sim.yaml")
    run = SimRun(ROOT, exp, pd.DataFrame({"trial": [], "outcome": []}), None, None)
    text = "\n".join(paper_vs_physics([run], load_reference()))
    assert "= 1.118 ≥ 1" in text and "ideal peak deviation is 11.9" in text and "F/K = 12 cm" in text
    slow = exp.model_copy(update={"controller": exp.controller.model_copy(update={
        "admittance": exp.controller.admittance.model_copy(update={"B_d": 20.0})})})
    text2 = "\n".join(paper_vs_physics([SimRun(ROOT, slow, run.metrics, None, None)], load_reference()))
    assert "1.118" not in text2 and "= 0.447" not in text2  # ζ < 1: no overdamping sentence
    assert "damping ratio: paper 0.62 (simulation) vs 0.447" in text2


def test_report_bad_input_names_the_path_and_writes_nothing(runner, tmp_path):
    empty = tmp_path / "not_a_run"
    empty.mkdir()
    out = tmp_path / "out"
    res = runner.invoke(app, ["report", str(empty), str(tmp_path / "missing"), "--out", str(out)])
    assert res.exit_code == 2
    assert f"{empty / 'manifest.json'}: missing (not an sdlrun run directory)" in res.output
    assert f"{tmp_path / 'missing'}: not a directory" in res.output
    assert not out.exists()


def test_report_incomplete_run_refused(runner, smoke_runs, tmp_path):
    import json
    import shutil

    d = tmp_path / "copy"
    shutil.copytree(smoke_runs["hold"], d)
    m = json.loads((d / "manifest.json").read_text())
    m["complete"] = False
    (d / "manifest.json").write_text(json.dumps(m))
    res = runner.invoke(app, ["report", str(d)])
    assert res.exit_code == 2 and "complete is false" in res.output
    assert not (d / "report").exists()


def test_report_says_why_when_no_trial_reached_the_interaction(runner, tmp_path):
    out = tmp_path / "nodet"
    res = runner.invoke(app, ["simulate", "configs/smoke/grasp.yaml", "--out", str(out), "--quiet",
                              "--set", "vision.min_inliers=100000", "--set", "output.plots=false"])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["report", str(out), "--out", str(tmp_path / "rep")])
    assert res.exit_code == 0, res.output
    s = pd.read_csv(tmp_path / "rep" / "summary.csv").set_index("name")
    assert s.loc["max_deviation_cm", "note"] == "n/a: no trial logged an interaction (outcomes: no_detection ×1)"
    assert s.loc["grasp_success_pct", "mean"] == 0.0 and s.loc["grasp_success_pct", "n"] == 1
