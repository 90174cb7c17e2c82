"""The one registry of engines: an engine's name (``sim.engine``) maps to its kit, and a renderer's
name (``camera.renderer``) to the kit that draws it. Tasks, the control loop, the planner, the
schema and the report ask here and never name an engine; a kit's module is imported only when a
world, a scene or a probe of that engine is asked for, so the schema and the report load no engine.

A third engine is one package (a module with a ``KIT``, an :class:`EngineKit`) and one line:
``register(EngineEntry(name="…", kit="my.package.kit", package="…"))``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from importlib import import_module
from pathlib import Path

from sdlrun.sim.protocol import CollisionSceneLike, VisionSceneLike, WorldLike
from sdlrun.sim.spec import CameraSpec, WorldSpec

__all__ = ["DEFAULT_ENGINE", "DEFAULT_RENDERER", "EngineEntry", "EngineKit", "EngineUnavailable", "engine_names",
           "engine_version", "entry", "kit", "open_collision_scene", "open_vision_scene", "open_world",
           "register", "renderer_engine", "renderer_label", "renderer_names", "engine_problem"]


class EngineUnavailable(RuntimeError):
    """The configured engine is not installed."""


@dataclass(frozen=True, kw_only=True)
class EngineEntry:
    """An engine's line in the registry: what the schema and the report may know of it without
    importing it."""

    name: str  # the value of sim.engine
    kit: str  # the module that holds its KIT, imported on first use
    package: str  # its Python distribution (its version goes into each run's manifest)
    install_hint: str = ""  # how to install it, for the message when it is missing
    renderer: str | None = None  # the camera.renderer name of its vision renderer (None: it has none)
    renderer_label: str = ""  # what the manifest says rendered the frames
    gui: bool = False  # can open a viewer (sim.gui)


@dataclass(frozen=True, kw_only=True)
class EngineKit:
    """What an engine's package provides; every member but ``open_world`` is optional."""

    #: a new world of a spec (a context manager), the robot from ``urdf`` (None: the configured one)
    open_world: Callable[[WorldSpec, Path | None], WorldLike]
    #: the evaluate-vision scene: (size_m, yaw_rad, target_cover, distractor_cover, camera) → scene
    open_vision_scene: Callable[..., VisionSceneLike] | None = None
    #: why this machine cannot render with the engine (one line), or None; probed before a run renders
    rendering_problem: Callable[[], str | None] | None = None
    #: the planning scene's collision checks: (urdf, boxes, margin_m, finger_opening_m) → scene
    open_collision_scene: Callable[..., CollisionSceneLike] | None = None


#: the engine of a config that names none, and the renderer of evaluate-vision's default
DEFAULT_ENGINE = "pybullet"
DEFAULT_RENDERER = "tiny"
#: the engine whose collision checks plan for a kit that has none of its own
PLANNING_ENGINE = "pybullet"

_ENTRIES: dict[str, EngineEntry] = {}
_KITS: dict[str, EngineKit] = {}


def register(e: EngineEntry) -> EngineEntry:
    """Add (or replace) an engine; returns the entry."""
    _ENTRIES[e.name] = e
    _KITS.pop(e.name, None)
    return e


register(EngineEntry(name="pybullet", kit="sdlrun.sim.bullet.kit", package="pybullet", renderer="tiny",
                     renderer_label="TinyRenderer (PyBullet, CPU)", gui=True))
register(EngineEntry(name="mujoco", kit="sdlrun.sim.mujoco.kit", package="mujoco",
                     install_hint="pip install 'sdlrun[mujoco]'", renderer="mujoco",
                     renderer_label="MuJoCo (EGL, CPU)"))


def engine_names() -> list[str]:
    """Every registered engine's name (the choices of sim.engine)."""
    return list(_ENTRIES)


def renderer_names() -> list[str]:
    """Every registered renderer's name (the choices of camera.renderer)."""
    return [e.renderer for e in _ENTRIES.values() if e.renderer]


def entry(engine: str) -> EngineEntry:
    """The registry's line of an engine (KeyError: not registered)."""
    return _ENTRIES[str(engine)]


def renderer_engine(renderer: str) -> str:
    """The engine whose kit draws ``renderer`` (KeyError: no such renderer)."""
    for e in _ENTRIES.values():
        if e.renderer == renderer:
            return e.name
    raise KeyError(renderer)


def renderer_label(renderer: str) -> str:
    """What the manifest says rendered a run's frames."""
    return entry(renderer_engine(renderer)).renderer_label or renderer


def kit(engine: str) -> EngineKit:
    """The kit of an engine, its package imported on first use (EngineUnavailable: not installed)."""
    e = entry(engine)
    if e.name not in _KITS:
        try:
            module = import_module(e.kit)
        except ImportError as err:
            hint = f" ({e.install_hint})" if e.install_hint else ""
            raise EngineUnavailable(f"its kit does not load here{hint}: {err}") from None
        _KITS[e.name] = module.KIT
    return _KITS[e.name]


def open_world(spec: WorldSpec, urdf: Path | None = None) -> WorldLike:
    """A new world of ``spec.engine`` (a context manager: ``with open_world(spec) as world``)."""
    return kit(spec.engine).open_world(spec, urdf)


def open_vision_scene(renderer: str, *, size_m, yaw_rad: float, target_cover, distractor_cover,
                      camera: CameraSpec) -> VisionSceneLike:
    """The evaluate-vision scene of a renderer (show, occlude, clear_occlusion, render, T_W_cover)."""
    make = kit(renderer_engine(renderer)).open_vision_scene
    if make is None:
        raise EngineUnavailable(f"camera.renderer: {renderer} has no vision scene")
    return make(size_m, yaw_rad, target_cover, distractor_cover, camera)


def engine_problem(engine: str, *, renders: bool = False) -> str | None:
    """Why a run in ``engine`` cannot start on this machine (one line): its kit does not load (its
    package is missing), or, when the run ``renders``, the kit's render probe fails; None when it can."""
    try:
        k = kit(engine)
    except EngineUnavailable as e:
        return str(e)
    return k.rendering_problem() if renders and k.rendering_problem is not None else None


def open_collision_scene(engine: str, *, urdf: Path, boxes: list, margin_m: float = 0.01,
                         finger_opening_m: float = 0.05) -> CollisionSceneLike:
    """The planning scene's collision checks for a world of ``engine`` (PLANNING_ENGINE's when the
    kit has none of its own)."""
    make = kit(engine).open_collision_scene or kit(PLANNING_ENGINE).open_collision_scene
    return make(urdf, boxes, margin_m, finger_opening_m)


def engine_version(engine: str) -> str | None:
    """The installed version of an engine's Python package (None when absent)."""
    from importlib import metadata

    try:
        return metadata.version(entry(engine).package)
    except (metadata.PackageNotFoundError, KeyError):
        return None
