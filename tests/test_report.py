"""`sdlrun report` on CI smoke runs; the effort study; paper-vs-physics computed; bad input."""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd
import pytest

from sdlrun.cli import app
from sdlrun.experiment.loader import load_experiment
from sdlrun.reporting.physics import condition_of, condition_prediction, paper_vs_physics
from sdlrun.reporting.render import SUMMARY_COLUMNS
from sdlrun.reporting.tables import fmt, load_reference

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
    # the smoke runs all succeed: the taxonomy says so, and failures.csv has its header only
    assert "## Outcomes and failures" in md and "No trial failed." in md
    assert pd.read_csv(report_dir / "failures.csv").empty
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


def _ideal_reach_work(M, B, K, cfg):
    """W = ∫F·v dt of the ideal target model moved by the unsaturated hand along its minimum-jerk
    target over the reach and the hold (fine semi-implicit Euler, 1D along the reach)."""
    from sdlrun.tasks.effort.hand import min_jerk

    dt, x, v, w = 1e-5, 0.0, 0.0, 0.0
    d, T_r, kh, bh = cfg.pull_distance_m, cfg.reach_duration_s, cfg.hand_stiffness_N_m, cfg.hand_damping_Ns_m
    for k in range(int(round((T_r + cfg.hold_s) / dt))):
        s, ds = min_jerk(k * dt / T_r)
        F = kh * (d * s - x) - bh * (v - d * ds / T_r)
        v += (F - B * v - K * x) / M * dt
        x += v * dt
        w += F * v * dt
    return w


def test_effort_study_matches_the_ideal_reaches(smoke_runs):
    e = pd.read_csv(smoke_runs["hold"] / "effort.csv")
    main = e[e["mode"] != "damping_curve"].set_index("mode")
    assert list(main.index) == ["admittance", "free_drive", "paper_gains", "high_damping", "stop_and_guide", "stiff"]
    exp = load_experiment(smoke_runs["hold"] / "config.resolved.yaml")
    c, a = exp.effort, exp.controller.admittance
    for mode, B, K in (("admittance", a.B_d, a.K_d), ("free_drive", a.B_d, 0.0),
                       ("high_damping", c.high_damping_B_Ns_m, a.K_d)):
        assert bool(main.loc[mode, "reached"]) and not bool(main.loc[mode, "hand_oscillates"])
        assert main.loc[mode, "work_J"] == pytest.approx(_ideal_reach_work(a.M_d, B, K, c), rel=0.05), mode
    assert abs(main.loc["stiff", "distance_m"]) < 0.001 and not bool(main.loc["stiff", "reached"])  # the PID holds
    assert main.loc["stiff", "peak_force_N"] == pytest.approx(30.0, rel=1e-6)  # the hand saturates
    for mode in main.index:
        log = pd.read_csv(smoke_runs["hold"] / "effort" / f"{mode}_timeseries.csv")
        assert len(log) == round(main.loc[mode, "duration_s"] * 500)


def test_metrics_csv_has_table2_columns_in_the_documented_set(smoke_runs):
    text = (ROOT / "docs" / "metrics.md").read_text() + (ROOT / "docs" / "outputs.md").read_text()
    for name in ("hold", "grasp"):
        for col in pd.read_csv(smoke_runs[name] / "metrics.csv").columns:
            assert f"`{re.sub(r'^force[0-9]+_', 'force{i}_', col)}`" in text, col
    for col in SUMMARY_COLUMNS:
        assert f"`{col}`" in (ROOT / "docs" / "metrics.md").read_text(), col


