"""Which runs a report pools, and which it compares: like with like.

Trials are pooled into one Table II only when their resolved configs agree on everything that
decides what a trial does (:func:`config_key`: the name, seed, trial count, output, sweep and effort
study left out), so runs of one experiment name with other gains are never averaged together. The
"by sensing" comparison puts side by side only groups whose configs agree on everything but the
sensing (``sensor`` and ``camera.depth``): what sensing alone changes.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path

from sdlrun.experiment.profiles import DEPTH_PROFILES, FT_PROFILES
from sdlrun.sim.engines import DEFAULT_RENDERER, entry
from sdlrun.tasks.registry import task_spec

__all__ = ["ENGINE_SPLIT", "Group", "config_key", "engine_families", "group_runs",
           "recording_label", "sensing_families", "sensing_label", "table1_splits"]

#: top-level config sections that never change what a trial does
_NOT_PHYSICS = ("name", "seed", "output", "sweep", "effort")
#: the sensing: what "by sensing" lets differ
_SENSING = (("sensor",), ("camera", "depth"))
#: differing settings named in a group's label, at most
_LABEL_DIFFS = 3
#: the label prefix of a Table I pool of one engine (``sim.engine mujoco``)
ENGINE_SPLIT = "sim.engine "


def _physics(exp, without_sensing: bool, without_engine: bool = False) -> dict:
    d = exp.model_dump(mode="json")
    for k in _NOT_PHYSICS:
        d.pop(k, None)
    d.get("trials", {}).pop("count", None)
    d.get("sim", {}).pop("gui", None)
    if without_engine:
        d.get("sim", {}).pop("engine", None)
    if without_sensing:
        for path in _SENSING:
            node = d
            for k in path[:-1]:
                node = node.get(k, {})
            node.pop(path[-1], None)
    return d


def config_key(exp, without_sensing: bool = False, without_engine: bool = False) -> str:
    """A fingerprint of what decides a trial's physics (module docstring); ``without_sensing`` also
    leaves out the F/T sensor and the depth camera, ``without_engine`` the physics engine."""
    text = json.dumps(_physics(exp, without_sensing, without_engine), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _overrides(section, profile: dict) -> str:
    """The fields of a sensing section that differ from its profile's figures, ``name value`` each."""
    def same(a, b) -> bool:
        a3 = a if isinstance(a, (tuple, list)) else (a,) * 3
        b3 = b if isinstance(b, (tuple, list)) else (b,) * 3
        return all(abs(float(x) - float(y)) <= 1e-12 * max(1.0, abs(float(y))) for x, y in zip(a3, b3, strict=False))

    diff = [f"{k} {getattr(section, k):g}" if not isinstance(getattr(section, k), tuple) else
            f"{k} {list(getattr(section, k))}" for k, v in profile.items() if not same(getattr(section, k), v)]
    return f" ({', '.join(diff)})" if diff else ""


def recording_label(manifest: dict) -> str:
    """``recorded: <file names>`` for a run ``sdlrun import`` wrote (its manifest's ``recording``), ''
    for a simulated one: a recording is never pooled with a simulation of the same config."""
    rec = manifest.get("recording") if isinstance(manifest, dict) else None
    if not isinstance(rec, dict):
        return ""
    files = rec.get("files") if isinstance(rec.get("files"), list) else []
    names = [Path(str(f.get("file", "?"))).name for f in files if isinstance(f, dict)]
    shown = ", ".join(names[:2]) + (f" +{len(names) - 2}" if len(names) > 2 else "")
    return f"recorded: {shown or '?'}"


def source_label(run) -> str:
    """Where a run's data came from: ``recorded: <files>`` (sdlrun import), else the simulator that
    made it — ``simulated (mujoco 3.2.0)`` for a simulate run, ``rendered (pybullet)`` for a rendered
    evaluate-vision run, ``recorded RGB-D`` for a recorded one."""
    manifest = getattr(run, "manifest", {}) or {}
    rec = recording_label(manifest)
    if rec:
        return rec
    if hasattr(run, "frames"):
        return "recorded RGB-D" if getattr(run, "recorded_dir", None) else f"rendered ({run.exp.camera.renderer})"
    engine = str(run.exp.sim.engine)
    version = (manifest.get("versions") or {}).get(engine) if isinstance(manifest.get("versions"), dict) else None
    return f"simulated ({engine} {version})" if version else f"simulated ({engine})"


def sensing_label(exp) -> str:
    """``F/T <profile>, depth <profile>``, each followed by the fields the config overrides."""
    ft = _overrides(exp.sensor, FT_PROFILES[exp.sensor.profile])
    depth = _overrides(exp.camera.depth, DEPTH_PROFILES[exp.camera.depth.profile])
    return f"F/T {exp.sensor.profile}{ft}, depth {exp.camera.depth.profile}{depth}"


