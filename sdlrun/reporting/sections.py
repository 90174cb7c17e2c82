"""Report sections beside the tables: each run's settings, links to its files, and a sweep's
Table II with one column per point.

Each function returns Markdown lines (the report is written once, as Markdown; report.html renders it).
"""

from __future__ import annotations

import os
from pathlib import Path

from sdlrun.core.numbers import fmt_pm
from sdlrun.metrics import METRIC
from sdlrun.reporting.grouping import recording_label, sensing_label, source_label
from sdlrun.reporting.tables import table2
from sdlrun.rundir.trials import trial_dir
from sdlrun.tasks.registry import task_spec

__all__ = ["links_lines", "settings_lines", "sweep_lines", "sweep_table"]

#: runs with more trials than this link their trials/ folder instead of each trial
MAX_TRIAL_LINKS = 12


def _cell(text: str) -> str:
    return str(text).replace("|", "/").replace("\n", " ")


def _table(head: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(head) + " |", "|" + "---|" * len(head),
            *["| " + " | ".join(_cell(c) for c in r) + " |" for r in rows]]


def _gains(exp) -> str:
    a = exp.controller.admittance
    return f"M={a.M_d}, B={a.B_d}, K={a.K_d}"


def _direction(d) -> str:
    """An axis string (``-y``) for a unit axis vector, else the vector."""
    if isinstance(d, str):
        return d
    for i, axis in enumerate("xyz"):
        if abs(abs(d[i]) - 1.0) < 1e-12 and all(abs(d[k]) < 1e-12 for k in range(3) if k != i):
            return ("-" if d[i] < 0 else "+") + axis
    return "[" + ", ".join(f"{c + 0.0:g}" for c in d) + "]"


def _pulses(exp) -> str:
    out = []
    for p in exp.forces:
        d = _direction(p.direction)
        mag = p.magnitude_N if not isinstance(p.magnitude_N, tuple) else f"{p.magnitude_N[0]:g}–{p.magnitude_N[1]:g}"
        start = p.start_s if not isinstance(p.start_s, tuple) else f"{p.start_s[0]:g}–{p.start_s[1]:g}"
        out.append(f"{mag} N along {d} at {start} s for {p.duration_s:g} s ({p.shape}"
                   + (f", {p.phase}" if p.phase else "") + ")")
    return "; ".join(out) or "none"


def settings_lines(sims, visions) -> list[str]:
    """One row per run: task, trials, seed, gains, pushes, sensing, planner."""
    rows = []
    for r in [*sims, *visions]:
        e = r.exp
        notes = [n for n, on in (("straight line first", e.planner.straight_line_first),
                                 (f"σ_min ≥ {e.planner.singular_floor:g}", e.planner.singular_floor > 0)) if on]
        planner = str(e.planner.algorithm) + (f" ({', '.join(notes)})" if notes else "")
        if hasattr(r, "metrics"):
            c = e.contact
            task = str(e.task) if e.task != "contact" else \
                f"contact ({c.surface}, K_e {c.stiffness_N_m:g} N/m, D_e {c.damping_Ns_m:g} N s/m)"
            rec = recording_label(getattr(r, "manifest", {}))
            rows.append([e.name, source_label(r), task, str(len(r.metrics)), str(e.seed), _gains(e),
                         "as recorded" if rec else _pulses(e), "a real sensor" if rec else sensing_label(e),
                         planner if e.task == "grasp" else "—", f"{e.controller.on_release}" if e.task == "grasp"
                         else "—"])
        else:  # evaluate-vision: frames, the detector and the camera matter
            sensing = "recorded RGB-D" if r.recorded_dir else f"depth {e.camera.depth.profile}"
            rows.append([e.name, source_label(r), "evaluate-vision", f"{len(r.frames)} frames", str(e.seed), "—", "—",
                         f"{sensing}; {e.vision.detector}, {e.vision.pose_method}", "—", "—"])
    if not rows:
        return []
    head = ["Run", "Source", "Task", "Trials", "Seed", "Gains (eq10)", "Pushes", "Sensing", "Planner", "After a push"]
    return ["## Settings", "", *_table(head, rows), ""]


def _rel(path: Path, out: Path) -> str:
    return Path(os.path.relpath(Path(path).resolve(), Path(out).resolve())).as_posix()


def links_lines(sims, visions, out: Path, sweeps=()) -> list[str]:
    """Links (relative to the report) to each run's tables and its trials' folders; a sweep's to its
    own tables and its points' folder (each point's files are in its run directory)."""
    lines = ["## Files", ""]
    for sw in sweeps:
        files = [f for f in ("sweep.csv", "stability.csv", "config.resolved.yaml", "manifest.json")
                 if (sw.path / f).is_file()]
        parts = [f"[{f}]({_rel(sw.path / f, out)})" for f in files]
        parts.append(f"[points/ ({len(sw.points)})]({_rel(sw.path / 'points', out)}/)")
        lines.append(f"- `{sw.exp.name}` (sweep, [run directory]({_rel(sw.path, out)}/)): " + ", ".join(parts))
    for r in [*sims, *visions]:
        files = [f for f in ("metrics.csv", "summary.csv", "timing.csv", "failures.csv", "frames.csv", "effort.csv",
                             "planner.log", "config.resolved.yaml", "manifest.json") if (r.path / f).is_file()]
        parts = [f"[{f}]({_rel(r.path / f, out)})" for f in files]
        if hasattr(r, "metrics"):
            ids = [int(t) for t in r.metrics[METRIC.trial.name]]
            if len(ids) <= MAX_TRIAL_LINKS:
                parts += [f"[trial {t}]({_rel(trial_dir(r.path, t), out)}/)" for t in ids]
            else:
                parts.append(f"[trials/ ({len(ids)})]({_rel(r.path / 'trials', out)}/)")
        lines.append(f"- `{r.exp.name}` ([run directory]({_rel(r.path, out)}/)): " + ", ".join(parts))
    return lines + [""] if len(lines) > 2 else []


def sweep_table(sweep, ref: dict) -> tuple[str, list[str], list[tuple[str, str, list[str]]]]:
    """(name, one heading per point from its parameter values, [(label, unit, cell per point)]): the
    sweep's Table II, mean ± std over each point's trials (none for a task without the interaction
    metrics: a contact sweep's table is its stability map)."""
    if not task_spec(sweep.exp.task).interaction_metrics:
        return sweep.exp.name, [], []
    per_point = [table2([p], ref) for p in sweep.points]
    heads = [", ".join(f"{k.split('.')[-1]}={row[k]}" for k in sweep.parameters if k in row)
             for _, row in sweep.table.iterrows()]
    body = [(r0.label, r0.unit, [fmt_pm(rows[i].mean, rows[i].std) if rows[i].n else "n/a" for rows in per_point])
            for i, r0 in enumerate(per_point[0])] if per_point else []
    return sweep.exp.name, heads, body


def sweep_lines(sweep, ref: dict) -> list[str]:
    """The sweep's Table II: one row per metric, one column per point headed by its parameter values."""
    name, heads, body = sweep_table(sweep, ref)
    if not body:
        return []
    return [f"## Table II across the sweep ({name})", "",
            f"One column per point (mean ± std over its trials); {len(heads)} points of "
            f"{', '.join(sweep.parameters)}.", "",
            *_table(["Metric", "Unit", *heads], [[label, unit, *cells] for label, unit, cells in body]), ""]