def test_paper_vs_physics_compares_each_figure_under_its_own_condition():
    ref = load_reference()
    sim, exp_col = paper_vs_physics(ref)
    assert "= 1.118 ≥ 1" in sim and "under 12 N for 2 s is 11.9" in sim and "F/K = 12 cm" in sim
    assert "under 18 N for 2 s is 17.86" in exp_col  # the experiment's largest push, not the simulation's
    # the energy is stated for a 10 N perturbation: its closed form is (10/12)² of the 12 N one
    e10 = condition_prediction(ref["gains"], condition_of(ref, "energy_dissipated_J", "simulation"))
    e12 = condition_prediction(ref["gains"], ref["conditions"]["simulation"])
    assert condition_of(ref, "energy_dissipated_J", "simulation")["force_N"] == 10.0
    assert e10["energy_dissipated_J"] == pytest.approx(e12["energy_dissipated_J"] * (10 / 12) ** 2, rel=1e-4)
    assert f"energy dissipation: paper 0.21 J vs {fmt(e10['energy_dissipated_J'])} J from the gains for 10 N" in sim
    soft = {**ref, "gains": {"M_d": 5.0, "B_d": 20.0, "K_d": 100.0}}
    text2 = "\n".join(paper_vs_physics(soft))
    assert "1.118" not in text2 and "≥ 1" not in text2  # ζ = 0.447 < 1: no overdamping sentence
    assert "damping ratio: paper 0.62 vs 0.447" in text2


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
                              "--set", "vision.min_inliers=10000", "--set", "output.plots=false",
                              "--set", "vision.retry_viewpoints=[]"])  # no look moves: nothing under admittance
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["report", str(out), "--out", str(tmp_path / "rep")])
    assert res.exit_code == 0, res.output
    s = pd.read_csv(tmp_path / "rep" / "summary.csv").set_index("name")
    assert s.loc["max_deviation_cm", "note"] == "n/a: no trial logged an interaction (outcomes: no_detection ×1)"
    assert s.loc["grasp_success_pct", "mean"] == 0.0 and s.loc["grasp_success_pct", "n"] == 1


def test_pose_error_has_one_definition_in_evaluate_vision_and_the_report(smoke_runs, report_dir):
    vis = pd.read_csv(smoke_runs["vision"] / "summary.csv").iloc[0]
    frames = pd.read_csv(smoke_runs["vision"] / "frames.csv")
    det_pos = frames[frames.detected & frames.object_present]
    assert vis.pose_errors_n == len(det_pos)  # every detected positive frame, not only the correct ones
    assert vis.pos_error_cm_std == pytest.approx(det_pos.pos_error_cm.std(ddof=1))
    t1 = pd.read_csv(report_dir / "summary.csv").query("table == 'table1'").set_index("name")
    # both files carry 9 significant digits
    assert t1.loc["pose_error_cm", "mean"] == pytest.approx(vis.pos_error_cm_mean, rel=1e-8)
    assert t1.loc["pose_error_cm", "std"] == pytest.approx(vis.pos_error_cm_std, rel=1e-8)
    assert t1.loc["pose_error_deg", "p95"] == pytest.approx(vis.rot_error_deg_p95, rel=1e-8)
    assert t1.loc["precision_pct", "mean"] == pytest.approx(100 * vis.precision, rel=1e-8)


def test_report_html_is_rendered_markdown_and_shows_sensing_and_warnings(tmp_path, smoke_runs):
    import json
    import shutil

    from typer.testing import CliRunner

    hw = tmp_path / "hw"
    res = CliRunner().invoke(app, ["simulate", "configs/smoke/hold_step.yaml", "--out", str(hw), "--quiet",
                                   "--set", "name=smoke_hold_hw", "--set", "sensor.profile=ur5e_builtin",
                                   "--set", "effort.enabled=false"])
    assert res.exit_code == 0, res.output
    warned = tmp_path / "warned"
    shutil.copytree(smoke_runs["hold"], warned)
    m = json.loads((warned / "manifest.json").read_text())
    m["warnings"] = ["trial 0: forces.0 (12 N, transit + 2 s for 2 s) outlasted its phase by 0.35 s"]
    (warned / "manifest.json").write_text(json.dumps(m))
    out = tmp_path / "rep"
    res = CliRunner().invoke(app, ["report", str(warned), str(hw), "--out", str(out)])
    assert res.exit_code == 0, res.output
    md, html = (out / "report.md").read_text(), (out / "report.html").read_text()
    assert "## Table II by sensing" in md and "F/T ur5e_builtin" in md and "F/T ideal" in md
    assert "## Warnings" in md and "outlasted its phase by 0.35 s" in html
    assert "<table>" in html and "<h2>Table II by sensing" in html and "**" not in html and "`" not in html


