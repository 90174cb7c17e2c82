"""Table I and Table II rows: sdlrun's figures beside the closed form and the paper's.

Every number here is computed from the run directories (metrics.csv, timing.csv, effort.csv,
frames.csv) and their resolved configs; the paper's figures come from data/paper_reference.yaml.
Definitions: docs/metrics.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from sdlrun.core.numbers import fmt, fmt_pm, fmt_share
from sdlrun.core.stats import describe, wilson_interval
from sdlrun.metrics import METRIC, lookup
from sdlrun.metrics.definitions import TABLE_I, TABLE_II
from sdlrun.metrics.reasons import at_noise_floor_count, reasons_text, undefined_reasons
from sdlrun.metrics.table import numeric
from sdlrun.reporting.closed_form import closed_form
from sdlrun.reporting.effort import effort_values
from sdlrun.rundir.readers import SimRun, VisionRun
from sdlrun.tasks.registry import task_spec
from sdlrun.tasks.scoring import frames_summary

__all__ = ["Row", "default_reference_path", "fmt", "load_reference", "table1", "table2"]

NAN = math.nan


def default_reference_path() -> Path:
    return Path(__file__).resolve().parents[2] / "data" / "paper_reference.yaml"


def load_reference(path: Path | None = None) -> dict:
    """The paper's figures: {'table1': {key: {label, unit, simulation, experiment}}, 'table2': {...}},
    read through the bounded YAML front door; a malformed file → ValueError naming what is wrong."""
    from sdlrun.yaml_input import YamlInputError, compose_and_load, read_text_file

    f = path or default_reference_path()
    try:
        _, ref = compose_and_load(read_text_file(Path(f)))
    except YamlInputError as e:
        raise ValueError(f"line {e.line}: {e.message}" if e.line else e.message) from None
    if not isinstance(ref, dict) or not all(isinstance(ref.get(t), dict) for t in ("table1", "table2")):
        raise ValueError("expected a mapping with table1 and table2 sections")
    for t in ("table1", "table2"):
        for key, row in ref[t].items():
            if not isinstance(row, dict) or not {"label", "unit", "simulation", "experiment"} <= set(row):
                raise ValueError(f"{t}.{key}: needs label, unit, simulation and experiment")
            for col in ("simulation", "experiment"):
                try:
                    float(row[col])
                except (TypeError, ValueError):
                    raise ValueError(f"{t}.{key}.{col}: {str(row[col])[:40]!r} is not a number") from None
    return ref


@dataclass
class Row:
    """One metric of a table; ``ours`` is the formatted sdlrun figure or ``n/a: <reason>``."""

    table: str
    key: str
    label: str
    unit: str
    mean: float = NAN
    std: float = NAN
    n: int = 0
    p95: float = NAN
    ours: str = "n/a"
    model: float = NAN
    model_note: str = ""
    paper_simulation: float = NAN
    paper_experiment: float = NAN
    source: str = ""

    def fill(self, values, source: str, na_reason: str) -> Row:
        d = describe(values)
        self.mean, self.std, self.n, self.p95, self.source = d["mean"], d["std"], d["n"], d["p95"], source
        if self.n == 0:
            self.ours = f"n/a: {na_reason}"
        else:
            self.ours = f"{fmt_pm(self.mean, self.std)} (n={self.n})"
        return self


def _rows(ref: dict, table: str) -> dict[str, Row]:
    """One row per metric of the table, in the registry's order (:mod:`sdlrun.metrics.definitions`),
    with the paper's figures beside it where the reference has them."""
    metrics = TABLE_I if table == "table1" else TABLE_II
    rows = {}
    for m in metrics:
        paper = ref[table].get(m.name, {})
        rows[m.name] = Row(table, m.name, m.title, m.unit, paper_simulation=float(paper.get("simulation", NAN)),
                           paper_experiment=float(paper.get("experiment", NAN)))
    return rows


