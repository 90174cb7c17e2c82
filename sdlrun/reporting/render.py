"""Write ``report.md``, a self-contained ``report.html`` (figures embedded) and ``summary.csv``.

The report is written once, as Markdown; the HTML is that Markdown rendered by markdown-it-py
(CommonMark with tables), with each figure embedded as a data URI.
"""

from __future__ import annotations

import base64
from pathlib import Path

import pandas as pd
from markdown_it import MarkdownIt

from sdlrun.core.numbers import fmt_like
from sdlrun.metrics import METRIC
from sdlrun.reporting.contact import contact_lines, stability_lines, stability_map_figure
from sdlrun.reporting.effort import effort_figure, effort_lines
from sdlrun.reporting.engines import engine_covered, engine_of, engine_sections
from sdlrun.reporting.figures import interaction_figure, path3d_figure, sweep_figure, vision_figure
from sdlrun.reporting.grouping import (
    group_runs,
    recording_label,
    sensing_families,
    sensing_label,
    source_label,
    table1_splits,
)
from sdlrun.reporting.identification import identification_lines
from sdlrun.reporting.latex import report_tex
from sdlrun.reporting.markdown import md_table, side_by_side
from sdlrun.reporting.outcomes import failure_table, outcome_counts
from sdlrun.reporting.pairs import pair_figures, pairs_lines
from sdlrun.reporting.physics import paper_vs_physics
from sdlrun.reporting.planners import planner_lines
from sdlrun.reporting.sections import links_lines, settings_lines, sweep_lines, sweep_table
from sdlrun.reporting.tables import Row, fmt, table1, table2
from sdlrun.rundir.directory import prepare_output_dir, write_atomic, write_csv_atomic
from sdlrun.rundir.readers import SimRun, VisionRun
from sdlrun.rundir.safe_files import read_regular
from sdlrun.tasks.registry import task_spec

__all__ = ["INCOMPLETE_MARKER", "SUMMARY_COLUMNS", "write_report"]

#: present in a report directory only while ``write_report`` writes it
INCOMPLETE_MARKER = ".sdlrun-report-incomplete"

SUMMARY_COLUMNS = ("table", "group", "name", "label", "unit", "mean", "std", "n", "p95", "closed_form",
                   "paper_simulation", "paper_experiment", "source", "note")
_HEAD = ("Metric", "Unit", "sdlrun", "p95", "closed form", "paper (sim)", "paper (exp)", "source / note")
#: failed or occluded frames whose overlays the report shows (all are in the run's overlays/)
REPORT_PROBLEM_OVERLAYS = 4
_STYLE = ("body{font-family:sans-serif;max-width:min(1600px,94vw);margin:1.5em auto;}table{border-collapse:collapse;"
          "font-size:0.9em}td,th{border:1px solid #ccc;padding:3px 6px;text-align:left}"
          "img{max-width:100%}em{color:#444}")


def _cells(r: Row) -> list[str]:
    note = "; ".join(x for x in (r.source, r.model_note) if x)
    p95 = fmt_like(r.p95, r.mean, r.std) if r.n and r.n > 1 else fmt(r.p95)
    return [r.label, r.unit, r.ours, p95, fmt(r.model), fmt(r.paper_simulation), fmt(r.paper_experiment), note]


def _runs_lines(sims: list[SimRun], visions: list[VisionRun], pair_runs=()) -> list[str]:
    lines = [f"`{r.path}`: {r.exp.name}, evaluate-vision --pairs, {len(r.pairs)} pairs, {r.exp.vision.pairs.detector}, "
             f"git {str(r.manifest.get('git_commit'))[:10]}" for r in pair_runs]
    for r in [*sims, *visions]:
        m = r.manifest
        src = "" if isinstance(r, VisionRun) else recording_label(m)
        kind = (f"evaluate-vision ({r.source})" if isinstance(r, VisionRun) else f"import ({src})" if src
                else f"simulate (task: {r.exp.task})")
        n = len(r.frames) if isinstance(r, VisionRun) else len(r.metrics)
        made = _made_by(r, src)
        made = f", {made}" if made else ""
        lines.append(f"`{r.path}`: {r.exp.name}, {kind}, {n} {'frames' if isinstance(r, VisionRun) else 'trials'}, "
                     f"seed {r.exp.seed}{made}, {_run_sensing(r)}, git {str(m.get('git_commit'))[:10]}")
    return lines


