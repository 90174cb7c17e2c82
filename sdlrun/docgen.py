"""Generate docs/config.md (the config reference) and docs/experiment.schema.json from the schema.

Run ``python -m sdlrun.docgen`` after changing :mod:`sdlrun.config`; a test fails while they differ.
"""

from __future__ import annotations

import json
import typing
from pathlib import Path

from pydantic import BaseModel

from sdlrun.config import Experiment

DOCS = Path(__file__).resolve().parent.parent / "docs"


def _type_name(tp) -> str:
    text = str(tp).replace("typing.", "").replace("Annotated[", "").replace("NoneType", "None")
    for noise in (", FieldInfo(annotation=NoneType, required=True, metadata=[Gt(gt=0)])]",
                  ", FieldInfo(annotation=NoneType, required=True, metadata=[Ge(ge=0)])]"):
        text = text.replace(noise, "")
    return text.replace("<class '", "").replace("'>", "")


def _nested(tp) -> type[BaseModel] | None:
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return tp
    for arg in typing.get_args(tp):
        m = _nested(arg)
        if m is not None:
            return m
    return None


def config_reference() -> str:
    lines = ["# Experiment config reference", "",
             "Generated from `sdlrun/config.py` by `python -m sdlrun.docgen`; do not edit by hand.",
             "Units are in the field names. Unknown keys are refused.", ""]

    def section(model: type[BaseModel], prefix: str) -> None:
        rows, subs = [], []
        for name, f in model.model_fields.items():
            sub = _nested(f.annotation)
            default = "required" if f.is_required() else (
                "(section)" if sub is not None and not isinstance(f.default, list) else repr(f.default))
            desc = (f.description or "").replace("|", "\\|")
            rows.append(f"| `{name}` | `{_type_name(f.annotation)}` | `{default}` | {desc} |")
            if sub is not None:
                subs.append((sub, f"{prefix}{name}{'[i]' if isinstance(f.default, list) else ''}."))
        title = prefix[:-1] or "top level"
        doc = (model.__doc__ or "").strip().split("\n\n")[0].replace("\n", " ")
        lines.extend([f"## `{title}`", "", doc, "", "| key | type | default | meaning |", "|---|---|---|---|",
                      *rows, ""])
        for sub, pre in subs:
            section(sub, pre)

    section(Experiment, "")
    return "\n".join(lines)


def schema_json() -> str:
    return json.dumps(Experiment.model_json_schema(), indent=2) + "\n"


def main() -> None:
    (DOCS / "config.md").write_text(config_reference())
    (DOCS / "experiment.schema.json").write_text(schema_json())


if __name__ == "__main__":
    main()
