"""The metric table of ``docs/metrics.md``, generated from the definitions (one row per metric)."""

from __future__ import annotations

from sdlrun.metrics.definitions import ALL, PATTERNS
from sdlrun.metrics.registry import Table

__all__ = ["BEGIN", "END", "metrics_markdown"]

BEGIN = ("<!-- BEGIN generated: metric registry (sdlrun/metrics/definitions.py; "
         "python -m sdlrun.experiment.docgen) -->")
END = "<!-- END generated: metric registry -->"
_TABLE_TITLE = {Table.I: "Table I", Table.II: "Table II", Table.OTHER: "—"}


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def metrics_markdown() -> str:
    """Markdown: name, unit, table, kind, better, level, computed by, definition, an empty value means."""
    lines = ["| metric | unit | table | kind | better | level | computed by | definition | empty means |",
             "|---|---|---|---|---|---|---|---|---|"]
    order = sorted(ALL, key=lambda m: (m.table is not Table.I, m.table is not Table.II))  # stable: I, II, rest
    for m in order:
        lines.append(f"| `{m.name}` | {m.unit or '—'} | {_TABLE_TITLE[m.table]} | {m.kind} | {m.better} | {m.level} "
                     f"| `{m.computed_by}` | {_cell(m.doc)} | {_cell(m.missing)} |")
    for p in PATTERNS:
        lines.append(f"| `{p.pattern}` | {p.unit} | — | {p.kind} | {p.better} | trial | `{p.computed_by}` "
                     f"| {_cell(p.doc)} | {_cell(p.missing)} |")
    return "\n".join(lines)
