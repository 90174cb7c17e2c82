"""Report figures (PNG, SVG and PDF bytes of each): force and displacement vs time as mean ± std over trials, with the
closed-form model; 3-D tool paths; vision error vs viewpoint. matplotlib (Agg)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from sdlrun.control.log import INTERACTION_PHASES
from sdlrun.core.analysis.estimators import force_axis
from sdlrun.core.dynamics.model import predict_deviation
from sdlrun.experiment.settings.dynamics import admittance_gains
from sdlrun.figures.style import BOX_COLOURS, PUSHED_COLOUR, box_kind, draw_box, equal_3d, robust_ylim, shade_phases
from sdlrun.figures.trial_plots import png_bytes
from sdlrun.metrics import METRIC
from sdlrun.metrics.definitions import SWEEP_FIGURE
from sdlrun.metrics.table import numeric, parse_bools
from sdlrun.reporting.grouping import recording_label
from sdlrun.rundir.readers import SimRun, VisionRun
from sdlrun.tasks.registry import task_spec

__all__ = ["interaction_figure", "path3d_figure", "vision_figure"]


#: the formats every report figure is written in (PNG embedded in the HTML; SVG and PDF for papers)
FORMATS = ("png", "svg", "pdf")
# SVG element ids from a fixed salt, so the same figure gives the same bytes
matplotlib.rcParams["svg.hashsalt"] = "sdlrun"


def _png(fig, tight: bool = True) -> dict[str, bytes]:
    """The figure in every format of FORMATS (no timestamps in any: reruns give the same bytes);
    ``tight=False`` keeps a layout the caller made (e.g. room for a figure legend)."""
    import io

    if tight:
        fig.tight_layout()
    out = {}
    for ext, meta in (("svg", {"Date": None, "Creator": None}), ("pdf", {"CreationDate": None, "Creator": None,
                                                                          "Producer": None})):
        buf = io.BytesIO()
        fig.savefig(buf, format=ext, metadata=meta)
        out[ext] = buf.getvalue()
    out["png"] = png_bytes(fig, dpi=100)  # closes the figure
    return out


def _band(ax, t, curves, *, label, color, lw: float = 1.5, ls="-", alpha: float = 1.0):
    c = np.stack(curves)
    mean, std = c.mean(axis=0), c.std(axis=0)
    ax.plot(t, mean, color=color, lw=lw, ls=ls, alpha=alpha, label=f"{label} (mean, n={len(curves)})")
    if len(curves) > 1:
        ax.fill_between(t, mean - std, mean + std, color=color, alpha=0.25, label=f"{label} ± std")


def interaction_figure(run: SimRun) -> dict[str, bytes] | None:
    """(a) applied and measured force along each trial's push axis u (the direction of its
    logged applied impulse, :func:`~sdlrun.core.analysis.estimators.force_axis`), (b) deviation x − x_d along it,
    with the ideal model (eq10 with the run's gains) driven by that trial's logged push; each as
    mean ± std over the pushed trials on a common clock. Pushes whose direction is drawn per trial
    are thus compared along their own directions, not averaged away."""
    rec = recording_label(run.manifest)
    rate = run.exp.controller.rate_hz
    logs = [a for a in run.timeseries if force_axis(a.f_ext).any()]
    if not logs or not (run.exp.forces or rec):
        return None
    if rec:  # the recording's own rate (the log is on the wrench's grid)
        rate = 1.0 / float(np.median(np.diff(logs[0].t_s)))
    t_end = min(float(a.t_s[-1]) for a in logs)
    t = np.arange(0.0, t_end, 1.0 / rate)
    if t.size < 2:
        return None
    g = admittance_gains(run.exp)
    axes = [force_axis(a.f_ext) for a in logs]

    def along(a, u, values):
        return np.interp(t, a.t_s, values @ u)

    def model(a, u):
        F = np.column_stack([np.interp(t, a.t_s, a.f_ext[:, i]) for i in range(3)])
        return predict_deviation(g.M, g.B, g.K, t, F) @ u

    same = all(abs(float(u @ axes[0])) > np.cos(np.radians(1.0)) for u in axes)
    axis_text = f"u = {np.round(axes[0], 3).tolist()}" if same else "u = each trial's push axis"
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.5, 6.4), sharex=True)
    first = logs[0]
    phase0 = np.interp(t, first.t_s, first.phase).round()
    for ax in (a1, a2):
        shade_phases(ax, t, phase0, label=ax is a1)
    applied = [along(a, u, a.f_ext) for a, u in zip(logs, axes, strict=True)]
    measured = [along(a, u, a.f_meas) for a, u in zip(logs, axes, strict=True)]
    # applied a wide light line, measured thin and dashed on top: where they agree, both still show
    _band(a1, t, applied, label="push: the measured force low-passed" if rec else "applied", color="tab:blue",
          lw=5.0, alpha=0.4)
    _band(a1, t, measured, label="measured (recorded, tared)" if rec else "measured (F/T)", color="#8a4200", lw=1.0,
          ls=(0, (4, 1.5)))
    free = np.isin(phase0.astype(int), [int(p) for p in INTERACTION_PHASES])
    robust_ylim(a1, [np.ravel(applied)] + ([np.ravel(np.array(measured)[:, free])] if free.any() else []),
                [np.mean(measured, axis=0)], t)
    a1.set_ylabel("force along u (N)")
    name = f"{run.exp.name} ({rec})" if rec else run.exp.name
    title = f"{name}: (a) force, (b) displacement; {axis_text}; phases of trial 0 shaded"
    if len(title) > 95:  # the figure is ~100 characters wide at this size: the name on a line of its own
        title = f"{name}\n(a) force, (b) displacement; {axis_text}; phases of trial 0 shaded"
    a1.set_title(title, pad=14, fontsize=9)
    dev = [along(a, u, a.deviation) * 100 for a, u in zip(logs, axes, strict=True)]
    _band(a2, t, dev, label="x − x_d", color="tab:green")
    ideal = np.mean([model(a, u) for a, u in zip(logs, axes, strict=True)], axis=0)
    a2.plot(t, ideal * 100, "k--", lw=1, label="ideal model (logged pushes, mean)")
    a2.set_ylabel("deviation along u (cm)")
    a2.set_xlabel("execution time (s)")
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    return _png(fig)


def path3d_figure(run: SimRun) -> dict[str, bytes] | None:
    """Actual (solid) and nominal (dashed) TCP paths of every trial, base frame, equal axes; where
    each was pushed in red; the first trial's scene (book, holder, distractors) as boxes."""
    logs = run.timeseries
    if not logs or not task_spec(run.exp.task).grasps:
        return None
    fig = plt.figure(figsize=(6.5, 5.8))
    ax = fig.add_subplot(projection="3d")
    pts = []
    for i, a in enumerate(logs):
        ax.plot(*a.x.T, lw=1, label="actual" if i == 0 else None, color="tab:blue")
        ax.plot(*a.x_d.T, "--", lw=0.8, label="nominal" if i == 0 else None, color="tab:gray")
        fn = np.linalg.norm(a.f_ext, axis=1)
        on = fn > 0.05 * fn.max() if fn.max() > 0 else np.zeros(len(fn), bool)
        if on.any():
            ax.plot(*a.x[on].T, lw=2.2, color=PUSHED_COLOUR, alpha=0.9, label="pushed" if i == 0 else None)
        pts += [a.x, a.x_d]
    labelled: set[str] = set()
    for b in run.scene_boxes():
        kind = box_kind(b["name"])
        if kind == "table":
            continue
        pts.append(draw_box(ax, b["half_m"], b["T_base"], BOX_COLOURS[kind], None if kind in labelled else kind))
        labelled.add(kind)
    equal_3d(ax, np.vstack(pts))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(f"{run.exp.name}: TCP paths of {len(logs)} trial(s)")
    ax.legend(fontsize=8)
    return _png(fig)


def vision_figure(run: VisionRun) -> dict[str, bytes] | None:
    """Position and rotation error of detected positive frames vs the off-normal viewing angle."""
    f = run.frames
    def flag(frame, col):
        return parse_bools(frame[col]).fillna(False).astype(bool)

    pos = f[flag(f, "object_present")]
    if not len(pos) or "off_normal_deg" not in pos.columns:
        return None
    det = flag(pos, "detected")
    occ = flag(pos, "occluded") if "occluded" in pos.columns else det & False
    ok = flag(pos, "correct")
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 3.8))
    for ax, col, label in ((axes[0], "pos_error_cm", "position error (cm)"),
                           (axes[1], METRIC.rot_error_deg.name, "rotation error (deg)")):
        for mask, style in (((det & ok & ~occ), dict(marker="o", color="tab:blue", label="correct")),
                            ((det & ok & occ), dict(marker="^", color="tab:green", label="correct, occluded")),
                            ((det & ~ok), dict(marker="D", color="crimson", label="detected, incorrect"))):
            if mask.any():
                ax.scatter(pos.off_normal_deg[mask], pos[col][mask], s=16, **style)
        missed = ~det
        if missed.any():  # no error to plot: a mark under the axis at the frame's angle
            ax.scatter(pos.off_normal_deg[missed], np.zeros(int(missed.sum())), marker="x", s=30, color="crimson",
                       label=f"missed ({int(missed.sum())}, {int((missed & occ).sum())} occluded)", clip_on=False)
        ax.set_xlabel("off-normal angle (deg)")
        ax.set_ylabel(label)
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"{run.exp.name}: pose error of {int(det.sum())} detections of {len(pos)} positive frames")
    return _png(fig)


