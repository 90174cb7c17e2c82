"""The package's shape: a small root, and layers that import only what their docstrings allow.

The import graph is read statically (every ``import`` and ``from ... import`` in a module, also those
inside functions), so a lazy import counts as much as a top-level one.
"""

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "sdlrun"
ROOT_ALLOWED = 8  # modules beside __init__/__main__


def _module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _graph() -> dict[str, set[str]]:
    modules = {_module_name(p): p for p in PKG.rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        deps: set[str] = set()
        pkg = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                deps.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                deps.add(base)
                deps.update(f"{base}.{a.name}" for a in node.names)
        graph[name] = {d for d in deps if d in modules}
    return graph


def _reach(graph: dict[str, set[str]], start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        m = todo.pop()
        for d in graph.get(m, ()):
            if d not in seen:
                seen.add(d)
                todo.append(d)
    return seen


def test_root_holds_only_entry_points_and_small_shared_pieces():
    root = sorted(p.stem for p in PKG.glob("*.py") if p.stem not in ("__init__", "__main__"))
    assert len(root) <= ROOT_ALLOWED, root


def test_every_package_says_what_it_owns():
    for init in PKG.rglob("__init__.py"):
        doc = ast.get_docstring(ast.parse(init.read_text()))
        assert doc and len(doc) > 40, f"{init.relative_to(PKG.parent)} has no module docstring"


def test_reporting_never_reaches_a_simulator_or_a_task_engine():
    graph = _graph()
    for m in sorted(m for m in graph if m.startswith("sdlrun.reporting")):
        bad = sorted(d for d in _reach(graph, m) if d.startswith(("sdlrun.sim", "sdlrun.planning", "sdlrun.vision")))
        assert not bad, f"{m} reaches {bad}"


def test_graph_reader_sees_lazy_imports():
    graph = _graph()
    assert "sdlrun.sim.bullet.world" in graph["sdlrun.experiment.settings.sim"]
    assert "sdlrun.campaign.runner" in _reach(graph, "sdlrun.api")  # imported inside a function


def test_lower_layers_never_import_the_campaign_or_the_entry_points():
    graph = _graph()
    lower = ("sdlrun.core", "sdlrun.control", "sdlrun.sim", "sdlrun.planning", "sdlrun.vision", "sdlrun.robot",
             "sdlrun.tasks", "sdlrun.metrics", "sdlrun.experiment", "sdlrun.rundir")
    for m in sorted(m for m in graph if m.startswith(lower)):
        bad = sorted(d for d in graph[m] if d.startswith(("sdlrun.campaign", "sdlrun.cli", "sdlrun.api",
                                                          "sdlrun.reporting")))
        assert not bad, f"{m} imports {bad}"


def test_settings_modules_import_only_their_own_layer():
    graph = _graph()
    allowed = {
        "dynamics": ("sdlrun.core",),
        "control": ("sdlrun.control", "sdlrun.experiment.settings.dynamics"),
        "sim": ("sdlrun.sim", "sdlrun.robot", "sdlrun.core"),
        "planning": ("sdlrun.planning",),
        "vision": ("sdlrun.vision",),
    }
    for layer, ok in allowed.items():
        deps = graph[f"sdlrun.experiment.settings.{layer}"]
        own = ok + ("sdlrun.experiment.schema", "sdlrun.experiment.settings", "sdlrun.choices")  # enums only
        bad = sorted(d for d in deps if not d.startswith(own))
        assert not bad, f"settings.{layer} imports {bad}"


def test_the_pybullet_world_implements_the_engine_boundary():
    import typing

    from sdlrun.experiment.settings import defaults
    from sdlrun.experiment.settings.sim import world_spec
    from sdlrun.sim.bullet.world import World
    from sdlrun.sim.protocol import WorldLike

    members = [n for n in dir(WorldLike) if not n.startswith("_")] + list(typing.get_type_hints(WorldLike))
    assert {"read_arm", "step", "command_torques", "apply_tcp_force_local", "T_W_B"} <= set(members)
    with World(world_spec(defaults())) as world:
        missing = sorted(n for n in set(members) if not hasattr(world, n))
        assert not missing, f"World lacks {missing}"
        assert isinstance(world, WorldLike)


def test_no_module_above_sim_imports_the_engine():
    graph = _graph()
    for m in sorted(graph):
        if m.startswith(("sdlrun.control", "sdlrun.tasks", "sdlrun.campaign", "sdlrun.reporting", "sdlrun.metrics")):
            src = (PKG.parent / (m.replace(".", "/") + ".py"))
            src = src if src.exists() else PKG.parent / m.replace(".", "/") / "__init__.py"
            tree = ast.parse(src.read_text())
            names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
            names |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
            assert "pybullet" not in names and "sdlrun.sim.bullet.native" not in names, m
