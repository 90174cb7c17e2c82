"""Write ``report.md``, a self-contained ``report.html`` (figures embedded) and ``summary.csv``."""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

import pandas as pd

from sdlrun.report.figures import interaction_figure, path3d_figure, sweep_figure, vision_figure
from sdlrun.report.physics import paper_vs_physics
from sdlrun.report.runs import SimRun, VisionRun
from sdlrun.report.tables import Row, fmt, table1, table2
from sdlrun.results import write_atomic, write_csv_atomic

__all__ = ["SUMMARY_COLUMNS", "write_report"]

SUMMARY_COLUMNS = ("table", "group", "name", "label", "unit", "mean", "std", "n", "p95", "closed_form",
                   "paper_simulation", "paper_experiment", "source", "note")
_HEAD = ("Metric", "Unit", "sdlrun", "p95", "closed form", "paper (sim)", "paper (exp)", "source / note")


def _cells(r: Row) -> list[str]:
    note = "; ".join(x for x in (r.source, r.model_note) if x)
    return [r.label, r.unit, r.ours, fmt(r.p95), fmt(r.model), fmt(r.paper_simulation), fmt(r.paper_experiment), note]


def _md_table(rows: list[Row]) -> str:
    out = ["| " + " | ".join(_HEAD) + " |", "|" + "---|" * len(_HEAD)]
    out += ["| " + " | ".join(c.replace("|", "/") for c in _cells(r)) + " |" for r in rows]
    return "\n".join(out)


def _html_table(rows: list[Row]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in _HEAD)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in _cells(r)) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _runs_lines(sims: list[SimRun], visions: list[VisionRun]) -> list[str]:
    lines = []
    for r in [*sims, *visions]:
        m = json.loads((r.path / "manifest.json").read_text())
        kind = "evaluate-vision" if isinstance(r, VisionRun) else f"simulate (task: {r.exp.task})"
        n = len(r.frames) if isinstance(r, VisionRun) else len(r.metrics)
        lines.append(f"`{r.path}`: {r.exp.name}, {kind}, {n} {'frames' if isinstance(r, VisionRun) else 'trials'}, "
                     f"seed {r.exp.seed}, git {str(m.get('git_commit'))[:10]}")
    return lines


def _figures(sims: list[SimRun], visions: list[VisionRun], sweeps) -> list[tuple[str, str, bytes | Path]]:
    """(file name, caption, PNG bytes or an existing PNG path)."""
    figs: list[tuple[str, str, bytes | Path]] = []
    for i, sw in enumerate(sweeps):
        png = sweep_figure(sw)
        if png:
            figs.append((f"sweep{i}_metrics.png", f"{sw.exp.name}: metrics vs {', '.join(sw.parameters)}", png))
    for i, r in enumerate(sims):
        for tag, fn, cap in (("interaction", interaction_figure, "force and displacement, mean ± std over trials"),
                             ("path3d", path3d_figure, "3-D TCP paths")):
            png = fn(r)
            if png:
                figs.append((f"run{i}_{tag}.png", f"{r.exp.name}: {cap}", png))
    for i, v in enumerate(visions):
        png = vision_figure(v)
        if png:
            figs.append((f"vision{i}_error.png", f"{v.exp.name}: pose error vs viewpoint", png))
        for k, p in enumerate(v.overlays()[:2]):
            figs.append((f"vision{i}_overlay{k}.png", f"{v.exp.name}: detection overlay {p.name}", p))
    return figs


def summary_frame(rows: list[tuple[str, Row]]) -> pd.DataFrame:
    """One row per (group, metric); group "all" for Table I, the experiment name for Table II."""
    return pd.DataFrame([{
        "table": r.table, "group": group, "name": r.key, "label": r.label, "unit": r.unit,
        "mean": r.mean, "std": r.std, "n": r.n,
        "p95": r.p95, "closed_form": r.model, "paper_simulation": r.paper_simulation,
        "paper_experiment": r.paper_experiment, "source": r.source,
        "note": r.ours if r.ours.startswith("n/a") else r.model_note,
    } for group, r in rows], columns=list(SUMMARY_COLUMNS))


