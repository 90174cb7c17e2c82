"""The report's sections for ``task: contact``: each run's contact metrics beside their closed form
(:func:`contact_lines`), and the stability map of a contact sweep (``RUN/stability.csv``): the simulated verdict of
each point as a marker over the analytic boundary of the sampled loop, one panel per sensor delay;
and its section (agreement, the points that disagree).

The boundary is recomputed here from the sweep's first point (its resolved config, the arm's mass
along the normal and the mass beyond the sensor from its metrics) on a fine M_d × K_e grid, with
:func:`sdlrun.experiment.settings.dynamics.contact_loop` — the same model the trials report.
"""

from __future__ import annotations

from dataclasses import replace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from sdlrun.core.dynamics.contact import normal_axis
from sdlrun.core.numbers import fmt, fmt_pm
from sdlrun.experiment.settings.dynamics import contact_loop
from sdlrun.metrics import METRIC
from sdlrun.metrics.table import numeric
from sdlrun.rundir.stability import agreement

__all__ = ["CONTACT_ROWS", "contact_lines", "stability_lines", "stability_map_figure"]

#: the contact table's rows: (metric, its closed form or None)
CONTACT_ROWS = (
    (METRIC.contact_force_N, METRIC.contact_force_closed_form_N),
    (METRIC.contact_force_engine_N, METRIC.contact_force_closed_form_N),
    (METRIC.contact_force_error_pct, None),
    (METRIC.peak_impact_force_N, None),
    (METRIC.contact_force_overshoot_pct, None),
    (METRIC.time_to_contact_s, None),
    (METRIC.time_to_steady_contact_s, None),
    (METRIC.contact_force_spread_N, None),
    (METRIC.contact_stable, METRIC.predicted_stable),
)

#: the fine grid of the analytic map (per panel)
_GRID_M, _GRID_K = 28, 36


def _base_loop(sweep):
    first = sweep.points[0]
    m = first.metrics
    m_a = float(pd.to_numeric(m[METRIC.arm_mass_normal_kg.name], errors="coerce").iloc[0])
    m_s = float(pd.to_numeric(m[METRIC.sensor_mass_kg.name], errors="coerce").iloc[0])
    return contact_loop(first.exp, normal_axis(first.exp.contact.surface), m_a, m_s)


def _analytic(sweep, table: pd.DataFrame, tau_s: float):
    """(M grid, K grid, spectral radius (nM, nK)) at this sensor delay."""
    loop = _base_loop(sweep)
    Ms = np.geomspace(table.M_d_kg.min() / 1.5, table.M_d_kg.max() * 1.5, _GRID_M)
    Ks = np.geomspace(table.K_e_N_m.min() / 2, table.K_e_N_m.max() * 2, _GRID_K)
    n = int(round(tau_s / loop.period_s))
    rho = np.array([[replace(loop, M_d=float(M), K_e=float(K), sensor_delay_periods=n).spectral_radius() for K in Ks]
                    for M in Ms])
    return Ms, Ks, rho


def stability_map_figure(sweep) -> dict[str, bytes] | None:
    """The map, or None when the sweep has no stability table."""
    from sdlrun.reporting.figures import _png

    table = sweep.stability
    if table is None or table.empty:
        return None
    taus = sorted(table.tau_s.unique())
    fig, axes = plt.subplots(1, len(taus), figsize=(4.3 * len(taus), 3.9), squeeze=False, sharey=True)
    for ax, tau in zip(axes[0], taus, strict=True):
        Ms, Ks, rho = _analytic(sweep, table, tau)
        ax.contourf(Ks, Ms, rho >= 1.0, levels=[-0.5, 0.5, 1.5], colors=["#e8f1e4", "#f6dcd8"])
        ax.contour(Ks, Ms, rho, levels=[1.0], colors="k", linewidths=1.2)
        pts = table[table.tau_s == tau]
        for stable, marker, label in ((True, "o", "simulated stable"), (False, "X", "simulated unstable")):
            sel = pts[pts.stable.astype(bool) == stable]
            colours = np.where(sel.agree.astype(bool), "#2b7a3b" if stable else "#b23a2e", "#f0a500")
            ax.scatter(sel.K_e_N_m, sel.M_d_kg, marker=marker, s=70, c=colours, edgecolors="k", linewidths=0.6,
                       label=label, zorder=3)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("environment stiffness K_e (N/m)")
        ax.set_title(f"sensor delay τ = {1000 * tau:g} ms")
    axes[0][0].set_ylabel("virtual mass M_d (kg)")
    handles = [plt.Line2D([], [], marker="o", ls="", mfc="#2b7a3b", mec="k", label="simulated stable"),
               plt.Line2D([], [], marker="X", ls="", mfc="#b23a2e", mec="k", ms=8, label="simulated unstable"),
               plt.Line2D([], [], marker="o", ls="", mfc="#f0a500", mec="k", label="disagrees with the analysis"),
               plt.Line2D([], [], color="k", label="analytic boundary (ρ = 1)")]
    ok, n = agreement(table)
    fig.suptitle(f"{sweep.exp.name}: stability map (analytic: green stable, red unstable); agreement {ok}/{n} "
                 "at ≥ 10 % from the boundary")
    fig.tight_layout(rect=(0, 0.09, 1, 1))
    fig.legend(handles=handles, fontsize=8, loc="lower center", ncol=4, frameon=False)
    return _png(fig, tight=False)


