"""The failure taxonomy of a report: outcome counts per experiment and a short histogram of the
reasons trials failed, so a user sees *what* fails before reading any mean.

A reason's *pattern* is the reason with its numbers replaced by ``#`` (``measured force # N > # N
at t = # s (transit)``), so trials that failed the same way count together; a multi-look reason
(``look 1: …; look 2: …``) keeps its looks in order. Each pattern row names one example trial.
"""

from __future__ import annotations

import re

import pandas as pd

from sdlrun.choices import Outcome
from sdlrun.metrics import METRIC

__all__ = ["FAILURE_COLUMNS", "experiment_labels", "failure_table", "outcome_counts", "reason_pattern"]

FAILURE_COLUMNS = ("experiment", METRIC.outcome.name, "pattern", "trials", "share_pct", "example_run", "example_trial",
                   "example_reason")
_NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def reason_pattern(reason: str) -> str:
    """The reason with every number replaced by ``#``."""
    return _NUMBER.sub("#", str(reason)).strip()


def experiment_labels(sims) -> list[str]:
    """Each run's experiment as the outcome tables name it: its name, with its engine when runs of
    that name ran in more than one engine (``bench_hard (mujoco)``), so engines are never pooled."""
    engines: dict[str, set[str]] = {}
    for r in sims:
        engines.setdefault(r.exp.name, set()).add(str(r.exp.sim.engine))
    return [f"{r.exp.name} ({r.exp.sim.engine})" if len(engines[r.exp.name]) > 1 else r.exp.name for r in sims]


def outcome_counts(sims) -> pd.DataFrame:
    """experiment × outcome trial counts (rows: experiments in order; columns: outcomes seen, total)."""
    rows = []
    for r, name in zip(sims, experiment_labels(sims), strict=True):
        for o in r.metrics[METRIC.outcome.name].astype(str):
            rows.append((name, o))
    if not rows:
        return pd.DataFrame()
    df = pd.DataFrame(rows, columns=["experiment", METRIC.outcome.name])
    t = df.groupby(["experiment", METRIC.outcome.name], sort=False).size().unstack(fill_value=0)
    t["total"] = t.sum(axis=1)
    return t


def failure_table(sims, top: int = 8) -> pd.DataFrame:
    """The ``top`` most frequent (experiment, outcome, pattern) of failed trials, most frequent first
    (ties: experiment, outcome, pattern in order), with each one's share of its experiment's trials."""
    rows, totals = [], {}
    for r, name in zip(sims, experiment_labels(sims), strict=True):
        m = r.metrics
        totals[name] = totals.get(name, 0) + len(m)
        for t, o, why in zip(m[METRIC.trial.name], m[METRIC.outcome.name].astype(str), m.get(METRIC.reason.name,
                             pd.Series([""] * len(m))),
                             strict=True):
            if not Outcome(o).completed:
                rows.append((name, o, reason_pattern(why), str(r.path), int(t), str(why)))
    if not rows:
        return pd.DataFrame(columns=list(FAILURE_COLUMNS))
    df = pd.DataFrame(rows, columns=["experiment", METRIC.outcome.name, "pattern", "example_run", "example_trial",
                                     "example_reason"])
    g = df.groupby(["experiment", METRIC.outcome.name, "pattern"], sort=True)
    out = g.first().reset_index()
    out["trials"] = g.size().values
    out["share_pct"] = [100.0 * n / totals[e] for e, n in zip(out.experiment, out.trials, strict=True)]
    out = out.sort_values(["trials", "experiment", METRIC.outcome.name, "pattern"], ascending=[False, True, True, True],
                          kind="stable").head(top)
    return out[list(FAILURE_COLUMNS)].reset_index(drop=True)
