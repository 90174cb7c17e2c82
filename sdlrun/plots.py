"""Figures like the paper's Fig. "Simulation results": (a) force, (b) displacement. matplotlib (Agg)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from sdlrun.results import write_atomic

_AX = "xyz"


def png_bytes(fig, dpi: int = 110) -> bytes:
    """The figure as PNG bytes (no timestamped metadata, so reruns give the same bytes); closes it."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def _save(fig, path: Path) -> Path:
    return write_atomic(path, png_bytes(fig))


def _finish(fig, ax, ylabel: str, title: str, path: Path) -> Path:
    ax.set_xlabel("time (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def _active_axes(*arrays: np.ndarray, tol: float = 0.05) -> list[int]:
    peak = np.max(np.stack([np.abs(a).max(axis=0) for a in arrays]), axis=0)
    axes = [i for i in range(3) if peak[i] > tol * max(peak.max(), 1e-12)]
    return axes or [0, 1, 2]


def force_plot(t_s: np.ndarray, f_applied_N: np.ndarray, f_measured_N: np.ndarray, path: Path) -> Path:
    """(a) applied (ground truth) and measured (sensor, as the controller saw it) force vs time."""
    fig, ax = plt.subplots(figsize=(6.4, 3.4))
    for i in _active_axes(f_applied_N, f_measured_N):
        ax.plot(t_s, f_applied_N[:, i], lw=2.0, alpha=0.5, label=f"applied $F_{_AX[i]}$")
        ax.plot(t_s, f_measured_N[:, i], lw=1.0, ls="--", label=f"measured $F_{_AX[i]}$")
    return _finish(fig, ax, "force (N)", "(a) Force", path)


def displacement_plot(t_s: np.ndarray, dev_m: np.ndarray, model_m: np.ndarray, path: Path) -> Path:
    """(b) deviation x − x_d of the real tool vs time, closed-form model overlaid (cm)."""
    fig, ax = plt.subplots(figsize=(6.4, 3.4))
    for i in _active_axes(dev_m, model_m):
        ax.plot(t_s, 100 * dev_m[:, i], lw=2.0, alpha=0.6, label=f"simulated $\\Delta {_AX[i]}$")
        ax.plot(t_s, 100 * model_m[:, i], lw=1.0, ls="--", color="k", label=f"closed-form $\\Delta {_AX[i]}$")
    return _finish(fig, ax, "deviation from nominal (cm)", "(b) Displacement", path)


def path3d_plot(actual_m: np.ndarray, nominal_m: np.ndarray, path: Path, marks: dict[str, np.ndarray] | None = None
                ) -> Path:
    """(c) 3-D tool path (base frame, m): the executed TCP path against the planned x_d(t)."""
    fig = plt.figure(figsize=(5.6, 4.8))
    ax = fig.add_subplot(projection="3d")
    ax.plot(*nominal_m.T, lw=1.0, ls="--", color="k", label="planned $x_d$")
    ax.plot(*actual_m.T, lw=2.0, alpha=0.7, label="executed $x$")
    for name, p in (marks or {}).items():
        ax.scatter(*p, s=25, label=name)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title("(c) Tool path")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path)