def _run_sensing(r) -> str:
    """The sensing the run's numbers came from: recorded RGB-D, the rendered depth profile, or the
    configured F/T and depth profiles of a simulate run."""
    if isinstance(r, VisionRun):
        return "recorded RGB-D" if r.recorded_dir else f"depth {r.exp.camera.depth.profile}"
    return "a real sensor (recorded)" if recording_label(r.manifest) else sensing_label(r.exp)


def _warnings(sims: list[SimRun]) -> list[str]:
    return [f"{r.exp.name}: {w}" for r in sims for w in (r.manifest.get("warnings") or [])]


def _figures(sims: list[SimRun], visions: list[VisionRun], sweeps, ref: dict) -> list[tuple[str, str, dict | Path]]:
    """(PNG file name, caption, {format: bytes} or an existing PNG path)."""
    figs: list[tuple[str, str, bytes | Path]] = []
    for i, sw in enumerate(sweeps):
        png = sweep_figure(sw)
        if png:
            figs.append((f"sweep{i}_metrics.png", f"{sw.exp.name}: metrics vs {', '.join(sw.parameters)}", png))
        png = stability_map_figure(sw)
        if png:
            figs.append((f"sweep{i}_stability.png", f"{sw.exp.name}: stability map, simulated verdicts over the "
                         "analytic boundary", png))
    for i, r in enumerate(sims):
        for tag, fn, cap in (("interaction", interaction_figure, "force and displacement, mean ± std over trials"),
                             ("path3d", path3d_figure, "3-D TCP paths")):
            png = fn(r)
            if png:
                figs.append((f"run{i}_{tag}.png", f"{r.exp.name}, {source_label(r)}: {cap}", png))
        png = effort_figure(r, ref)
        if png:
            figs.append((f"run{i}_effort.png", f"{r.exp.name}, {source_label(r)}: effort reduction vs the "
                         "baseline's damping, with the paper's figures", png))
    for i, v in enumerate(visions):
        png = vision_figure(v)
        if png:
            figs.append((f"vision{i}_error.png", f"{v.exp.name}, {source_label(v)}: pose error vs viewpoint", png))
        overlays = v.overlays()
        bad = v.problem_frames()
        chosen = overlays[:2] + [p for p in overlays[2:] if int(p.stem.split("_")[-1]) in bad][:REPORT_PROBLEM_OVERLAYS]
        for k, p in enumerate(chosen):
            why = " (failed or occluded)" if int(p.stem.split("_")[-1]) in bad else ""
            figs.append((f"vision{i}_overlay{k}.png", f"{v.exp.name}: detection overlay {p.name}{why}", p))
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
    """Simulate runs pooled only when their configs agree on everything that decides a trial
    (:func:`~sdlrun.reporting.grouping.group_runs`): (label, runs) per group."""
    return [(g.label, g.runs) for g in group_runs(sims)]


def _sensing_table(t2s: list[tuple[str, list[Row]]], sims: list[SimRun]) -> list[str]:
    """Table II side by side for groups whose configs differ in their sensing only, or nothing."""
    md = []
    for family, head, body in side_by_side(t2s, sensing_families(group_runs(sims)), lambda g: g.label if g.sensing
                                            in g.label else f"{g.label} ({g.sensing})"):
        name = family[0].runs[0].exp.name
        if any(g.sensing.startswith("recorded") for g in family):
            md += [f"## Table II, simulation beside the robot: {name}", "",
                   "Simulated trials beside recordings of a real arm (sdlrun import; docs/ros2.md), scored by the same "
                   "code with the same gains and metric settings. A recording's pushes are the person's own: compare "
                   "where the pushes agree (the Settings and the figures show them).", "", md_table(head, body), ""]
            continue
        md += [f"## Table II by sensing: {name}", "",
               "The same configuration with only the sensing swapped (the F/T sensor and the depth camera; "
               "docs/sensors.md): what sensing alone changes.", "", md_table(head, body), ""]
    return md


