"""The math core stays free of heavy and adapter imports (numpy/scipy only), in every subpackage."""

import subprocess
import sys
from pathlib import Path

import sdlrun.core

FORBIDDEN = ("cv2", "pybullet", "mujoco", "ompl", "pinocchio", "pydantic", "yaml", "pandas", "matplotlib", "typer")


def _core_modules() -> list[str]:
    root = Path(sdlrun.core.__file__).parent
    names = []
    for f in root.rglob("*.py"):
        parts = f.relative_to(root).with_suffix("").parts
        names.append(".".join(("sdlrun", "core", *(parts[:-1] if parts[-1] == "__init__" else parts))))
    return sorted(names)


def test_every_core_module_imports_no_heavy_or_adapter_module():
    modules = _core_modules()
    assert len(modules) >= 27 and "sdlrun.core.analysis.metrics" in modules  # every subpackage walked
    code = (
        f"import sys, importlib\nfor m in {modules!r}: importlib.import_module(m)\n"
        f"print(','.join(m for m in {FORBIDDEN!r} if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "", f"core imports {out}"
