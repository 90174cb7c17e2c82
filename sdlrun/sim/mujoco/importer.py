"""MuJoCo, imported once with its OpenGL platform chosen first: ``mujoco`` picks the platform from
``MUJOCO_GL`` when it is imported, so every sdlrun module imports it through :func:`mujoco` (EGL,
the headless CPU path of these machines, unless the user set another)."""

from __future__ import annotations

import os
import subprocess
import sys
from functools import lru_cache

__all__ = ["mujoco", "rendering_problem"]


def mujoco():
    """The ``mujoco`` module (``MUJOCO_GL`` defaulting to ``egl`` before the first import)."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    import mujoco as mj

    return mj


#: a renderer made in a child process: where OpenGL is missing MuJoCo aborts the process, not raises
_PROBE = ("import mujoco; r = mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco><worldbody>"
          "<geom size=\"0.1\"/></worldbody></mujoco>'), 8, 8); r.render(); print('ok')")


@lru_cache(maxsize=1)
def rendering_problem(timeout_s: float = 60.0) -> str | None:
    """Why MuJoCo cannot render headless here (one line), or None; probed once per process in a
    child (a missing EGL aborts the process that tries)."""
    env = dict(os.environ)
    env.setdefault("MUJOCO_GL", "egl")
    try:
        p = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, env=env,
                           timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return f"a MuJoCo renderer did not start within {timeout_s:g} s"
    if p.returncode == 0 and p.stdout.strip().endswith("ok"):
        return None
    last = ([x for x in (p.stderr or "").strip().splitlines() if x.strip()] or [f"exit {p.returncode}"])[-1]
    return f"MuJoCo cannot render here (MUJOCO_GL={env['MUJOCO_GL']}): {last[:200]}"