def _made_by(r, recorded: str) -> str:
    """What produced a run's numbers: its engine (simulate), its renderer (evaluate-vision), '' for
    recorded data."""
    if isinstance(r, VisionRun):
        return str(r.manifest.get("renderer") or "")
    return "" if recorded else engine_of(r)


def _points(sweeps) -> set[int]:
    return {id(p) for sw in sweeps for p in sw.points}


def _unexpected(failures: pd.DataFrame, sweeps) -> pd.DataFrame:
    """The failures without a stability map's unstable points (the map expects them; failures.csv
    keeps every one)."""
    if failures.empty:
        return failures
    maps = [f"{sw.exp.name}." for sw in sweeps if task_spec(sw.exp.task).maps_stability]
    expected = failures["experiment"].astype(str).str.startswith(tuple(maps)) & (failures["outcome"] == "unstable") \
        if maps else pd.Series(False, index=failures.index)
    return failures[~expected]


def _sweep_result(sweeps, sweep_figs) -> list[str]:
    """Each sweep's result first: its figures (the stability map, the metrics against the
    parameters) and one compact table of its points (parameters, outcomes, headline metrics and
    verdicts: sweep.csv without its paths)."""
    md: list[str] = []
    for i, sw in enumerate(sweeps):
        mine = [f for f in sweep_figs if f[0].startswith(f"sweep{i}_")]
        table = sw.table.drop(columns=[c for c in ("run_dir",) if c in sw.table.columns])
        head = [str(c) for c in table.columns]
        body = [[fmt(v) if isinstance(v, float) else str(v) for v in row] for row in table.itertuples(index=False)]
        md += [f"## Result: {sw.exp.name} ({len(sw.points)} points)", "",
               *[f"![{c}](figures/{name})\n\n*{c}*\n" for name, c, _ in mine],
               md_table(head, body), ""]
    return md


def _outcomes(sims: list[SimRun], failures: pd.DataFrame, sweeps=()) -> list[str]:
    """Outcome counts per experiment (a sweep's points pooled in one row), then the most frequent
    failure reasons (report/outcomes.py)."""
    counts = outcome_counts(sims)
    pooled = [pd.concat([p.metrics[METRIC.outcome.name].astype(str) for p in sw.points]).value_counts()
              .rename(f"{sw.exp.name} (sweep, {len(sw.points)} points)") for sw in sweeps if sw.points]
    if pooled:
        extra = pd.DataFrame(pooled).fillna(0).astype(int)
        extra["total"] = extra.sum(axis=1)
        counts = pd.concat([counts, extra]).fillna(0).astype(int)
        counts = counts[[c for c in counts.columns if c != "total"] + ["total"]]
    if counts.empty:
        return []
    cols = list(counts.columns)
    md = ["## Outcomes and failures", "", md_table(["Experiment", *cols],
                                                    [[name, *[str(v) for v in row]] for name, row in
                                                     zip(counts.index, counts.values.tolist(), strict=True)]), ""]
    if failures.empty:
        maps = any(task_spec(sw.exp.task).maps_stability for sw in sweeps)
        return md + ["No trial failed beyond a stability map's expected unstable points (failures.csv lists every one)."
                     if maps else "No trial failed.", ""]
    body = [[f.experiment, f.outcome, str(f.trials), f"{f.share_pct:.1f} %", f"`{f.pattern}`",
             f"trial {f.example_trial} of `{f.example_run}`"] for f in failures.itertuples()]
    return md + ["Most frequent failure reasons (numbers replaced by #; all of them in failures.csv):", "",
                 md_table(["Experiment", "Outcome", "Trials", "Share", "Reason", "Example"], body), ""]


