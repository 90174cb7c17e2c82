"""The package's shape: a small root, and layers that import only what their docstrings allow.

The import graph is read statically (every ``import`` and ``from ... import`` in a module, also those
inside functions), so a lazy import counts as much as a top-level one. Each package's ``__init__``
docstring states its rules in two sentences the tests read: ``May import: ``sdlrun.x``, ...`` (the
sdlrun modules its modules may import directly, besides their own package and the shared root
pieces) and ``Never: ``sdlrun.y``, ...`` (what none of its modules may reach, transitively). A
subpackage without rules of its own follows its parent's.
"""

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "sdlrun"
ROOT_ALLOWED = 9  # modules beside __init__/__main__
#: the root's small shared pieces, which every layer may import
SHARED = ("sdlrun.choices", "sdlrun.errors", "sdlrun.atomic", "sdlrun.cache", "sdlrun.yaml_input")
#: packages whose modules may import anything (the entry points)
ENTRY = ("sdlrun.api", "sdlrun.cli", "sdlrun.cli_options", "sdlrun.cli_output")


def _module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in PKG.rglob("*.py")}


def _imports(name: str, path: Path) -> set[str]:
    """Every module name an ``import`` or ``from ... import`` of the module names (resolved)."""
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
    return deps


def _graph() -> dict[str, set[str]]:
    """sdlrun module → the sdlrun modules it imports (``from sdlrun import __version__`` is not an
    import of the API the root's ``__getattr__`` loads lazily)."""
    modules = _modules()
    return {name: {d for d in _imports(name, path) if d in modules and d != "sdlrun"} for name, path in modules.items()}


