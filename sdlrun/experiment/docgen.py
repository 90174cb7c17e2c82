"""Generate docs from their one definition: docs/config.md (the config reference) and
docs/experiment.schema.json from the schema, and the ``timeseries.csv`` column table of
docs/outputs.md from :data:`sdlrun.control.log.FIELDS`.

Run ``python -m sdlrun.experiment.docgen`` after changing either; a test fails while they differ.
"""

from __future__ import annotations

import json
import types
import typing
from enum import Enum
from pathlib import Path

from pydantic import BaseModel
from pydantic.fields import FieldInfo

from sdlrun.experiment.schema import Experiment
from sdlrun.experiment.sections.base import section_model

DOCS = Path(__file__).resolve().parents[2] / "docs"


_BOUND_TEXT = {"gt": ">", "ge": "≥", "lt": "<", "le": "≤"}


def _bounds(metadata) -> str:
    """' > 0', ' ≥ 1, ≤ 100000' from annotated-types constraints (Gt, Ge, Lt, Le) in ``metadata``."""
    parts = []
    for m in metadata:
        for inner in getattr(m, "metadata", None) or [m]:  # a FieldInfo carries its own list
            for key, sym in _BOUND_TEXT.items():
                v = getattr(inner, key, None)
                if v is not None and not isinstance(v, FieldInfo):
                    parts.append(f"{sym} {v:g}" if isinstance(v, float) else f"{sym} {v}")
    return (" " + ", ".join(parts)) if parts else ""


def type_text(tp) -> str:
    """A field's type as a user reads it: ``float > 0``, ``[float, float, float]``, ``'a' | 'b'``,
    ``list of ForcePulse``, ``float or [float, float, float]``, ``null``."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if tp is type(None):
        return "null"
    if origin is typing.Annotated:
        return type_text(args[0]) + _bounds(args[1:])
    if origin in (typing.Union, types.UnionType):
        return " or ".join(type_text(a) for a in args)
    if origin is tuple:
        items = [type_text(a) for a in args]
        if len(items) > 3 and len(set(items)) == 1:
            return f"[{items[0]}] × {len(items)}"
        return "[" + ", ".join(items) + "]"
    if origin is list:
        return f"list of {type_text(args[0])}"
    if origin is typing.Literal:
        return " \\| ".join(repr(a) for a in args)
    if isinstance(tp, type) and issubclass(tp, Enum):
        return " \\| ".join(repr(m.value) for m in tp)
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return tp.__name__
    if isinstance(tp, type):
        return tp.__name__
    return str(tp)


def default_text(value) -> str:
    """A default as YAML-ish text: numbers with %g, tuples as lists, sections as their JSON."""
    if isinstance(value, BaseModel):
        return json.dumps(value.model_dump(mode="json"))
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(default_text(v) for v in value) + "]"
    if isinstance(value, Enum):
        return repr(value.value)
    if isinstance(value, float):
        return f"{value:g}"
    if value is None:
        return "null"
    return repr(value)


def _anchor(title: str) -> str:
    """GitHub's anchor of a ``## `a.b[i].c` `` heading."""
    return "".join(ch for ch in title.lower() if ch.isalnum() or ch in "-_")


def _first_paragraph(doc: str | None) -> str:
    return " ".join((doc or "").strip().split("\n\n")[0].split())


def config_keys() -> list[str]:
    """Every leaf path of the config (``controller.admittance.B_d``; a list's items as ``forces.0.``),
    in schema order: what ``--set`` completion offers."""
    out: list[str] = []

    def walk(model: type[BaseModel], prefix: str) -> None:
        for name, f in model.model_fields.items():
            sub = section_model(f.annotation)
            many = isinstance(f.default, list) or typing.get_origin(f.annotation) is list
            path = f"{prefix}{name}{'.0' if many and sub is not None else ''}"
            if sub is None:
                out.append(path)
            else:
                walk(sub, path + ".")

    walk(Experiment, "")
    return out