def _has_vision(sims: list[SimRun], visions: list[VisionRun]) -> bool:
    return bool(visions) or any(task_spec(r.exp.task).grasps for r in sims)


def report_markdown(sims, visions, ref, sweeps, figs, t1s: list[tuple[str, list[Row]]],
                    t2s: list[tuple[str, list[Row]]],
                    *, failures: pd.DataFrame | None = None, out: Path | None = None,
                    pair_sections: list[str] | None = None, pair_runs=()) -> str:
    sweep_note = (f"Sweeps: {len(sweeps)} ({', '.join(f'{s.exp.name}: {len(s.points)} points' for s in sweeps)})"
                  if sweeps else "Sweeps: no sweep runs among the inputs (metric-vs-parameter plots need sweep runs).")
    md = ["# sdlrun report", ""]
    sweep_figs = [f for f in figs if f[0].startswith("sweep")]
    md += _sweep_result(sweeps, sweep_figs)  # a sweep's report leads with its figure and its points
    figs = [f for f in figs if f not in sweep_figs]
    points = _points(sweeps)
    own = [r for r in sims if id(r) not in points]  # the runs outside sweeps (a sweep has its own tables)
    md += ["## Runs", "", *[f"- {x}" for x in _runs_lines(own, visions, pair_runs)],
           *[f"- `{sw.path}`: {sw.exp.name}, a sweep of {len(sw.points)} points over {', '.join(sw.parameters)}, "
             f"{sum(len(p.metrics) for p in sw.points)} trials (each point's run under `points/`)"
             for sw in sweeps], ""]
    warnings = _warnings(sims)
    if warnings:
        md += ["## Warnings", "", *[f"- {w}" for w in warnings], ""]
    md += settings_lines([r for r in sims if id(r) not in points] + [sw.points[0] for sw in sweeps if sw.points],
                         visions)
    md += [f"Sweep {sw.exp.name}: {len(sw.points)} points varying {', '.join(sw.parameters)} (sweep.csv); its row "
           "above is its first point's settings." for sw in sweeps if sw.points] + ([""] if sweeps else [])
    failures = failure_table(sims) if failures is None else failures
    md += _outcomes(own, _unexpected(failures, sweeps).head(8), sweeps)
    covered_t1, covered_t2 = engine_covered(t1s, t2s, [r for r in sims if id(r) not in points])
    if _has_vision(sims, visions):
        for label, t1 in t1s:  # one per sensing when the grasp runs differ in it (grouping.table1_splits)
            if label in covered_t1:
                continue  # side by side in "Table I by engine"
            title = "## Table I: vision and grasping" + ("" if label == "all" else f" ({label})")
            md += [title, "", md_table(_HEAD, [_cells(r) for r in t1]), ""]
        if covered_t1:
            md += ["Table I is given per engine, side by side, in \"Table I by engine\" below.", ""]
    elif pair_sections:
        md += ["Table I (vision and grasping) is left out: image-pair runs estimate homographies, not cover poses "
               "(their section follows).", ""]
    else:
        md += ["Table I (vision and grasping) is left out: no run here detects anything (no grasp or evaluate-vision "
               "run).", ""]
    md += list(pair_sections or [])
    md += [f"## Table II: compliant interaction ({name})\n\n{md_table(_HEAD, [_cells(r) for r in t2])}\n"
           for name, t2 in t2s if name not in covered_t2]
    if covered_t2:
        md += ["Table II of the runs made in more than one engine is given side by side in \"Table II by engine\" "
               "below.", ""]
    if not sims:
        md += ["Table II (compliant interaction) is left out: no simulate run among the inputs.", ""]
    elif t2s:
        md += ["Closed form: the ideal target model (eq10, x_d fixed) with the run's gains, driven by the force each "
               "trial logged as applied and scored by the same estimator (mean over trials). The paper's figures are "
               "for the paper's conditions (below), which may differ from a run's pushes. Definitions: "
               "docs/metrics.md.", ""]
    md += identification_lines(_groups([r for r in own if task_spec(r.exp.task).interaction_metrics]))
    md += effort_lines(own, ref)
    md += _sensing_table(t2s, own)
    md += engine_sections(t1s, t2s, own)
    md += planner_lines(own)
    md += contact_lines([r for r in own if task_spec(r.exp.task).maps_stability])
    for sw in sweeps:
        md += sweep_lines(sw, ref)
        md += stability_lines(sw)
    if any(task_spec(r.exp.task).interaction_metrics for r in sims):  # the paper's figures are of holds and grasps
        md += ["## Paper vs physics", "", "Each paper figure against the ideal model with the paper's gains under the "
               "condition the paper reported it for (data/paper_reference.yaml).", ""]
        md += [n + "\n" for n in paper_vs_physics(ref)]
    if figs:
        md += ["## Figures", "", "Each figure is also in `figures/` as SVG and PDF (for papers).", ""]
        md += [f"![{c}](figures/{name})\n\n*{c}*\n" for name, c, _ in figs]
    md += [sweep_note, ""]
    if out is not None:
        md += links_lines(own, visions, out, sweeps)
    return "\n".join(md)


