"""Load an experiment YAML file with ``--set`` overrides into a validated :class:`Experiment`.

Every problem is reported as one line ``FILE:LINE:COL: a.b.c: message`` (overridden values name
``--set a.b.c`` instead of a line), all problems at once, in a single :class:`ConfigError`.
"""

from __future__ import annotations

import copy
import difflib
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from sdlrun.errors import InputProblems, shown
from sdlrun.experiment.schema import Experiment
from sdlrun.experiment.sections.base import LocatedError, section_model
from sdlrun.yaml_input import YamlInputError, compose_and_load, load_value, read_text_file

__all__ = ["ConfigError", "experiment_from", "load_experiment", "parse_overrides", "validate_data"]

Path_t = tuple[str | int, ...]
EXTENSION_PREFIX = "x-"
MAX_KEY_CHARS = 200  # a --set / --sweep key (the longest real path is under 60)
MAX_LISTING = 240  # characters of allowed keys named in one problem line


class ConfigError(InputProblems):
    """Bad configuration. ``problems`` holds one formatted line per problem."""


def _marks(node: yaml.Node, path: Path_t, out: dict[Path_t, tuple[int, int]], dups: list[tuple[Path_t, yaml.Mark]]):
    """Record the (line, col) of every key (mappings) and item (sequences) under ``node``."""
    if isinstance(node, yaml.MappingNode):
        seen: set[str] = set()
        for knode, vnode in node.value:
            key = knode.value if isinstance(knode, yaml.ScalarNode) else f"<{knode.tag.rsplit(':', 1)[-1]} key>"
            sub = path + (key,)
            if key in seen:
                dups.append((sub, knode.start_mark))
            seen.add(key)
            out[sub] = (knode.start_mark.line + 1, knode.start_mark.column + 1)
            _marks(vnode, sub, out, dups)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            sub = path + (i,)
            out[sub] = (item.start_mark.line + 1, item.start_mark.column + 1)
            _marks(item, sub, out, dups)


def _read_yaml(path: Path) -> tuple[Any, dict[Path_t, tuple[int, int]]]:
    """The mapping in ``path`` and the (line, col) of each key, through the bounded front door
    (:mod:`sdlrun.yaml_input`)."""
    name = str(path)
    try:
        node, data = compose_and_load(read_text_file(path))
    except YamlInputError as e:
        where = f"{name}:{e.line}:{e.column}" if e.line else name
        raise ConfigError([f"{where}: {e.message}"]) from None
    if node is None or data is None:
        raise ConfigError([f"{name}: empty file, expected a mapping of experiment sections (name, seed, ...)"])
    if not isinstance(data, dict):
        kind = "a list" if isinstance(data, list) else f"a {type(data).__name__}"
        raise ConfigError([f"{name}:1:1: top level must be a mapping of experiment sections, got {kind}"])
    # top-level keys starting with "x-" are a place for YAML anchors (as in docker compose), not read
    data = {k: v for k, v in data.items() if not (isinstance(k, str) and k.startswith(EXTENSION_PREFIX))}
    marks: dict[Path_t, tuple[int, int]] = {(): (1, 1)}
    dups: list[tuple[Path_t, yaml.Mark]] = []
    _marks(node, (), marks, dups)
    if dups:
        raise ConfigError(
            [f"{name}:{m.line + 1}:{m.column + 1}: {_dotted(p)}: duplicate key" for p, m in dups]
        )
    return data, marks


def _dotted(path: Path_t) -> str:
    return ".".join(str(p) for p in path) or "<top>"


#: how an override changes the config (Hydra's grammar): ``key=v`` sets, ``+key=v`` adds a key that
#: is not there or appends to a list (``+forces={...}``, or ``+forces.N.field=v`` with N the list's
#: length: a new item), ``~key`` deletes a key or a list item
SET, ADD, DELETE = "set", "add", "delete"


def parse_overrides(overrides: list[str]) -> list[tuple[str, Path_t, Any, str]]:
    """Parse ``a.b.c=value``, ``+a.b=value`` and ``~a.b`` strings; values are YAML scalars/flow values.
    Returns (operation, path, value, the key as typed: its ``+``/``~`` and path, for messages)."""
    parsed, problems = [], []
    for raw in overrides:
        op = ADD if raw.startswith("+") else DELETE if raw.startswith("~") else SET
        body = raw[1:] if op != SET else raw
        key, sep, value = body.partition("=")
        key = key.strip()
        if len(key) > MAX_KEY_CHARS:
            problems.append(f"--set {shown(key, 60)}: longer than a config path (at most {MAX_KEY_CHARS} "
                            "characters)")
            continue
        if (op != DELETE and not sep) or (op == DELETE and sep) or not key or any(not p for p in key.split(".")):
            problems.append(f"--set {raw}: expected KEY.PATH=VALUE, +KEY.PATH=VALUE (add or append) or ~KEY.PATH "
                            "(delete), e.g. controller.admittance.B_d=40")
            continue
        try:
            val = load_value(value) if value.strip() else None
        except YamlInputError as e:
            problems.append(f"--set {key}: value {value.strip()[:100]!r} is not a valid YAML scalar ({e.message})")
            continue
        path = tuple(int(p) if p.isdigit() else p for p in key.split("."))
        parsed.append((op, path, val, ("+" if op == ADD else "~" if op == DELETE else "") + key))
    if problems:
        raise ConfigError(problems)
    return parsed


