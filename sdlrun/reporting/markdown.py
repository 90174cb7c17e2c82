"""Markdown tables of the report, and tables put side by side (one column per compared group)."""

from __future__ import annotations

__all__ = ["md_table", "side_by_side"]


def _cell(text: str) -> str:
    return text.replace("|", "/").replace("\n", " ")


def md_table(head, rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(_cell(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def side_by_side(tables: list[tuple[str, list]], families, column) -> list[tuple[list, list[str], list]]:
    """(family, header, body) of one table side by side for each family (groups to compare) with at
    least two groups that have rows (``tables``: (group label, its rows), the rows of every group in
    the same order); ``column(group)`` heads a group's column. Every body row is [label, unit, each
    group's figure]."""
    rows_of = dict(tables)
    out = []
    for family in families:
        family = [g for g in family if g.label in rows_of]
        if len(family) < 2:
            continue
        per_group = [rows_of[g.label] for g in family]
        body = [[rows[0].label, rows[0].unit] + [r.ours for r in rows] for rows in zip(*per_group, strict=True)]
        out.append((family, ["Metric", "Unit"] + [column(g) for g in family], body))
    return out