def report_html(md: str, figs) -> str:
    """The Markdown rendered (markdown-it-py), each ``figures/<name>`` link replaced by its data URI."""
    for name, _, data in figs:
        payload = data["png"]
        md = md.replace(f"](figures/{name})", f"](data:image/png;base64,{base64.b64encode(payload).decode('ascii')})")
    body = MarkdownIt("commonmark", {"html": False}).enable("table").render(md)
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>sdlrun report</title><style>{_STYLE}</style>"
            f"</head><body>\n{body}</body></html>\n")


def write_report(sims: list[SimRun], visions: list[VisionRun], out: Path, ref: dict,
                 sweeps: list | None = None, pair_runs: list | None = None) -> list[Path]:
    """Compute the tables and figures and read every overlay first (an unreadable input fails before
    ``out`` exists), then create ``out`` and write every file (each atomically); return their paths.
    While the files are written ``out`` holds INCOMPLETE_MARKER, so a killed report is recognisable."""
    sweeps, pair_runs = list(sweeps or []), list(pair_runs or [])
    figs = [(n, c, {"png": read_regular(d)} if isinstance(d, Path) else d)
            for n, c, d in _figures(sims, visions, sweeps, ref) + pair_figures(pair_runs)]
    t1s = [(label, table1(s, v, ref)) for label, s, v in table1_splits(sims, visions)]
    points = _points(sweeps)  # a sweep gets one table across its points
    interacting = [r for r in sims if id(r) not in points and task_spec(r.exp.task).interaction_metrics]
    t2s = [(name, table2(group, ref)) for name, group in _groups(interacting)]
    failures = failure_table(sims, top=10**9)
    md = report_markdown(sims, visions, ref, sweeps, figs, t1s, t2s, failures=failures, out=out,
                         pair_sections=pairs_lines(pair_runs),
                         pair_runs=pair_runs)
    tex = report_tex(t1s, t2s, [sweep_table(sw, ref) for sw in sweeps], _has_vision(sims, visions))
    html = report_html(md, figs)
    rows = [(label, r) for label, t1 in t1s for r in t1] + [(name, r) for name, t2 in t2s for r in t2]
    summary = summary_frame(rows)
    prepare_output_dir(out)
    marker = write_atomic(out / INCOMPLETE_MARKER, "sdlrun report is writing this directory\n")
    written = []
    for name, _, data in figs:
        for ext, payload in data.items():
            written.append(write_atomic(out / "figures" / Path(name).with_suffix(f".{ext}"), payload))
    written.append(write_atomic(out / "report.md", md))
    written.append(write_atomic(out / "report.tex", tex))
    written.append(write_atomic(out / "report.html", html))
    written.append(write_csv_atomic(out / "summary.csv", summary))
    written.append(write_csv_atomic(out / "failures.csv", failures))
    marker.unlink()
    return written