def _parent(data: dict, path: Path_t, raw: str, *, grow: bool) -> Any:
    """The container that holds ``path``'s last part, made on the way for a set or an add; with
    ``grow`` an index one past a list's end appends a new item (``+forces.1.magnitude_N=3``)."""
    cur: Any = data
    for i, part in enumerate(path[:-1]):
        nxt_key = path[i + 1]
        if isinstance(cur, dict):
            if isinstance(part, int):
                part = str(part)
            if part not in cur or cur[part] is None:
                cur[part] = [] if isinstance(nxt_key, int) else {}
            cur = cur[part]
        elif isinstance(cur, list) and isinstance(part, int):
            if grow and part == len(cur):
                cur.append([] if isinstance(nxt_key, int) else {})
            if part >= len(cur):
                hint = f" (+{_dotted(path[:i])}.{len(cur)}... appends one)" if not grow else ""
                raise ConfigError([f"--set {raw}: index {part} out of range ({_dotted(path[:i])} has {len(cur)} "
                                   f"items){hint}"])
            cur = cur[part]
        else:
            raise ConfigError([f"--set {raw}: {_dotted(path[:i]) or 'top level'} is not a mapping"])
    return cur


def _apply_override(data: dict, op: str, path: Path_t, value: Any, raw: str) -> None:
    cur = _parent(data, path, raw, grow=op == ADD)
    last = path[-1]
    where = _dotted(path[:-1]) or "top level"
    if op == DELETE:
        if isinstance(cur, dict) and str(last) in cur:
            del cur[str(last)]
        elif isinstance(cur, list) and isinstance(last, int) and last < len(cur):
            del cur[last]
        else:
            raise ConfigError([f"--set {raw}: {_dotted(path)} is not in the config (nothing to delete)"])
        return
    if op == ADD and isinstance(cur, dict) and isinstance(cur.get(str(last)), list):
        cur[str(last)].append(value)  # +forces={...}: append an item
        return
    if op == ADD and isinstance(cur, list) and isinstance(last, int) and last == len(cur):
        cur.append(value)
        return
    if op == ADD and isinstance(cur, dict) and cur.get(str(last)) is not None:
        raise ConfigError([f"--set {raw}: {_dotted(path)} is already set; {_dotted(path)}=VALUE changes it (+ adds a "
                           "key that is not there, or appends to a list)"])
    if isinstance(cur, dict):
        cur[str(last)] = value
    elif isinstance(cur, list) and isinstance(last, int) and last < len(cur):
        cur[last] = value
    else:
        what = "a list index out of range" if isinstance(cur, list) else "not a mapping"
        hint = f" (+{_dotted(path)}=... appends)" if isinstance(cur, list) and last == len(cur) else ""
        raise ConfigError([f"--set {raw}: {where} is {what}{hint}"])


def _model_at(path: Path_t) -> type[BaseModel] | None:
    model: type[BaseModel] | None = Experiment
    for part in path:
        if model is None:
            return None
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part)
        if field is None:
            return None
        model = section_model(field.annotation)
    return model


def _data_path(loc: tuple, data: Any) -> Path_t:
    """Trim pydantic's loc to the part that names real keys (drops union tags like 'float')."""
    out: list[str | int] = []
    cur = data
    for part in loc:
        in_map = isinstance(cur, dict) and part in cur
        in_seq = isinstance(cur, (list, tuple)) and isinstance(part, int) and part < len(cur)
        if in_map or in_seq:
            out.append(part)
            cur = cur[part]
        else:
            break
    return tuple(out)


def _get(data: Any, path: Path_t) -> Any:
    """The value at ``path``, or None where the file does not have it (a defaulted section)."""
    for part in path:
        try:
            data = data[part]
        except (KeyError, IndexError, TypeError):
            return None
    return data


#: keys that moved to another section (old path → new dotted path)
MOVED_KEYS: dict[Path_t, str] = {("controller", "force_noise_std_N"): "sensor.noise_std_N"}


def _message(err: dict, path: Path_t) -> str:
    if err["type"] == "extra_forbidden" and tuple(path) in MOVED_KEYS:
        return f"'{path[-1]}' moved to {MOVED_KEYS[tuple(path)]} (docs/sensors.md)"
    if err["type"] == "extra_forbidden":
        model = _model_at(path[:-1])
        allowed = sorted(model.model_fields) if model else []
        bad = str(path[-1])
        near = difflib.get_close_matches(bad, allowed, n=1, cutoff=0.6)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        listing = ", ".join(allowed)
        if len(listing) > MAX_LISTING:  # the nearest few, so a problem stays one readable line
            listing = (", ".join(difflib.get_close_matches(bad, allowed, n=6, cutoff=0.0))
                       + f", ... ({len(allowed)} keys; docs/config.md lists them)")
        return f"unknown key '{bad}'{hint} (allowed: {listing})"
    msg = err["msg"]
    for prefix in ("Value error, ", "Assertion failed, "):
        msg = msg.removeprefix(prefix)
    return msg


