import subprocess
import sys


def test_core_imports_no_heavy_modules():
    code = (
        "import sys, sdlrun.core.admittance, sdlrun.core.model, sdlrun.core.frames, sdlrun.core.forces\n"
        "import sdlrun.core.metrics, sdlrun.core.signals, sdlrun.core.stats\n"
        "bad = [m for m in ('cv2', 'pybullet', 'ompl', 'pinocchio', 'pandas', 'matplotlib') if m in sys.modules]\n"
        "print(','.join(bad))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == ""