def _flat(d, prefix: str = "") -> dict[str, object]:
    """{dotted path: leaf} of nested mappings and lists (``forces.0.magnitude_N``)."""
    items = d.items() if isinstance(d, dict) else enumerate(d) if isinstance(d, list) else None
    if items is None:
        return {prefix[:-1]: d}
    out: dict[str, object] = {}
    for k, v in items:
        out.update(_flat(v, f"{prefix}{k}."))
    return out


@dataclass
class Group:
    """Runs pooled into one Table II: their label, the runs, and the keys with and without sensing."""

    label: str
    runs: list = field(default_factory=list)
    key: str = ""
    family: str = ""
    sensing: str = ""


def group_runs(sims: list) -> list[Group]:
    """The simulate runs grouped by :func:`config_key`, in first-seen order. A group is labelled by
    its experiment name, with the settings that tell it from same-named groups when there are any
    (e.g. ``hold_step (controller.admittance.M_d=2)``)."""
    groups: dict[str, Group] = {}
    for r in sims:
        src = recording_label(getattr(r, "manifest", {}))
        k = config_key(r.exp) + (f":{src}" if src else "")
        if k not in groups:
            groups[k] = Group(f"{r.exp.name} ({src})" if src else r.exp.name, [], k,
                              config_key(r.exp, without_sensing=True), src or sensing_label(r.exp))
        groups[k].runs.append(r)
    by_name: dict[str, list[Group]] = {}
    for g in groups.values():
        by_name.setdefault(g.label, []).append(g)
    for name, same in by_name.items():
        if len(same) < 2:
            continue
        flats = [_flat(_physics(g.runs[0].exp, True)) for g in same]  # the sensing is named by its label
        paths = sorted(p for p in set().union(*flats) if len({json.dumps(f.get(p)) for f in flats}) > 1)
        by_sensing = len({g.sensing for g in same}) > 1
        for g, f in zip(same, flats, strict=True):
            parts = ([g.sensing] if by_sensing else []) + [f"{p}={f.get(p)}" for p in paths[:_LABEL_DIFFS]]
            g.label = f"{name} ({', '.join(parts)}{', …' if len(paths) > _LABEL_DIFFS else ''})"
    return list(groups.values())


def engine_families(groups: list[Group]) -> list[list[Group]]:
    """Sets of groups whose configs agree on everything but ``sim.engine``, with at least two
    engines: the same experiment in two simulators."""
    fam: dict[str, list[Group]] = {}
    for g in groups:
        if not getattr(g.runs[0], "manifest", {}).get("recording"):
            fam.setdefault(config_key(g.runs[0].exp, without_engine=True), []).append(g)
    return [gs for gs in fam.values() if len({str(g.runs[0].exp.sim.engine) for g in gs}) > 1]


def sensing_families(groups: list[Group]) -> list[list[Group]]:
    """Sets of groups whose configs agree on everything but the sensing, with at least two
    different sensings: the like-for-like comparisons of sensing alone."""
    fam: dict[str, list[Group]] = {}
    for g in groups:
        fam.setdefault(g.family, []).append(g)
    return [gs for gs in fam.values() if len({g.sensing for g in gs}) > 1]


def table1_splits(sims: list, visions: list) -> list[tuple[str, list, list]]:
    """Table I's pools: one per camera.renderer when the vision runs used two (the grasp runs with
    TinyRenderer's); else one (label "all", every grasp run, every vision run) when the grasp runs share
    one sensing; otherwise one per grasp sensing, with the vision runs whose depth camera it shares
    (label: the sensing). Simulate runs of other tasks ride along (Table I reads grasp runs only).
    Grasp runs in two engines: one pool per engine (label ``sim.engine <engine>``, ENGINE_SPLIT) with
    the vision runs of that engine's renderer (the engine registry's), before any other split."""
    renderers = list(dict.fromkeys(v.exp.camera.renderer for v in visions))
    engines = list(dict.fromkeys(str(r.exp.sim.engine) for r in sims if task_spec(r.exp.task).grasps))
    if len(engines) > 1:
        return [(f"{ENGINE_SPLIT}{e}", [r for r in sims if str(r.exp.sim.engine) == e],
                 [v for v in visions if v.exp.camera.renderer == entry(e).renderer]) for e in engines]
    if len(renderers) > 1:  # frames of two renderers are never pooled; grasp trials render with their engine's
        own = entry(engines[0]).renderer if engines else DEFAULT_RENDERER
        return [(f"camera.renderer {r}", sims if r == own else [], [v for v in visions
                                                                    if v.exp.camera.renderer == r])
                for r in renderers]
    grasp_sensings = list(dict.fromkeys(sensing_label(r.exp) for r in sims if task_spec(r.exp.task).grasps))
    if len(grasp_sensings) < 2:
        return [("all", sims, visions)]
    out = []
    for label in grasp_sensings:
        runs = [r for r in sims if sensing_label(r.exp) == label]
        depth = runs[0].exp.camera.depth.profile
        alike = [v for v in visions if v.recorded_dir is None and v.exp.camera.depth.profile == depth]
        out.append((label, runs, alike))
    return out
