"""A report to publish from (issue 15): LaTeX tables, SVG/PDF figures, settings, links, sweep tables,
numbers to meaningful digits, HTML without raw Markdown, and a real browser render."""

from __future__ import annotations

import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from sdlrun.cli import app
from sdlrun.core.numbers import fmt_like, fmt_pm
from sdlrun.reporting.latex import escape
from tests.conftest import ROOT

HOLD = str(ROOT / "configs" / "smoke" / "hold_step.yaml")
FAST = ["--quiet", "--set", "effort.enabled=false", "--set", "output.plots=none"]


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    from typer.testing import CliRunner

    r = CliRunner()
    base = tmp_path_factory.mktemp("pub")
    for args in (["simulate", HOLD, "--trials", "2", "--out", str(base / "hold"), *FAST],
                 ["simulate", HOLD, "--trials", "1", "--out", str(base / "sweep"), *FAST,
                  "--sweep", "controller.admittance.B_d=20,80"],
                 ["report", str(base / "hold"), str(base / "sweep"), "--out", str(base / "rep")]):
        res = r.invoke(app, args)
        assert res.exit_code == 0, res.output
    return base


def test_numbers_have_the_digits_their_std_supports():
    assert fmt_pm(11.96843, 0.000647) == "11.96843 ± 0.00065"
    assert fmt_pm(36.1, 12.3) == "36 ± 12"
    assert fmt_pm(0.387, 0.0) == "0.387 ± 0"
    assert fmt_pm(5.0, float("nan")) == "5"
    # a p95 beside a mean ± std at the mean's decimal place (was "12" beside "11.9684")
    assert fmt_like(12.0, 11.96843, 0.0034) == "12.0000"
    assert fmt_like(48.0, 36.1, 12.3) == "48"
    assert fmt_like(0.4, 0.387, 0.0) == "0.4"


def test_the_console_uses_the_same_formatter_and_says_when_trials_repeat():
    import pandas as pd

    from sdlrun.rundir.summary import RunSummary

    m = pd.DataFrame({"trial": [0, 1, 2], "outcome": ["ok"] * 3, "max_deviation_cm": [11.9684, 11.9690, 11.9620],
                      "damping_ratio": [1.1, 1.1, 1.1]})
    text = RunSummary(Path("."), m).table()
    assert "max_deviation_cm  11.9665 ± 0.0039 cm  (n=3)" in text  # sample std 0.00387
    assert "note: the 3 trials gave identical figures" not in text
    same = RunSummary(Path("."), m.assign(max_deviation_cm=11.9684)).table()
    assert "note: the 3 trials gave identical figures" in same


def test_latex_escapes_specials_and_the_tables_are_tabulars(reports):
    assert escape("50 % of x_d & #1 {a} ~ ^ $\\") == (r"50 \% of x\_d \& \#1 \{a\} \textasciitilde{} "
                                                     r"\textasciicircum{} \$\textbackslash{}")
    tex = (reports / "rep" / "report.tex").read_text()
    assert tex.count(r"\begin{tabular}") == tex.count(r"\end{tabular}") >= 2
    # each shrinks to the text width when wider (Table II ran 56 pt past 17 cm), at its own width otherwise
    fit = r"\resizebox{\ifdim\width>\linewidth\linewidth\else\width\fi}{!}{%"
    assert tex.count(fit) == tex.count(r"\begin{tabular}")
    assert tex.count(r"\end{tabular}}") == tex.count(r"\end{tabular}")
    assert r"\toprule" in tex and r"\midrule" in tex and r"\bottomrule" in tex
    body = "\n".join(line for line in tex.splitlines() if not line.startswith("%"))
    assert not re.search(r"(?<!\\)[%_#&](?![^$]*\$)", body.replace(" & ", " ").replace(r"\\", "")), \
        "an unescaped special character"
    assert "Vision and grasping" not in tex  # hold only: no Table I
    assert "sweep" in tex and "B\\_d=20" in tex


def test_figures_come_as_png_svg_and_pdf(reports):
    figs = reports / "rep" / "figures"
    pngs = sorted(figs.glob("*.png"))
    assert pngs
    for p in pngs:
        svg, pdf = p.with_suffix(".svg"), p.with_suffix(".pdf")
        assert ET.parse(svg).getroot().tag.endswith("svg")
        assert pdf.read_bytes().startswith(b"%PDF")


def test_the_report_shows_settings_sweep_columns_and_links_and_no_table1_for_hold_only(reports):
    md = (reports / "rep" / "report.md").read_text()
    assert "## Settings" in md and "M=5.0, B=50.0, K=100.0" in md and "12.0 N along -y" in md
    assert "## Table II across the sweep (smoke_hold_step)" in md and "| Metric | Unit | B_d=20 | B_d=80 |" in md
    assert "## Table I:" not in md and "Table I (vision and grasping) is left out" in md
    links = re.findall(r"\]\(([^)]+)\)", md)
    files = [link for link in links if not link.startswith(("figures/", "data:"))]
    assert files and all((reports / "rep" / f).exists() for f in files), files


def test_the_html_has_no_raw_markdown(reports):
    html = (reports / "rep" / "report.html").read_text()
    text = re.sub(r"<[^>]+>", "", re.sub(r"<(code|pre)>.*?</\1>", "", html, flags=re.S))
    for raw in ("**", "|---", "](", "## ", "`"):
        assert raw not in text, raw
    assert "<table>" in html and "<h2>" in html


@pytest.mark.skipif(shutil.which("chromium") is None, reason="Chromium not installed (Debian package: chromium)")
def test_the_report_renders_in_a_browser(reports, tmp_path):
    shot = tmp_path / "report.png"
    subprocess.run(["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--window-size=1200,1600",
                    f"--screenshot={shot}", (reports / "rep" / "report.html").as_uri()],
                   check=True, capture_output=True, timeout=120)
    data = shot.read_bytes()
    assert data.startswith(b"\x89PNG") and len(data) > 20_000  # a page with content, not a blank one