def stability_lines(sweep) -> list[str]:
    """The map's section of report.md."""
    table = sweep.stability
    if table is None or table.empty:
        return []
    ok, n = agreement(table)
    total = int(table.agree.astype(bool).sum())
    far = table[np.abs(table.margin.astype(float)) >= 0.1]
    counts = (f"{int(far.predicted_stable.astype(bool).sum())} predicted stable and "
              f"{int((~far.predicted_stable.astype(bool)).sum())} predicted unstable among them")
    out = [f"## Stability map ({sweep.exp.name})", "",
           f"Analytic (the sampled contact loop, docs/contact.md) and simulated verdicts agree on {total}/{len(table)} "
           f"points and on {ok}/{n} of the points at least 10 % from the boundary ({counts}). Simulated stable: no "
           "`unstable` outcome (the oscillation and bounce guards) and a settled contact force.", ""]
    bad = table[~table.agree.astype(bool)]
    if len(bad):
        out += ["| M_d (kg) | K_e (N/m) | τ (ms) | predicted | simulated | margin | outcome |",
                "|---|---|---|---|---|---|---|"]
        for _, r in bad.iterrows():
            out.append(f"| {r.M_d_kg:g} | {r.K_e_N_m:g} | {1000 * r.tau_s:g} | "
                       f"{'stable' if r.predicted_stable else 'unstable'} | {'stable' if r.stable else 'unstable'} | "
                       f"{r.margin:+.2f} | {r.outcome} |")
        out.append("")
    return out


def _mean_std(run, name: str) -> tuple[float, float, int]:
    if name not in run.metrics.columns:
        return float("nan"), float("nan"), 0
    v = np.asarray(numeric(name, run.metrics[name]), float)
    v = v[np.isfinite(v)]
    if not v.size:
        return float("nan"), float("nan"), 0
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else float("nan"), int(v.size)


def contact_lines(runs) -> list[str]:
    """One table per contact run (sweep points excluded: their map is the sweep's section)."""
    out = []
    for run in runs:
        c = run.exp.contact
        out += [f"## Contact with the environment ({run.exp.name})", "",
                f"{c.surface} surface, K_e = {c.stiffness_N_m:g} N/m, D_e = {c.damping_Ns_m:g} N s/m, reference "
                f"{1000 * c.depth_m:g} mm beyond it; closed form K_d K_e / (K_d + K_e) · depth (docs/contact.md). "
                "Booleans as the share of trials.", "",
                "| Metric | Unit | sdlrun (mean ± std) | n | closed form / analytic |", "|---|---|---|---|---|"]
        for metric, beside in CONTACT_ROWS:
            mean, std, n = _mean_std(run, metric.name)
            ref = "—" if beside is None else fmt(_mean_std(run, beside.name)[0], 4)
            cell = fmt(mean, 4) if n == 1 else fmt_pm(mean, std)  # one trial: 4 digits, beside the closed form's
            out.append(f"| {metric.name} | {metric.unit} | {cell} | {n} | {ref} |")
        out.append("")
    return out
