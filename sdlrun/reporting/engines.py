"""The report's engine comparisons: the same experiment in PyBullet and MuJoCo, Table I and Table II
side by side, each column headed by its engine and version, and a difference flagged where the two
engines' 95 % intervals do not overlap.

The interval of a figure: for the grasp success rate, the Wilson score interval of k successes in n
trials; for a mean over n ≥ 2 trials, mean ± 1.96 s/√n (s the sample standard deviation). A
simulation is deterministic per seed, so a flagged difference is one larger than the
trial-to-trial spread: an engine effect, however small its relative size (shown beside it).
Wall-clock figures (detection latency, FPS) are not compared: they measure the machine's load.
"""

from __future__ import annotations

import math

from sdlrun.core.stats import wilson_interval
from sdlrun.metrics import METRIC
from sdlrun.reporting.grouping import ENGINE_SPLIT, engine_families, group_runs
from sdlrun.reporting.markdown import md_table, side_by_side
from sdlrun.sim.engines import engine_names, entry

__all__ = ["engine_covered", "engine_of", "engine_sections", "interval_95"]

_Z95 = 1.959964
#: wall-clock figures: they vary with the machine's load, so engines are not compared on them
_WALL_CLOCK = frozenset({METRIC.detection_latency_ms.name, METRIC.fps.name})


def engine_of(run) -> str:
    """``mujoco 4.1.0``: a simulate run's engine and its version as the manifest recorded it."""
    engine = str(run.exp.sim.engine)
    return f"{engine} {(run.manifest.get('versions') or {}).get(engine) or '?'}"


def _engine_column(g) -> str:
    """``mujoco 4.1.0 (n=2)``: a group's engine and version and its trials."""
    return f"{engine_of(g.runs[0])} (n={sum(len(r.metrics) for r in g.runs)})"


def interval_95(row) -> tuple[float, float] | None:
    """The 95 % interval of a table row's figure (module docstring), None without one."""
    if not row.n or not math.isfinite(row.mean):
        return None
    if row.key == METRIC.grasp_success_pct.name:
        lo, hi = wilson_interval(round(row.mean * row.n / 100.0), row.n)
        return 100.0 * lo, 100.0 * hi
    if row.n < 2 or not math.isfinite(row.std):
        return None
    half = _Z95 * row.std / math.sqrt(row.n)
    return row.mean - half, row.mean + half


def _difference(a, b) -> str:
    """Whether row ``b`` differs from row ``a`` at 95 % (their intervals apart), with b's relative change."""
    if a.key in _WALL_CLOCK:
        return "n/a (wall clock)"
    ia, ib = interval_95(a), interval_95(b)
    if ia is None or ib is None:
        return "n/a"
    rel = f" ({100.0 * (b.mean - a.mean) / abs(a.mean):+.1f} %)" if a.mean else ""
    return ("**differs**" if ib[0] > ia[1] or ia[0] > ib[1] else "no") + rel


def _flagged(family, head, body, rows_of) -> tuple[list[str], list[list[str]]]:
    """Append the difference column (two engines: the second against the first)."""
    if len(family) != 2:
        return head, body
    first, second = (rows_of[g.label] for g in family)
    col = f"differs at 95 %? ({str(family[1].runs[0].exp.sim.engine)} vs {str(family[0].runs[0].exp.sim.engine)})"
    return head + [col], [line + [_difference(a, b)] for line, a, b in zip(body, first, second, strict=True)]


class _Split:
    """A Table I pool of one engine, as a group for :func:`side_by_side`."""

    def __init__(self, label: str, runs):
        self.label, self.runs = label, runs


def engine_covered(t1s, t2s, sims) -> tuple[set[str], set[str]]:
    """(Table I labels, Table II group labels) that :func:`engine_sections` shows side by side, so
    the report prints each of those tables once, there."""
    splits = [label for label, _ in t1s if label.startswith(ENGINE_SPLIT)]
    t1 = set(splits) if len(splits) > 1 else set()
    t2 = {g.label for family, _, _ in side_by_side(t2s, engine_families(group_runs(sims)), _engine_column)
          for g in family}
    return t1, t2


def engine_sections(t1s, t2s, sims) -> list[str]:
    """Table I by engine (when Table I was split by engine) and Table II by engine, for every
    experiment run in more than one engine."""
    md = []
    splits = [(label, rows) for label, rows in t1s if label.startswith(ENGINE_SPLIT)]
    if len(splits) > 1:
        engines = {label: [r for r in sims if str(r.exp.sim.engine) == label.removeprefix(ENGINE_SPLIT)]
                   for label, _ in splits}
        family = [_Split(label, engines[label]) for label, _ in splits if engines[label]]
        for fam, head, body in side_by_side(splits, [family], _engine_column):
            head, body = _flagged(fam, head, body, dict(splits))
            md += ["## Table I by engine", "",
                   "Grasp trials, and the evaluate-vision frames each engine's renderer drew ("
                   + "; ".join(f"{e}: {entry(e).renderer_label or 'none'}" for e in engine_names())
                   + "), per engine. Intervals: docs/engines.md.", "",
                   md_table(head, body), ""]
    rows_of = dict(t2s)
    for family, head, body in side_by_side(t2s, engine_families(group_runs(sims)), _engine_column):
        head, body = _flagged(family, head, body, rows_of)
        md += [f"## Table II by engine: {family[0].runs[0].exp.name}", "",
               "The same configuration run in each physics engine (docs/engines.md): the arm, its gains and the "
               "push are the same; the contact and joint models are each engine's own. A difference is flagged "
               "where the engines' 95 % intervals (mean ± 1.96 s/√n) do not overlap.", "",
               md_table(head, body), ""]
    return md
