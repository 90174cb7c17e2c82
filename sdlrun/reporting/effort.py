"""The report's human-effort figures: Table II's reduction against each run's named baseline, a
section with every baseline and the reduction curve over the baseline's damping, the damping that
would give the paper's figures, and the curve's plot (sdlrun.tasks.effort.study)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from sdlrun.core.numbers import fmt
from sdlrun.metrics import METRIC
from sdlrun.metrics.table import parse_bools
from sdlrun.reporting.markdown import md_table
from sdlrun.rundir.readers import SimRun
from sdlrun.tasks.effort.baselines import CURVE_MODE, MODES, baseline_definition

__all__ = ["effort_figure", "effort_lines", "effort_values", "paper_damping"]


def _pulls(run: SimRun) -> tuple[pd.DataFrame, pd.DataFrame] | None:
    """(the configured hand's pull per mode, indexed by mode; the curve's rows) of a run, or None
    without a study in the current format."""
    e = run.effort
    if e is None or not {"mode", "hand", "work_J", "reached", "damping_Ns_m"} <= set(e.columns):
        return None
    e = e.assign(reached=parse_bools(e["reached"]).fillna(False).to_numpy(bool))
    main = e[(e["hand"] == 0) & (e["mode"] != CURVE_MODE)].set_index("mode")
    if "admittance" not in main.index:
        return None
    return main, e[e["mode"] == CURVE_MODE].sort_values("damping_Ns_m")


def _reduction(adm: pd.Series, base: pd.Series) -> float:
    ok = bool(adm["reached"]) and bool(base["reached"]) and float(base["work_J"]) > 0
    return 100.0 * (1.0 - float(adm["work_J"]) / float(base["work_J"])) if ok else math.nan


def _against(mode: str, adm: pd.Series, row: pd.Series) -> str:
    """The admittance's reduction against one controller's pull, as the table writes it."""
    if mode == "admittance":
        return "—"
    return "undefined" if mode == "stiff" else f"{fmt(_reduction(adm, row))} %"


def effort_values(sims: list[SimRun]) -> tuple[list[float], str]:
    """effort_reduction_pct against each run's ``effort.baseline`` (one value per run) and a note
    naming the baseline with its numbers."""
    vals, notes = [], []
    for r in sims:
        pulls = _pulls(r)
        base = str(r.exp.effort.baseline)
        if pulls is None or base not in pulls[0].index:
            continue
        main = pulls[0]
        vals.append(_reduction(main.loc["admittance"], main.loc[base]))
        w_adm, w_base = float(main.loc["admittance", "work_J"]), float(main.loc[base, "work_J"])
        notes.append(f"the hand's work ∫F·v dt over the same reach, vs {baseline_definition(r.exp)}: admittance "
                     f"{fmt(w_adm)} J, baseline {fmt(w_base)} J; every baseline and the curve in 'Human effort'")
    return [v for v in vals if math.isfinite(v)], "; ".join(dict.fromkeys(notes))


def paper_damping(curve: pd.DataFrame, adm: pd.Series, target_pct: float) -> float | None:
    """The baseline damping (N s/m) at which the reduction curve reaches ``target_pct``, by linear
    interpolation between the bracketing curve points; None when the curve does not cross it."""
    B = curve["damping_Ns_m"].to_numpy(float)
    red = np.array([_reduction(adm, row) for _, row in curve.iterrows()])
    for i in range(len(B) - 1):
        lo, hi = red[i], red[i + 1]
        if math.isfinite(lo) and math.isfinite(hi) and (lo - target_pct) * (hi - target_pct) <= 0 and lo != hi:
            return float(B[i] + (target_pct - lo) * (B[i + 1] - B[i]) / (hi - lo))
    return None


def effort_lines(sims: list[SimRun], ref: dict) -> list[str]:
    """The 'Human effort' section of each run with a study: its pulls, its curve, the paper's figures."""
    paper = ref.get("table2", {}).get(METRIC.effort_reduction_pct.name, {})
    md: list[str] = []
    for r in sims:
        pulls = _pulls(r)
        if pulls is None:
            continue
        main, curve = pulls
        c, adm = r.exp.effort, main.loc["admittance"]
        md += [f"## Human effort ({r.exp.name})", "",
               f"The task: the operator's hand (a {fmt(c.hand_stiffness_N_m)} N/m, {fmt(c.hand_damping_Ns_m)} N s/m "
               f"grip) makes a minimum-jerk reach of {100 * c.pull_distance_m:g} cm in {c.reach_duration_s:g} s "
               f"(Flash & Hogan 1985) and holds {c.hold_s:g} s. Effort: the hand's work W = ∫F·v dt; the headline "
               f"compares with {baseline_definition(r.exp)}.", "",
               md_table(["Controller", "B_d along the reach (N s/m)", "reached", "W (J)", "mean force (N)",
                         "peak force (N)", "reduction vs it"],
                        [[m.replace("_", " "), fmt(float(row["damping_Ns_m"])), str(bool(row["reached"])),
                          fmt(float(row["work_J"])), fmt(float(row["mean_force_N"])), fmt(float(row["peak_force_N"])),
                          _against(m, adm, row)]
                         for m, row in main.loc[[k for k in MODES if k in main.index]].iterrows()])]
        md.append("")
        fd = _reduction(adm, main.loc["free_drive"]) if "free_drive" in main.index else math.nan
        if math.isfinite(fd):
            md.append(f"Against free drive the admittance {'saves' if fd > 0 else 'costs'} {fmt(abs(fd))} % of the "
                      "work (its spring K_d is held against the hand).")
        if "stiff" in main.index:
            moved_mm = 1000 * float(main.loc["stiff", "distance_m"])
            md.append(f"The paper compares with and without admittance control; without it the arm is a stiff "
                      f"position servo that the hand cannot move (it moved {moved_mm:.2f} mm at the "
                      f"{fmt(c.force_limit_N)} N limit), so that comparison is undefined here.")
        for col in ("simulation", "experiment"):
            if col in paper and len(curve):
                B = paper_damping(curve, adm, float(paper[col]))
                span = "–".join(fmt(float(v)) for v in (curve["damping_Ns_m"].min(), curve["damping_Ns_m"].max()))
                at = f"B_d ≈ {fmt(B)} N s/m" if B is not None else f"no damping on the curve ({span} N s/m)"
                md.append(f"The paper's {fmt(float(paper[col]))} % ({col}) is reproduced by a high-damping baseline of "
                          f"{at} (interpolated on the curve below).")
        md += ["", md_table(["baseline B_d (N s/m)", "W (J)", "reduction (%)"],
                            [[fmt(float(row["damping_Ns_m"])), fmt(float(row["work_J"])), fmt(_reduction(adm, row))]
                             for _, row in curve.iterrows()]), ""]
    return md


def effort_figure(run: SimRun, ref: dict) -> dict[str, bytes] | None:
    """The reduction against a high-damping admittance vs its damping, with the paper's figures."""
    pulls = _pulls(run)
    if pulls is None or not len(pulls[1]):
        return None
    import matplotlib.pyplot as plt

    from sdlrun.figures.trial_plots import png_bytes

    main, curve = pulls
    B = curve["damping_Ns_m"].to_numpy(float)
    red = [_reduction(main.loc["admittance"], row) for _, row in curve.iterrows()]
    fig, ax = plt.subplots(figsize=(6.0, 3.6))
    ax.plot(B, red, "o-", label="sdlrun: admittance vs a high-damping admittance")
    paper = ref.get("table2", {}).get(METRIC.effort_reduction_pct.name, {})
    for col, ls in (("simulation", "--"), ("experiment", ":")):
        if col in paper:
            ax.axhline(float(paper[col]), color="grey", ls=ls, label=f"paper ({col}) {fmt(float(paper[col]))} %")
    ax.axhline(0.0, color="black", lw=0.6)
    ax.set_xlabel("baseline damping $B_d$ (N s/m)")
    ax.set_ylabel("effort reduction (%)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return {"png": png_bytes(fig)}