def validate_data(data: dict, source: str, marks: dict[Path_t, tuple[int, int]] | None = None,
                  overridden: set[Path_t] | None = None) -> Experiment:
    """Validate a mapping; raise ConfigError with one located line per problem."""
    marks = marks or {}
    overridden = overridden or set()
    try:
        return Experiment.model_validate(data)
    except ValidationError as e:
        lines: list[str] = []
        seen: dict[Path_t, list[str]] = {}
        for err in e.errors():
            path = _data_path(err["loc"], data)
            cause = (err.get("ctx") or {}).get("error")
            if isinstance(cause, LocatedError):
                path = tuple(err["loc"]) + cause.path
            target = _get(data, path)
            if err["type"] == "missing" and isinstance(target, dict):
                path = path + tuple(err["loc"][len(path):len(path) + 1])
            msg = _message(err, path)
            if err["type"] == "missing" and isinstance(target, list):
                msg = f"too few items (got {len(target)})"
            seen.setdefault(path, [])
            if isinstance(target, (list, dict)) and msg.startswith("Input should be a valid number"):
                continue
            if msg not in seen[path]:
                seen[path].append(msg)
        for path, msgs in seen.items():
            over = next((p for p in overridden if path[: len(p)] == p or p[: len(path)] == path and path), None)
            if over is not None and tuple(over) == tuple(path):
                lines.append(f"--set {_dotted(over)}: {' or '.join(msgs) or 'Input should be a valid number'}")
                continue
            if over is not None:
                where = f"--set {_dotted(over)}"
            else:
                probe = path
                while probe and probe not in marks:
                    probe = probe[:-1]
                line, col = marks.get(probe, (1, 1))
                where = f"{source}:{line}:{col}"
            lines.append(f"{where}: {_dotted(path)}: {' or '.join(msgs) or 'Input should be a valid number'}")
        raise ConfigError(lines) from None


#: keys an earlier sdlrun wrote that this one no longer reads, and what replaced them
RETIRED = {
    ("effort", "hand_speed_m_s"): "the hand makes a minimum-jerk reach now: effort.reach_duration_s",
    ("effort", "time_limit_s"): "a reach lasts effort.reach_duration_s + effort.hold_s",
    ("effort", "high_damping_factor"):
        "the high-damping baseline's damping is a number now: effort.high_damping_B_Ns_m",
}


def _retired(data: dict, source: str, marks: dict, *, drop: bool) -> None:
    """Refuse (or, with ``drop``, remove: a run directory an earlier sdlrun wrote) the retired keys."""
    problems = []
    for (section, key), why in RETIRED.items():
        sec = data.get(section)
        if isinstance(sec, dict) and key in sec:
            if drop:
                del sec[key]
                continue
            line, col = marks.get((section, key), (0, 0))
            where = f"{source}:{line}:{col}" if line else source
            problems.append(f"{where}: {section}.{key}: retired ({why})")
    if problems:
        raise ConfigError(problems)


def load_experiment(path: str | Path, overrides: list[str] | None = None, *, drop_retired: bool = False
                    ) -> Experiment:
    """Read YAML (safe loader), apply ``--set`` overrides, validate. Raises ConfigError. Retired keys
    (:data:`RETIRED`) are refused, or dropped with ``drop_retired`` (reading an earlier run's
    resolved config, whose figures they no longer decide)."""
    p = Path(path)
    data, marks = _read_yaml(p)
    _retired(data, str(p), marks, drop=drop_retired)
    return _with_overrides(data, str(p), marks, overrides)


def experiment_from(config: str | Path | Experiment | dict, overrides: list[str] | None = None) -> Experiment:
    """An experiment from a YAML path, an :class:`Experiment` or a plain mapping, with ``--set``-style
    overrides applied (``["controller.admittance.B_d=40"]``). Raises ConfigError."""
    if isinstance(config, (str, Path)):
        return load_experiment(config, overrides)
    if isinstance(config, Experiment):
        if not overrides:
            return config
        data = config.model_dump(mode="json")
    elif isinstance(config, dict):
        data = copy.deepcopy(config)
    else:
        raise ConfigError([f"config: expected a YAML path, an Experiment or a mapping, got {type(config).__name__}"])
    return _with_overrides(data, "<experiment>", {}, overrides)


def _with_overrides(data, source: str, marks: dict, overrides: list[str] | None) -> Experiment:
    parsed = parse_overrides(list(overrides or []))
    overridden: set[Path_t] = set()
    for op, opath, value, raw in parsed:
        _apply_override(data, op, opath, value, raw)
        overridden.add(tuple(str(x) if not isinstance(x, int) else x for x in opath))
    return validate_data(data, source, marks, overridden)