def config_reference() -> str:
    lines = ["# Experiment config reference", "",
             "Generated from `sdlrun/experiment/schema.py` and `sdlrun/experiment/sections/` by "
             "`python -m sdlrun.experiment.docgen`; "
             "do not edit by hand.",
             "Units are in the field names (`_m`, `_s`, `_N`, `_deg`, `_rad`, `_hz`) and repeated in the meanings.",
             "Bounds are shown after the type (`float > 0`); unknown keys are refused.", ""]

    def section(model: type[BaseModel], prefix: str) -> None:
        rows, subs = [], []
        for name, f in model.model_fields.items():
            sub = section_model(f.annotation)
            value = f.default.value if isinstance(f.default, Enum) else f.default
            many = isinstance(f.default, list) or typing.get_origin(f.annotation) is list
            path = f"{prefix}{name}{'[i]' if many else ''}"
            if sub is not None:
                link = f"[{sub.__name__}](#{_anchor(path)})"
                typ = f"list of {link}" if many else (f"{link} or null" if "None" in str(f.annotation) else link)
                default = "required" if f.is_required() else (default_text(value) if many else "(section)")
                desc = f.description or _first_paragraph(sub.__doc__)
                subs.append((sub, path + "."))
            else:
                typ = type_text(f.annotation) + _bounds(f.metadata)
                default = "required" if f.is_required() else default_text(value)
                desc = f.description or ""
            desc = desc.replace("|", "\\|")
            rows.append(f"| `{name}` | {typ if sub is not None else f'`{typ}`'} | `{default}` | {desc} |")
        title = prefix[:-1] or "top level"
        lines.extend([f"## `{title}`", "", _first_paragraph(model.__doc__), "", "| key | type | default | meaning |",
                      "|---|---|---|---|", *rows, ""])
        for sub, pre in subs:
            section(sub, pre)

    section(Experiment, "")
    return "\n".join(lines)


def empty_meanings() -> list[str]:
    """Config keys without a meaning in the reference (a test keeps this empty)."""
    out = []

    def walk(model: type[BaseModel], prefix: str) -> None:
        for name, f in model.model_fields.items():
            sub = section_model(f.annotation)
            if not (f.description or (sub is not None and _first_paragraph(sub.__doc__))):
                out.append(prefix + name)
            if sub is not None:
                walk(sub, prefix + name + ".")

    walk(Experiment, "")
    return out


JSON_SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"


def schema_json() -> str:
    """The experiment's JSON Schema (pydantic's, draft 2020-12) with ``$schema`` and a title."""
    schema = {"$schema": JSON_SCHEMA_DIALECT, "title": "sdlrun experiment", **Experiment.model_json_schema()}
    schema["title"] = "sdlrun experiment"
    return json.dumps(schema, indent=2) + "\n"


TIMESERIES_BEGIN = ("<!-- BEGIN generated: timeseries columns (sdlrun.control.log.FIELDS; "
                    "python -m sdlrun.experiment.docgen) -->")
TIMESERIES_END = "<!-- END generated: timeseries columns -->"


def _replace_marked(current: str, begin: str, end: str, body: str, doc: str) -> str:
    """``current`` with the text between the markers ``begin`` and ``end`` replaced by ``body``."""
    head, sep, rest = current.partition(begin)
    _, sep2, tail = rest.partition(end)
    if not sep or not sep2:
        raise ValueError(f"{doc} lacks the markers {begin!r} ... {end!r}")
    return f"{head}{begin}\n{body}\n{end}{tail}"


def outputs_doc(current: str) -> str:
    """docs/outputs.md with its generated timeseries table replaced from the log's FIELDS."""
    from sdlrun.control.log import columns_markdown

    return _replace_marked(current, TIMESERIES_BEGIN, TIMESERIES_END, columns_markdown(), "docs/outputs.md")


def metrics_doc(current: str) -> str:
    """docs/metrics.md with its generated metric table replaced from the registry."""
    from sdlrun.metrics.docs import BEGIN, END, metrics_markdown

    return _replace_marked(current, BEGIN, END, metrics_markdown(), "docs/metrics.md")


def main() -> None:
    (DOCS / "config.md").write_text(config_reference())
    (DOCS / "experiment.schema.json").write_text(schema_json())
    outputs = DOCS / "outputs.md"
    outputs.write_text(outputs_doc(outputs.read_text()))
    metrics = DOCS / "metrics.md"
    metrics.write_text(metrics_doc(metrics.read_text()))


if __name__ == "__main__":
    main()
