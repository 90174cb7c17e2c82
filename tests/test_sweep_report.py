"""A sweep's report leads with its result (issue 41, item 3): the stability map before any table of
points, one compact table of points, the settings collapsed to the sweep's first point and what
varies, and no paper-vs-physics section for a task the paper has no figure of."""

from __future__ import annotations

from typer.testing import CliRunner

from sdlrun.cli import app


def test_a_stability_sweeps_report_leads_with_the_map(tmp_path):
    runner = CliRunner()
    res = runner.invoke(app, ["simulate", "configs/contact_stability.yaml", "sweep=null", "contact.stiffness_N_m=20000",
                              "sensor.latency_s=0.006", "--sweep", "controller.admittance.M_d=1.5,7",
                              "--out", str(tmp_path / "m"), "--quiet"])
    assert res.exit_code == 0, res.output
    rep = runner.invoke(app, ["report", str(tmp_path / "m"), "--out", str(tmp_path / "r")])
    assert rep.exit_code == 0, rep.output
    md = (tmp_path / "r" / "report.md").read_text()
    lines = md.splitlines()
    first_table = next(i for i, ln in enumerate(lines) if ln.startswith("|"))
    map_at = next(i for i, ln in enumerate(lines) if ln.startswith("![") and "stability map" in ln)
    assert map_at < first_table
    assert lines[2] == "## Result: contact_stability (2 points)"
    head = lines[first_table]
    assert "outcomes" in head and "contact_verdict" in head and "run_dir" not in head
    assert "## Paper vs physics" not in md
    assert md.count("stability map, simulated verdicts") == 2  # the figure once (its alt text and caption)
    assert "Sweep contact_stability: 2 points varying controller.admittance.M_d" in md
    assert "No trial failed beyond a stability map's expected unstable points" in md