SWEEP_METRICS = tuple((m.name, label) for m, label in SWEEP_FIGURE)


def sweep_figure(sweep) -> dict[str, bytes] | None:
    """Each metric (mean ± std over a point's trials) vs the first swept parameter, one line per value
    of the second (if any)."""
    params = sweep.parameters
    if not params:
        return None
    x_key = params[0]
    g_key = params[1] if len(params) > 1 else None
    rows = []
    for (_, prow), run in zip(sweep.table.iterrows(), sweep.points, strict=True):
        m = run.metrics
        for key, _ in SWEEP_METRICS:
            if key in m.columns:
                v = np.asarray(numeric(key, m[key]), float)
                v = v[np.isfinite(v)]
                if v.size:
                    rows.append((key, prow[x_key], prow[g_key] if g_key else None, v.mean(),
                                 v.std(ddof=1) if v.size > 1 else 0.0))
    keys = [k for k, _ in SWEEP_METRICS if any(r[0] == k for r in rows)]
    if not keys:
        return None
    ncol = min(4, len(keys))
    nrow = (len(keys) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 3.0 * nrow), squeeze=False)
    labels = dict(SWEEP_METRICS)
    for ax, key in zip(axes.ravel(), keys, strict=False):
        groups = sorted({r[2] for r in rows if r[0] == key}, key=str)
        for gv in groups:
            pts = sorted((r for r in rows if r[0] == key and r[2] == gv), key=lambda r: float(r[1]))
            ax.errorbar([float(r[1]) for r in pts], [r[3] for r in pts], yerr=[r[4] for r in pts], marker="o",
                        capsize=3, label=f"{g_key.split('.')[-1]} = {gv}" if g_key else None)
        ax.set_xlabel(x_key.split(".")[-1])
        ax.set_ylabel(labels[key])
        ax.grid(alpha=0.3)
        if g_key:
            ax.legend(fontsize=7)
    for ax in axes.ravel()[len(keys):]:
        ax.set_visible(False)
    fig.suptitle(f"{sweep.exp.name}: metrics vs {x_key} (mean ± std over trials)")
    return _png(fig)
