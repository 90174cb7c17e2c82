"""``RUN/stability.csv``: one row per point of a sweep of a task that maps stability (``task:
contact``): its parameters, the analytic verdict and margin, the simulated verdict.

Columns: ``point``, ``M_d_kg``, ``K_e_N_m``, ``tau_s`` (the wrist sensor's delay), ``latency_s`` (the
actuation's), ``predicted_stable`` (spectral radius of the sampled loop < 1), ``stable`` (every
trial's ``contact_stable``: no ``unstable`` outcome and a settled contact force), ``margin`` (signed
relative distance to the analytic boundary in K_e), ``spectral_radius``, ``critical_stiffness_N_m``,
``agree``, ``predicted_limiting_phase`` (the phase the analytic verdict fails in), ``contact_verdict``
(stable, settled_late or unstable), ``outcome`` (the trials' outcomes), ``run_dir``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from sdlrun.core.dynamics.contact import normal_axis
from sdlrun.experiment.settings.dynamics import admittance_gains, ft_sensor_spec
from sdlrun.metrics import METRIC
from sdlrun.metrics.table import parse_bools

__all__ = ["COLUMNS", "agreement", "stability_row"]

COLUMNS = ("point", "M_d_kg", "K_e_N_m", "tau_s", "latency_s", METRIC.predicted_stable.name, "stable", "margin",
           "spectral_radius", METRIC.critical_stiffness_N_m.name, "agree", METRIC.predicted_limiting_phase.name,
           METRIC.contact_verdict.name, METRIC.outcome.name, "run_dir")


def stability_row(index: int, exp, metrics: pd.DataFrame, run_dir: str) -> dict:
    """The row of one point from its resolved config and its trials' metrics."""
    nan = float("nan")
    axis = normal_axis(exp.contact.surface)
    g = admittance_gains(exp)
    first = metrics.iloc[0] if len(metrics) else None

    def col(name: str) -> float:
        return nan if first is None or name not in metrics.columns else float(first[name])

    stable = predicted = False
    if len(metrics):
        stable = bool(parse_bools(metrics[METRIC.contact_stable.name]).fillna(False).all())
        predicted = bool(parse_bools(metrics[METRIC.predicted_stable.name]).fillna(False).iloc[0])
    return {
        "point": index, "M_d_kg": float(g.M[axis]), "K_e_N_m": exp.contact.stiffness_N_m,
        "tau_s": ft_sensor_spec(exp).latency_s, "latency_s": exp.controller.latency_s,
        METRIC.predicted_stable.name: predicted, "stable": stable, "margin": col(METRIC.stability_margin.name),
        "spectral_radius": col(METRIC.stability_spectral_radius.name),
        METRIC.critical_stiffness_N_m.name: col(METRIC.critical_stiffness_N_m.name), "agree": predicted == stable,
        METRIC.predicted_limiting_phase.name: _text(metrics, METRIC.predicted_limiting_phase.name),
        METRIC.contact_verdict.name: _text(metrics, METRIC.contact_verdict.name),
        METRIC.outcome.name: "; ".join(sorted(set(map(str, metrics[METRIC.outcome.name])))) if len(metrics) else "",
        "run_dir": run_dir,
    }


def _text(metrics: pd.DataFrame, name: str) -> str:
    """The trials' values of a text column, distinct, '; '-joined ('' without the column or a value)."""
    if name not in metrics.columns:
        return ""
    return "; ".join(sorted({str(v) for v in metrics[name] if isinstance(v, str) and v}))


def agreement(table: pd.DataFrame, min_margin: float = 0.1) -> tuple[int, int]:
    """(agreeing, counted) over the points at least ``min_margin`` from the analytic boundary."""
    far = table[np.abs(table["margin"].astype(float)) >= min_margin]
    return int(far["agree"].astype(bool).sum()), len(far)