def _reach(graph: dict[str, set[str]], start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        m = todo.pop()
        for d in graph.get(m, ()):
            if d not in seen:
                seen.add(d)
                todo.append(d)
    return seen


def _under(module: str, prefixes) -> bool:
    return any(module == p or module.startswith(p + ".") for p in prefixes)


def _rules() -> dict[str, tuple[tuple[str, ...], tuple[str, ...]]]:
    """package → (may import, never reach), read from each package's ``__init__`` docstring."""
    out = {}
    for init in PKG.rglob("__init__.py"):
        doc = ast.get_docstring(ast.parse(init.read_text())) or ""
        may = re.search(r"May import(.*?)(?:\n\s*\n|\nNever|$)", doc, re.S)
        never = re.search(r"\nNever:(.*?)(?:\n\s*\n|$)", doc, re.S)
        if may or never:
            tokens = re.compile(r"``(sdlrun(?:\.\w+)*)``")
            out[_module_name(init)] = (tuple(tokens.findall(may.group(1))) if may else (),
                                       tuple(tokens.findall(never.group(1))) if never else ())
    return out


def _rule_of(module: str, rules: dict) -> tuple[str, tuple[str, ...], tuple[str, ...]] | None:
    """The most specific package with rules that holds ``module``: (package, may, never)."""
    best = None
    for pkg in rules:
        if _under(module, [pkg]) and (best is None or len(pkg) > len(best)):
            best = pkg
    return None if best is None else (best, *rules[best])


def test_root_holds_only_entry_points_and_small_shared_pieces():
    root = sorted(p.stem for p in PKG.glob("*.py") if p.stem not in ("__init__", "__main__"))
    assert len(root) <= ROOT_ALLOWED, root


def test_every_package_says_what_it_owns_and_what_it_may_import():
    rules = _rules()
    for init in PKG.rglob("__init__.py"):
        name = _module_name(init)
        doc = ast.get_docstring(ast.parse(init.read_text()))
        assert doc and len(doc) > 40, f"{init.relative_to(PKG.parent)} has no module docstring"
        if name != "sdlrun" and not name.startswith(ENTRY):
            assert _rule_of(name, rules) is not None, f"{name}: no 'May import:' rule in its or a parent's docstring"


def test_the_rules_are_read_from_the_docstrings():
    rules = _rules()
    assert "sdlrun.rundir" in rules["sdlrun.reporting"][0] and "sdlrun.campaign" in rules["sdlrun.reporting"][1]
    assert rules["sdlrun.sim.bullet"][1] == ("sdlrun.sim.mujoco",)
    assert _rule_of("sdlrun.tasks.grasp.trial", rules)[0] == "sdlrun.tasks"  # no rules of its own: its parent's


def test_every_module_imports_only_what_its_package_may():
    graph, rules = _graph(), _rules()
    bad = []
    for m in sorted(graph):
        rule = _rule_of(m, rules)
        if rule is None:
            continue
        pkg, may, _ = rule
        top = ".".join(pkg.split(".")[:2])  # a subpackage may import its parent package's modules
        for d in sorted(graph[m]):
            if not _under(d, (pkg, top, *may, *SHARED)):
                bad.append(f"{m} imports {d} ({pkg} may import {', '.join(may) or 'nothing else'})")
    assert not bad, "\n".join(bad)


def test_no_module_reaches_what_its_package_never_may():
    graph, rules = _graph(), _rules()
    bad = []
    for m in sorted(graph):
        rule = _rule_of(m, rules)
        if rule is None or not rule[2]:
            continue
        hit = sorted(d for d in _reach(graph, m) if _under(d, rule[2]))
        if hit:
            bad.append(f"{m} reaches {hit} (never: {', '.join(rule[2])})")
    assert not bad, "\n".join(bad)


def test_graph_reader_sees_lazy_imports():
    graph = _graph()
    assert "sdlrun.sim.spec" in graph["sdlrun.experiment.settings.sim"]
    assert "sdlrun.campaign.runner" in _reach(graph, "sdlrun.api")  # imported inside a function


def test_lower_layers_never_import_the_campaign_or_the_entry_points():
    graph = _graph()
    lower = ("sdlrun.core", "sdlrun.control", "sdlrun.sim", "sdlrun.planning", "sdlrun.vision", "sdlrun.robot",
             "sdlrun.tasks", "sdlrun.metrics", "sdlrun.experiment", "sdlrun.rundir", "sdlrun.recordings",
             "sdlrun.reporting")
    for m in sorted(m for m in graph if m.startswith(lower)):
        bad = sorted(d for d in _reach(graph, m) if d.startswith(("sdlrun.campaign", "sdlrun.cli", "sdlrun.api")))
        assert not bad, f"{m} reaches {bad}"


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
        own = ok + ("sdlrun.experiment.schema", "sdlrun.experiment.sections", "sdlrun.experiment.settings",
                    "sdlrun.choices")
        bad = sorted(d for d in deps if not d.startswith(own))
        assert not bad, f"settings.{layer} imports {bad}"


# --- the engine kits ---------------------------------------------------------------------------------
#: an engine's Python modules → the only package that may import them
ENGINE_HOMES = {"pybullet": "sdlrun.sim.bullet", "pybullet_data": "sdlrun.sim.bullet", "mujoco": "sdlrun.sim.mujoco"}


@pytest.mark.parametrize("library", sorted(ENGINE_HOMES))
def test_only_its_kit_imports_an_engine(library):
    home = ENGINE_HOMES[library]
    bad = sorted(m for m, path in _modules().items() if not _under(m, [home])
                 and any(d == library or d.startswith(library + ".") for d in _imports(m, path)))
    assert not bad, f"{library} imported outside {home}: {bad}"


def test_kits_never_reach_each_other_and_nothing_outside_sim_reaches_a_kit():
    graph = _graph()
    kits = ("sdlrun.sim.bullet", "sdlrun.sim.mujoco")
    for m in sorted(graph):
        reached = {k for k in kits if any(_under(d, [k]) for d in _reach(graph, m))}
        own = {k for k in kits if _under(m, [k])}
        assert not (reached - own), f"{m} reaches the kit(s) {sorted(reached - own)}"


def _engine_and_renderer_names() -> set[str]:
    from sdlrun.sim.engines import engine_names, renderer_names

    return set(engine_names()) | set(renderer_names())


def test_no_engine_name_is_compared_outside_sim():
    names = _engine_and_renderer_names()
    assert {"pybullet", "mujoco", "tiny"} <= names
    bad = []
    for m, path in _modules().items():
        if _under(m, ["sdlrun.sim"]):
            continue
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            consts = []
            if isinstance(node, ast.Compare):
                consts = [n for n in [node.left, *node.comparators] for n in ast.walk(n)]
            elif isinstance(node, ast.Dict):
                consts = [k for k in node.keys if k is not None]
            elif isinstance(node, ast.match_case):
                consts = list(ast.walk(node.pattern))
            for c in consts:
                if isinstance(c, ast.Constant) and c.value in names:
                    bad.append(f"{m}:{c.lineno}: {c.value!r}")
    assert not bad, bad


@pytest.mark.parametrize("modules", [
    ["sdlrun.sim.spec", "sdlrun.sim.protocol", "sdlrun.sim.engines", "sdlrun.sim.cover", "sdlrun.sim.workcell",
     "sdlrun.sim.grasp_scene", "sdlrun.sim.distractors", "sdlrun.experiment.schema", "sdlrun.planning.scene"],
    "mujoco kit",
], ids=["engine-neutral", "mujoco-kit"])
def test_the_engine_neutral_modules_and_the_mujoco_kit_load_no_pybullet(modules):
    if modules == "mujoco kit":
        pytest.importorskip("mujoco")
        modules = sorted(m for m in _modules() if _under(m, ["sdlrun.sim.mujoco"]))
    code = (f"import importlib, sys\nfor m in {modules!r}: importlib.import_module(m)\n"
            "print(','.join(m for m in ('pybullet', 'pybullet_data') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "", f"{modules} loaded {out}"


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


# --- sizes -------------------------------------------------------------------------------------------
def test_no_experiment_module_is_over_400_lines():
    long = {p.relative_to(PKG).as_posix(): n for p in (PKG / "experiment").rglob("*.py")
            if (n := len(p.read_text().splitlines())) > 400}
    assert not long, long


def test_core_holds_at_most_12_modules_at_its_top():
    top = sorted(p.stem for p in (PKG / "core").glob("*.py") if p.stem != "__init__")
    assert len(top) <= 12, top
