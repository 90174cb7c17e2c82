"""The end of a simulate run: ``summary.csv``, the console summary and its JSON form.

One definition of each figure, from ``metrics.csv`` only (so it is deterministic):

* *completion rate*: trials whose outcome completed the task (``success`` for a grasp, ``ok`` for a
  hold; :attr:`sdlrun.choices.Outcome.completed`) over all trials, with its Wilson 95 % interval;
* per numeric metric (its :class:`~sdlrun.metrics.registry.Kind`: floats, integers, booleans as
  0/1): mean, sample std (ddof = 1), n (finite values), p95, and its unit (its definition's);
* outcome counts.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from sdlrun.choices import Outcome
from sdlrun.core.numbers import fmt, fmt_pm, fmt_share
from sdlrun.core.stats import describe, wilson_interval
from sdlrun.metrics import METRIC, lookup
from sdlrun.metrics.definitions import CONSOLE, VERBOSE
from sdlrun.metrics.reasons import at_noise_floor_count, undefined_reasons
from sdlrun.metrics.table import numeric as _numeric

__all__ = ["CONSOLE_METRICS", "SUMMARY_FILE_COLUMNS", "RunSummary", "run_summary_frame"]

SUMMARY_FILE_COLUMNS = ("name", "unit", "mean", "std", "n", "p95", "count")
#: metrics the console summary shows, in order, when the run has them (all are in summary.csv)
CONSOLE_METRICS = tuple(m.name for m in CONSOLE)
#: the per-trial columns ``--verbose`` prints
TRIAL_COLUMNS = tuple(m.name for m in VERBOSE)


def run_summary_frame(metrics: pd.DataFrame) -> pd.DataFrame:
    """summary.csv: one row per outcome (``outcome_<name>``: ``count`` trials of ``n``), then one per
    numeric metric (unit, mean, std, n, p95)."""
    n = int(len(metrics))
    rows = [{"name": f"outcome_{k}", "unit": "trials", "n": n, "count": int(v)}
            for k, v in metrics[METRIC.outcome.name].value_counts().sort_index().items()]
    for col in metrics.columns:
        s = _numeric(col, metrics[col])
        if s is not None:
            rows.append({"name": col, "unit": lookup(col).unit, **describe(s.tolist())})
    return pd.DataFrame(rows, columns=list(SUMMARY_FILE_COLUMNS)).astype({"count": "Int64"})


@dataclass
class RunSummary:
    """A finished simulate run: its directory and ``metrics.csv`` as a DataFrame."""

    run_dir: Path
    metrics: pd.DataFrame

    @property
    def failed_runs(self) -> int:
        """Trials whose software failed (outcome ``error``); other outcomes are results."""
        return int((self.metrics[METRIC.outcome.name] == Outcome.ERROR).sum()) if len(self.metrics) else 0

    def outcomes(self) -> dict[str, int]:
        return {str(k): int(v) for k, v in self.metrics[METRIC.outcome.name].value_counts().sort_index().items()}

    def completion(self) -> dict:
        """{completed, trials, pct, wilson95_pct: [low, high]} (module docstring)."""
        k = int(sum(Outcome(o).completed for o in self.metrics[METRIC.outcome.name]))
        n = int(len(self.metrics))
        lo, hi = wilson_interval(k, n) if n else (math.nan, math.nan)
        return {"completed": k, "trials": n, "pct": 100.0 * k / n if n else math.nan,
                "wilson95_pct": [100.0 * lo, 100.0 * hi]}

    def metric_rows(self) -> list[dict]:
        out = []
        for m in CONSOLE:
            s = _numeric(m.name, self.metrics[m.name]) if m.name in self.metrics.columns else None
            if s is not None:
                out.append({"name": m.name, "unit": m.unit, **describe(s.tolist())})
        return out

    def _value(self, r: dict) -> str:
        """mean ± std over trials; a single trial's fitted value ± its standard error (SE)."""
        if r["n"] > 1:
            return fmt_pm(r["mean"], r["std"])
        se = lookup(r["name"]).se
        if se and se in self.metrics.columns:
            s = _numeric(se, self.metrics[se])
            vals = [] if s is None else [v for v in s.tolist() if math.isfinite(v)]
            if vals:
                return f"{fmt_pm(r['mean'], vals[0])} (SE)"
        return fmt(r["mean"])

    def _count(self, r: dict, trials: int) -> str:
        """n, why the other trials have no value (their reasons, else the definition's), and how many
        sit at the metric's noise floor."""
        count = f"n={r['n']}"
        if r["n"] < trials:
            reasons = undefined_reasons(self.metrics, r["name"])
            why = "; ".join(f"{k} ×{v}" for k, v in reasons.items()) or lookup(r["name"]).missing
            count += f" of {trials}; {trials - r['n']} empty: {why}"
        floor = at_noise_floor_count(self.metrics, r["name"])
        if floor:
            count += f"; {floor} at its noise floor (mostly noise)"
        return count

    def as_dict(self) -> dict:
        """The console summary as plain data (``--json``; NaN as null)."""
        def clean(v):
            return None if isinstance(v, float) and not math.isfinite(v) else v

        return {"run_dir": str(self.run_dir), "trials": int(len(self.metrics)), "outcomes": self.outcomes(),
                "completion": {k: ([clean(x) for x in v] if isinstance(v, list) else clean(v))
                               for k, v in self.completion().items()},
                "metrics": {r["name"]: {k: clean(v) for k, v in r.items() if k != "name"}
                            for r in self.metric_rows()}}

    def to_json(self) -> str:
        return json.dumps(self.as_dict(), indent=2)

    def table(self, verbose: bool = False) -> str:
        """The console summary: outcomes with the completion rate, then mean ± std (n) of the key
        metrics; with ``verbose`` the per-trial rows first."""
        lines = []
        if verbose:
            cols = [c for c in TRIAL_COLUMNS if c in self.metrics.columns]
            lines += [self.metrics[cols].to_string(index=False, float_format=fmt), ""]
        c = self.completion()
        lo, hi = c["wilson95_pct"]
        lines.append("outcomes: " + ", ".join(f"{k} {v}" for k, v in self.outcomes().items()) +
                     f"; completed {fmt_share(c['completed'], c['trials'], lo / 100.0, hi / 100.0)}")
        rows = [r for r in self.metric_rows() if r["n"]]
        empty = [r["name"] for r in self.metric_rows() if not r["n"]]
        if rows:
            w = max(len(r["name"]) for r in rows)
            for r in rows:  # the report's formatter: the std to two significant digits, the mean to its place
                unit = f" {r['unit']}" if r["unit"] else ""
                lines.append(f"  {r['name']:<{w}}  {self._value(r)}{unit}  ({self._count(r, c['trials'])})")
        if len(rows) and all(r["n"] > 1 and r["std"] == 0 for r in rows):
            lines.append(f"  note: the {c['trials']} trials gave identical figures: the config draws nothing per trial "
                         "(no randomised push, placement, light or noise), so they repeat one another and the "
                         "interval is not a spread of conditions")
        by_reason: dict[str, list[str]] = {}
        for name in empty:  # no trial has a value: one line per reason (the trials' own, else the definition's)
            why = "; ".join(f"{k} ×{v}" for k, v in undefined_reasons(self.metrics, name).items())
            by_reason.setdefault(why or lookup(name).missing, []).append(name)
        lines += [f"  no value: {', '.join(names)} — {why}" for why, names in by_reason.items()]
        return "\n".join(lines)
