"""The report's identification table: what a person feels (the apparent fit, push → motion) beside
the law the loop realises (the controller-side fit, measured force → motion), against the
configured gains, per group of runs (docs/metrics.md, "Identification")."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pandas as pd

from sdlrun.core.numbers import fmt, fmt_pm
from sdlrun.core.stats import describe
from sdlrun.metrics import METRIC, lookup
from sdlrun.metrics.reasons import reasons_text, undefined_reasons
from sdlrun.metrics.table import numeric
from sdlrun.reporting.markdown import md_table
from sdlrun.rundir.readers import SimRun

__all__ = ["identification_lines"]

_HEAD = ["Quantity", "Unit", "configured", "apparent (felt)", "controller-side", "note"]
_ROWS = (("M", METRIC.apparent_M_kg, METRIC.controller_M_kg, "M"),
         ("B", METRIC.apparent_B_Ns_m, METRIC.controller_B_Ns_m, "B"),
         ("K", METRIC.apparent_K_N_m, METRIC.controller_K_N_m, "K"))


def _configured(runs: list[SimRun], attr: str) -> str:
    values = sorted({tuple(float(v) for v in getattr(r.exp.controller.admittance.gains(), attr)) for r in runs})
    if len(values) != 1:
        return "varies"
    v = values[0]
    return fmt(v[0], 4) if len(set(v)) == 1 else "(" + ", ".join(fmt(x, 4) for x in v) + ") per axis"


def _cell(frames: list[pd.DataFrame], name: str) -> tuple[str, Counter]:
    vals = []
    for f in frames:
        s = numeric(name, f[name]) if name in f.columns else None
        vals += [] if s is None else [v for v in s.tolist() if np.isfinite(v)]
    why = undefined_reasons(frames, name)
    d = describe(vals)
    if not d["n"]:
        return "n/a", why
    return (fmt_pm(d["mean"], d["std"]) if d["n"] > 1 else fmt(d["mean"], 4)) + f" (n={d['n']})", why


def identification_lines(groups: list[tuple[str, list[SimRun]]]) -> list[str]:
    """One markdown table per group whose trials identified anything; [] when none did."""
    md: list[str] = []
    for name, runs in groups:
        frames = [r.metrics for r in runs]
        fitted = [numeric(c, f[c]) for f in frames for c in (METRIC.apparent_B_Ns_m.name, METRIC.controller_B_Ns_m.name)
                  if c in f.columns]
        if not any(s is not None and np.isfinite(s.to_numpy(float)).any() for s in fitted):
            continue  # no trial of the group was pushed: nothing was identified
        rows = []
        for label, app, ctrl, attr in _ROWS:
            a, why_a = _cell(frames, app.name)
            c, why_c = _cell(frames, ctrl.name)
            notes = [f"{side}: {reasons_text(why)}" for side, why in (("apparent", why_a), ("controller-side", why_c))
                     if why]
            rows.append([label, lookup(app.name).unit, _configured(runs, attr), a, c, "; ".join(notes)])
        lag, why_lag = _cell(frames, METRIC.apparent_lag_ms.name)
        rows.append(["lag τ", "ms", "—", lag, "—", reasons_text(why_lag)])
        md += [f"## Identification ({name})", "", md_table(_HEAD, rows), "",
               "Apparent: the applied force (the push; on a robot the tared wrist wrench) to the tool's motion, what a "
               "person feels; Table II's damping ratio is this fit's. Controller-side: the measured force the loop "
               "used, paired with its timing, to the motion: the law the loop realises. The lag τ solves the "
               "delayed-loop model M_app = M_c + B_c τ + K_c τ²/2. Each trial's standard errors are in metrics.csv "
               "(`*_se_*`); definitions: docs/metrics.md.", ""]
    return md
