"""What the CLI prints for a finished command: a one-row summary as ``name  value`` lines, and the
``--json`` document (one on stdout, NaN as null). Typer at the edge only."""

from __future__ import annotations

from pathlib import Path

import typer

__all__ = ["echo_summary", "json_out"]


def echo_summary(summary) -> None:
    """A one-row summary frame as ``name  value`` lines: counts as integers, the rest to four
    significant digits (sdlrun.core.numbers, as simulate's console)."""
    from sdlrun.core.numbers import fmt

    width = max(len(str(c)) for c in summary.columns)
    for c in summary.columns:
        v = summary[c].iloc[0]
        text = str(int(v)) if summary[c].dtype.kind in "iu" else fmt(float(v), 4) \
            if summary[c].dtype.kind == "f" else str(v)
        typer.echo(f"{c:<{width}}  {text}")


def json_out(payload: dict) -> None:
    """``--json``: one JSON document on stdout (NaN as null), as simulate's."""
    import json
    import math

    def clean(v):
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {str(k): clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        if hasattr(v, "item"):  # numpy scalars
            return clean(v.item())
        return str(v) if isinstance(v, Path) else v

    typer.echo(json.dumps(clean(payload), indent=2))