def _column(runs: list[SimRun], col: str) -> list[float]:
    vals: list[float] = []
    for r in runs:
        if col in r.metrics.columns:
            vals.extend(numeric(col, r.metrics[col]).tolist())
    return vals


def _model_value(models: list[dict], key: str) -> tuple[float, str]:
    vals = [m[key] for m in models if key in m and m[key] is not None and math.isfinite(m[key])]
    if not vals:
        return NAN, ""
    note = "" if max(vals) - min(vals) <= 1e-9 * max(1.0, abs(max(vals))) else f"mean over {len(vals)} configs"
    return float(np.mean(vals)), note


def table1(sims: list[SimRun], visions: list[VisionRun], ref: dict) -> list[Row]:
    rows = _rows(ref, "table1")
    grasp = [r for r in sims if task_spec(r.exp.task).grasps]
    s = rows[METRIC.grasp_success_pct.name]
    col = METRIC.grasp_success.name
    flags = [bool(v) for r in grasp if col in r.metrics.columns for v in r.metrics[col].fillna(False)]
    if flags:
        k, n = sum(flags), len(flags)
        lo, hi = wilson_interval(k, n)
        s.mean, s.n, s.source = 100.0 * k / n, n, "simulate (task: grasp) trials"
        s.ours = fmt_share(k, n, lo, hi)
    else:
        s.ours = f"n/a: {METRIC.grasp_success_pct.missing}"
    pos, rot = rows[METRIC.pose_error_cm.name], rows[METRIC.pose_error_deg.name]
    frames = pd.concat([v.frames for v in visions], ignore_index=True) if visions else None
    if frames is not None:
        _vision_rows(rows, frames)
    else:
        pos.fill(_column(grasp, pos.key), "simulate (grasp) detections", "no detections among the runs")
        rot.fill(_column(grasp, METRIC.rot_error_deg.name), "simulate (grasp) detections",
                 "no detections among the runs")
        key = METRIC.detection_latency_ms.name
        lat = [v for r in grasp if r.timing is not None and key in r.timing.columns for v in r.timing[key].dropna()]
        _latency_rows(rows, lat, "simulate (grasp) detections, timing.csv")
        for m in (METRIC.precision_pct, METRIC.recall_pct):
            rows[m.name].ours = "n/a: needs an evaluate-vision run (negative frames)"
    return list(rows.values())


def _vision_rows(rows: dict[str, Row], frames: pd.DataFrame) -> None:
    """Table I's vision rows from pooled frames.csv tables, through the one definition
    (:func:`~sdlrun.core.detection_metrics.detection_summary`, as evaluate-vision's summary.csv)."""
    s = frames_summary(frames)
    src = "evaluate-vision: every detected positive frame"
    for row, key in ((rows[METRIC.pose_error_cm.name], "pos_error_cm"), (rows[METRIC.pose_error_deg.name],
                                                                         METRIC.rot_error_deg.name)):
        row.mean, row.std, row.p95, row.n, row.source = (s[f"{key}_mean"], s[f"{key}_std"], s[f"{key}_p95"],
                                                         s["pose_errors_n"], src)
        none = (f"n/a: no true pose for the {s['detected_without_truth']} detected frame(s)"
                if s["detected_without_truth"] else "n/a: no detected positive frame")
        row.ours = f"{fmt_pm(row.mean, row.std)} (n={row.n})" if row.n > 1 else \
            (f"{fmt(row.mean)} (n=1)" if row.n else none)
    _latency_rows(rows, pd.to_numeric(frames.latency_ms, errors="coerce").dropna().tolist(), "evaluate-vision frames")
    for m, num, den in ((METRIC.precision_pct, "correct", "detected"), (METRIC.recall_pct, "correct", "positives")):
        key, r = m.name, rows[m.name]
        if s[den]:
            r.mean, r.n, r.source = 100.0 * s[key.removesuffix("_pct")], s[den], "evaluate-vision frames"
            r.ours = f"{r.mean:.1f} ({s[num]}/{s[den]})"
        elif s["without_truth"]:
            r.ours = (f"n/a: no judged frame ({s['without_truth']} positive frame(s) without a true pose, "
                      f"{s['detected_without_truth']} detected)")
        else:
            r.ours = "n/a: no " + ("detections" if den == "detected" else "positive frames")


