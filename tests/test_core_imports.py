"""The math core stays free of heavy and adapter imports (numpy/scipy only)."""

import subprocess
import sys

import sdlrun.core

FORBIDDEN = ("cv2", "pybullet", "mujoco", "ompl", "pinocchio", "pydantic", "yaml", "pandas", "matplotlib", "typer")


def test_every_core_module_imports_no_heavy_or_adapter_module():
    modules = sorted(m.name for m in pkgutil.iter_modules(sdlrun.core.__path__, "sdlrun.core."))
    assert len(modules) >= 12 and "sdlrun.core.analysis.metrics" in modules
    code = (
        f"import sys, importlib\nfor m in {modules!r}: importlib.import_module(m)\n"
        f"print(','.join(m for m in {FORBIDDEN!r} if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "", f"core imports {out}"