def _groups(sims: list[SimRun]) -> list[tuple[str, list[SimRun]]]:
    """Simulate runs grouped by experiment name (Table II is per configuration, never pooled across)."""
    out: dict[str, list[SimRun]] = {}
    for r in sims:
        out.setdefault(r.exp.name, []).append(r)
    return list(out.items()) or [("(none)", [])]


def write_report(sims: list[SimRun], visions: list[VisionRun], out: Path, ref: dict,
                 sweeps: list | None = None) -> list[Path]:
    """Compute the tables and figures, then write every file (each atomically); return their paths."""
    t1 = table1(sims, visions, ref)
    t2s = [(name, table2(group, ref)) for name, group in _groups(sims)]
    notes = paper_vs_physics(sims, ref)
    sweeps = list(sweeps or [])
    figs = _figures(sims, visions, sweeps)
    runs = _runs_lines(sims, visions)
    sweep_note = (f"Sweeps: {len(sweeps)} ({', '.join(f'{s.exp.name}: {len(s.points)} points' for s in sweeps)})"
                  if sweeps else "Sweeps: no sweep runs among the inputs (metric-vs-parameter plots need sweep runs).")
    md = ["# sdlrun report", "", "## Runs", "", *[f"- {x}" for x in runs], "",
          "## Table I: vision and grasping", "", _md_table(t1), "",
          *[f"## Table II: compliant interaction ({name})\n\n{_md_table(t2)}\n" for name, t2 in t2s],
          "Closed form: the ideal target model (eq10, x_d fixed) for the configured gains and pulses. "
          "Definitions: docs/metrics.md.", "", "## Paper vs physics", ""]
    md += [*(n + "\n" for n in notes)] if notes else ["No run with a force pulse: nothing to compare.", ""]
    md += ["## Figures", ""] + [f"![{c}](figures/{name})\n\n*{c}*\n" for name, c, _ in figs] + [sweep_note, ""]
    written = []
    for name, _, data in figs:
        payload = data.read_bytes() if isinstance(data, Path) else data
        written.append(write_atomic(out / "figures" / name, payload))
    written.append(write_atomic(out / "report.md", "\n".join(md)))
    written.append(write_atomic(out / "report.html", _html(t1, t2s, notes, figs, runs, sweep_note)))
    rows = [("all", r) for r in t1] + [(name, r) for name, t2 in t2s for r in t2]
    written.append(write_csv_atomic(out / "summary.csv", summary_frame(rows)))
    return written


def _html(t1, t2s, notes, figs, runs, sweep_note) -> str:
    def para(text: str) -> str:
        items = [html.escape(x[2:]) for x in text.splitlines() if x.startswith("- ")]
        head = html.escape(text.splitlines()[0].replace("**", ""))
        return f"<p><b>{head}</b></p><ul>" + "".join(f"<li>{i}</li>" for i in items) + "</ul>"

    imgs = []
    for _, cap, data in figs:
        payload = data.read_bytes() if isinstance(data, Path) else data
        b64 = base64.b64encode(payload).decode("ascii")
        imgs.append(f'<figure><img src="data:image/png;base64,{b64}" alt="{html.escape(cap)}">'
                    f"<figcaption>{html.escape(cap)}</figcaption></figure>")
    style = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;}table{border-collapse:collapse;"
             "font-size:0.9em}td,th{border:1px solid #ccc;padding:3px 6px;text-align:left}"
             "img{max-width:100%}figcaption{font-style:italic}")
    physics = [para(n) for n in notes] or ["<p>No run with a force pulse.</p>"]
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>sdlrun report</title><style>{style}"
             "</style></head><body><h1>sdlrun report</h1><h2>Runs</h2><ul>",
             *(f"<li>{html.escape(r)}</li>" for r in runs), "</ul><h2>Table I: vision and grasping</h2>",
             _html_table(t1),
             *(f"<h2>Table II: compliant interaction ({html.escape(n)})</h2>" + _html_table(t) for n, t in t2s),
             "<p>Closed form: the ideal target model (eq10, x_d fixed) for the configured gains and pulses.</p>",
             "<h2>Paper vs physics</h2>", *physics,
             "<h2>Figures</h2>", *imgs, f"<p>{html.escape(sweep_note)}</p></body></html>"]
    return "".join(parts) + "\n"