def _latency_rows(rows: dict[str, Row], lat: list[float], src: str) -> None:
    r_lat = rows[METRIC.detection_latency_ms.name].fill(lat, src + " (wall clock, varies)", "no detections timed")
    if r_lat.n:
        r_lat.ours = f"median {fmt(float(np.median(lat)))}, p95 {fmt(r_lat.p95)} (n={r_lat.n})"
        r_fps = rows[METRIC.fps.name]
        r_fps.mean, r_fps.n, r_fps.source = 1000.0 / float(np.median(lat)), r_lat.n, "1000 / median latency"
        r_fps.ours = f"{fmt(r_fps.mean)} (detection only)"
    else:
        rows[METRIC.fps.name].ours = f"n/a: {METRIC.fps.missing}"


def table2(sims: list[SimRun], ref: dict) -> list[Row]:
    rows = _rows(ref, "table2")
    models = [closed_form(r) for r in sims]
    pulsed = [r for r, m in zip(sims, models, strict=True) if m]
    if not sims:
        reason = "no simulate run given"
    elif not pulsed:
        reason = "no force pulse in these runs"
    else:
        counts = pd.concat([r.metrics[METRIC.outcome.name] for r in pulsed]).value_counts().sort_index()
        reason = "no trial logged an interaction (outcomes: " + ", ".join(f"{k} ×{v}" for k, v in counts.items()) + ")"
    interacted = int(np.isfinite(_column(pulsed, METRIC.max_deviation_cm.name)).sum()) if pulsed else 0
    for key, row in rows.items():
        metric = lookup(key)
        if metric.level == "run":  # the effort study (effort.csv), the only run-level Table II figure
            vals, note = effort_values(sims)
            row.fill(vals, "effort.csv (run level: admittance vs effort.baseline, the same reach)", metric.missing)
            row.model_note = note
            continue
        row.fill(_column(pulsed, key), "metrics.csv (per trial)", reason)
        row.model, row.model_note = _model_value(models, key)
        missing = interacted - row.n
        frames = [r.metrics for r in pulsed]
        reasons = undefined_reasons(frames, key)
        floor = sum(at_noise_floor_count(f, key) for f in frames)
        if missing > 0 and reasons:  # the trials say why: "3 of 20 not defined: unstable trial"
            why = reasons_text(reasons)
            row.ours = (f"{fmt_pm(row.mean, row.std)} (n={row.n} of {interacted}; {missing} not defined: {why})"
                        if row.n else f"not defined ({why})")
            row.model_note = "; ".join(filter(None, [row.model_note, f"{missing} of {interacted} trials not "
                                                     f"defined: {why}"]))
        elif row.n and missing > 0:
            short = metric.censored or "without a value"
            why = metric.missing.rsplit(", or ", 1)[-1].removeprefix("no pulse, or ").removesuffix(" (censored)") \
                if metric.censored else "the metric was undefined"
            row.ours = f"{fmt_pm(row.mean, row.std)} (n={row.n} of {interacted}; {missing} {short})"
            row.model_note = "; ".join(filter(None, [row.model_note, f"{missing} of {interacted} trials: {why}"]))
        if floor:
            row.ours += f" [{floor} of {row.n} at its noise floor]"
            row.model_note = "; ".join(filter(None, [row.model_note, f"{floor} of {row.n} trials within 2× the noise "
                                                     "floor measured at rest: mostly noise, not the response"]))
    return list(rows.values())
