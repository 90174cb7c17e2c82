"""Config-file building blocks: the base model (frozen, no unknown keys, finite floats), typed
numbers and vectors, registry choices (engine, renderer), axis strings, located errors, and the
walker over the schema's section types.
"""

from __future__ import annotations

import math
import types
import typing
from typing import Annotated

from pydantic import AfterValidator, BaseModel, ConfigDict, Field
from pydantic_core import PydanticCustomError

import sdlrun.sim.engines as engines

Vec3 = tuple[float, float, float]
PosFloat = Annotated[float, Field(gt=0)]
NonNegFloat = Annotated[float, Field(ge=0)]
#: A diagonal gain: one scalar for every axis, or one value per axis (x, y, z).
Gain = float | tuple[float, float, float]
#: A value, or a [low, high] range drawn uniformly per trial (seeded)
PosRange = PosFloat | tuple[PosFloat, PosFloat]
NonNegRange = NonNegFloat | tuple[NonNegFloat, NonNegFloat]
#: the direction of a push drawn per trial: uniform azimuth in the base's horizontal plane
RANDOM_HORIZONTAL = "random_horizontal"
#: One non-negative value for every axis, or one per axis (x, y, z)
NonNeg3 = NonNegFloat | tuple[NonNegFloat, NonNegFloat, NonNegFloat]
Pos3 = PosFloat | tuple[PosFloat, PosFloat, PosFloat]
NonNeg6 = NonNegFloat | tuple[NonNegFloat, NonNegFloat, NonNegFloat, NonNegFloat, NonNegFloat, NonNegFloat]

def _choice(names) -> typing.Callable[[str], str]:
    """A validator: the value must be one of ``names()`` (the registry's, read at validation time)."""

    def check(v: str) -> str:
        allowed = names()
        if v not in allowed:
            listed = ", ".join(repr(n) for n in allowed[:-1]) + (" or " if len(allowed) > 1 else "") + repr(allowed[-1])
            raise PydanticCustomError("enum", "Input should be {expected}", {"expected": listed})
        return v

    return check


#: sim.engine and camera.renderer: a name the engine registry knows (sdlrun.sim.engines)
EngineName = Annotated[str, AfterValidator(_choice(engines.engine_names)),
                       Field(json_schema_extra={"enum": engines.engine_names()})]
RendererName = Annotated[str, AfterValidator(_choice(engines.renderer_names)),
                         Field(json_schema_extra={"enum": engines.renderer_names()})]

_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def unit_direction(v: str | Vec3) -> Vec3:
    """An axis string ('x', '-y', '+z') or a non-zero 3-vector, as a unit vector (base frame)."""
    if isinstance(v, str):
        s = v.strip().lower()
        sign, axis = (s[0], s[1:]) if s[:1] in ("+", "-") else ("+", s)
        if axis not in _AXES:  # one sign at most: "+-y" is refused, never read as "+y"
            raise ValueError(f"axis string must be one of x, y, z with an optional sign, got {v!r}")
        return tuple((-1.0 if sign == "-" else 1.0) * c for c in _AXES[axis])
    if not all(math.isfinite(c) for c in v):
        raise ValueError("direction must be finite")
    n = math.hypot(*v)  # no overflow: [1e300, 1e300, 0] has norm 1.41e300, not inf
    if not n > 1e-12 or not math.isfinite(n):
        raise ValueError("direction must be non-zero")
    if abs(n - 1.0) < 1e-12:  # idempotent: re-validating a resolved config leaves it bit-identical
        return tuple(float(c) for c in v)
    return tuple(c / n for c in v)


def section_model(annotation) -> type[BaseModel] | None:
    """The config section (a BaseModel) inside a field's annotation — through Annotated, Optional,
    unions, list and tuple — or None for a plain value. The one walker over the schema's types
    (the loader locates errors with it, docgen documents the sections)."""
    origin = typing.get_origin(annotation)
    if origin is Annotated:
        return section_model(typing.get_args(annotation)[0])
    if origin in (list, tuple, typing.Union, types.UnionType):
        for arg in typing.get_args(annotation):
            m = section_model(arg)
            if m is not None:
                return m
        return None
    return annotation if isinstance(annotation, type) and issubclass(annotation, BaseModel) else None


class LocatedError(ValueError):
    """A cross-field problem that belongs to a specific field ``path`` (relative to the model)."""

    def __init__(self, path: tuple[str | int, ...], message: str):
        self.path = tuple(path)
        super().__init__(message)


def _schema_numbers(**bound):
    """A ``json_schema_extra`` that puts ``bound`` (e.g. exclusiveMinimum=0) on every number in a
    field's JSON Schema: for bounds a validator enforces with its own message (eq14), so editors
    see them too."""
    def apply(schema: dict) -> None:
        if schema.get("type") == "number":
            schema.update(bound)
        for v in schema.values():
            for s in (v if isinstance(v, list) else [v]):
                if isinstance(s, dict):
                    apply(s)
    return apply


def _schema_strings(pattern: str):
    """A ``json_schema_extra`` that gives the string branch of a field's JSON Schema a pattern."""
    def apply(schema: dict) -> None:
        for s in schema.get("anyOf", [schema]):
            if s.get("type") == "string":
                s["pattern"] = pattern
    return apply


#: axis strings as unit_direction reads them
AXIS_PATTERN = r"^\s*[+-]?[xyzXYZ]\s*$"


class _Model(BaseModel):
    # allow_inf_nan=False: every float is finite (NaN, ±inf, "nan" refused), as no consumer takes one
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False,
                              field_title_generator=lambda name, info: name)


def _from_profile(data, table: dict, enum):
    """Before validation: every field the mapping leaves out takes the chosen profile's value."""
    if not isinstance(data, dict):
        return data
    try:
        profile = enum(data.get("profile", next(iter(table))))
    except ValueError:
        return data  # the profile field reports it
    return {**table[profile], **{k: v for k, v in data.items() if v is not None}}