def test_failure_taxonomy_counts_outcomes_and_groups_reasons_by_pattern():
    from types import SimpleNamespace

    from sdlrun.reporting.outcomes import failure_table, outcome_counts, reason_pattern

    assert reason_pattern("measured force 112.3 N > 60 N at t = 0.914 s (transit)") == \
        "measured force # N > # N at t = # s (transit)"
    m = pd.DataFrame({"trial": [0, 1, 2, 3, 4],
                      "outcome": ["success", "protective_stop", "protective_stop", "no_detection", "success"],
                      "reason": ["book lifted and held", "measured force 61.2 N > 60 N at t = 6.7 s (close)",
                                 "measured force 75.0 N > 60 N at t = 2.1 s (close)",
                                 "look 1: too few matches (3 < 15)", "book lifted and held"]})
    def exp(name, engine="pybullet"):
        return SimpleNamespace(name=name, sim=SimpleNamespace(engine=engine))

    runs = [SimpleNamespace(exp=exp("hard"), metrics=m, path=Path("/runs/a"))]
    counts = outcome_counts(runs)
    assert counts.loc["hard"].to_dict() == {"success": 2, "protective_stop": 2, "no_detection": 1, "total": 5}
    f = failure_table(runs)
    assert list(f.trials) == [2, 1] and list(f.outcome) == ["protective_stop", "no_detection"]
    assert f.pattern[0] == "measured force # N > # N at t = # s (close)" and f.share_pct[0] == 40.0
    assert f.example_trial[0] == 1 and f.example_run[0] == "/runs/a"
    assert failure_table([SimpleNamespace(exp=exp("ok"), metrics=m[m.outcome == "success"],
                                          path=Path("/r"))]).empty
    # the same experiment in two engines is never pooled: each is named with its engine
    both = runs + [SimpleNamespace(exp=exp("hard", "mujoco"), metrics=m.iloc[:2], path=Path("/runs/b"))]
    counts = outcome_counts(both)
    assert list(counts.index) == ["hard (pybullet)", "hard (mujoco)"]
    assert counts.loc["hard (mujoco)"].to_dict() == {"success": 1, "protective_stop": 1, "no_detection": 0,
                                                     "total": 2}
    f = failure_table(both)
    assert f[f.experiment == "hard (mujoco)"].share_pct.tolist() == [50.0]


def test_table2_says_how_many_interacting_trials_lack_a_settling_time(tmp_path):
    import numpy as np

    from sdlrun.reporting.tables import table2
    from sdlrun.rundir.readers import SimRun

    exp = load_experiment(ROOT / "configs/smoke/hold_step.yaml")
    m = pd.DataFrame({"trial": [0, 1, 2], "outcome": ["success"] * 3, "max_deviation_cm": [11.9, 12.0, 11.8],
                      "settling_time_s": [1.5, np.nan, 1.7], "recovery_time_s": [1.2, 1.3, 1.25]})
    rows = {r.key: r for r in table2([SimRun(tmp_path, exp, m, None, None)], load_reference())}
    assert rows["settling_time_s"].ours == "1.60 ± 0.14 (n=2 of 3; 1 not settled)"
    note = rows["settling_time_s"].model_note
    assert "1 of 3 trials: still moving beyond the settling band at the end of the log" in note
    assert rows["recovery_time_s"].ours == "1.250 ± 0.050 (n=3)"
