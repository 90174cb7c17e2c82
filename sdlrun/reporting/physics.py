"""The "paper vs physics" note: where a paper figure cannot follow from the gains it states, under
the condition it was reported for.

Every paper figure in data/paper_reference.yaml carries its condition (push magnitude and duration,
per column; a metric may state its own, e.g. the energy "for a 10 N perturbation"). For each, the
ideal target model of eq10 with the paper's gains is driven by that push (a ramped pulse, 50 ms
ramps) and scored by the same estimator as a trial (:func:`~sdlrun.core.analysis.metrics.model_prediction`).
A figure is flagged when it lies outside ±25 % of that closed-form value; ζ and the peak deviation
get a sentence that says what the gains would have to be for the paper's figure.
"""

from __future__ import annotations

import math
from dataclasses import asdict

import numpy as np

from sdlrun.core.analysis.metrics import model_prediction
from sdlrun.experiment.sections.control import AdmittanceConfig
from sdlrun.experiment.settings import defaults
from sdlrun.experiment.settings.dynamics import admittance_gains, metric_settings
from sdlrun.metrics import METRIC, lookup
from sdlrun.reporting.tables import fmt

__all__ = ["condition_of", "condition_prediction", "paper_vs_physics"]

TOLERANCE = 0.25
COLUMNS = ("simulation", "experiment")
#: the Table II figures compared with the closed form one by one (ζ and the peak deviation get their own sentence)
_KEYS = tuple(m.name for m in (METRIC.recovery_time_s, METRIC.settling_time_s, METRIC.energy_dissipated_J,
                               METRIC.peak_jerk_m_s3, METRIC.force_tracking_rmse_N))
_PEAK, _ZETA = METRIC.max_deviation_cm.name, METRIC.damping_ratio.name
#: the pushes of the closed form: 0.5 s of rest, the pulse, 8 s to settle; 50 ms ramps; 500 Hz
_REST_S, _AFTER_S, _RAMP_S, _T = 0.5, 8.0, 0.05, 0.002


def condition_of(ref: dict, key: str, column: str) -> dict:
    """The condition a paper figure was reported under: the metric's own, else its column's."""
    own = (ref["table2"].get(key, {}).get("conditions") or {}).get(column)
    return own or ref["conditions"][column]


def condition_prediction(gains_cfg: dict, cond: dict) -> dict:
    """Closed form for the paper's gains and one push (force_N for duration_s, along −y)."""
    g = admittance_gains(AdmittanceConfig(M_d=gains_cfg["M_d"], B_d=gains_cfg["B_d"], K_d=gains_cfg["K_d"]))
    D, F0 = float(cond["duration_s"]), float(cond["force_N"])
    t = np.arange(0.0, _REST_S + D + _AFTER_S, _T)
    tau = t - _REST_S
    mag = F0 * np.clip(np.minimum(tau / _RAMP_S, (D - tau) / _RAMP_S), 0.0, 1.0)
    mag[(tau < 0) | (tau >= D)] = 0.0
    F = np.zeros((t.size, 3))
    F[:, 1] = -mag
    return asdict(model_prediction(g, t, F, metric_settings(defaults())))


def paper_vs_physics(ref: dict) -> list[str]:
    """Markdown paragraphs, one per paper column, every number computed here from the reference
    data (gains and conditions) alone."""
    gains, t2 = ref["gains"], ref["table2"]
    M, B, K = (float(gains[k]) for k in ("M_d", "B_d", "K_d"))
    cache: dict[tuple[float, float], dict] = {}

    def model(key: str, col: str) -> tuple[dict, dict]:
        c = condition_of(ref, key, col)
        k = (float(c["force_N"]), float(c["duration_s"]))
        if k not in cache:
            cache[k] = condition_prediction(gains, c)
        return cache[k], c

    notes = []
    for col in COLUMNS:
        base, cond = model(_PEAK, col)
        lines = [f"**Paper, {col}** (M_d = {M:g}, B_d = {B:g}, K_d = {K:g}; {cond['text']}):"]
        z, zp = base[METRIC.damping_ratio_design.name], float(t2[_ZETA][col])
        if z >= 1.0 > zp:
            lines.append(f"- ζ = B/(2√(KM)) = {z:.3f} ≥ 1: the target model is overdamped and cannot show the "
                         f"paper's ζ = {zp:g}; that ζ would need B_d = {2 * zp * math.sqrt(K * M):.1f} N s/m with "
                         f"these M_d, K_d.")
        elif abs(zp / z - 1) > TOLERANCE:
            lines.append(f"- damping ratio: paper {zp:g} vs {z:.3f} = B/(2√(KM)) from the gains (×{zp / z:.2f}).")
        xp = float(t2[_PEAK][col])
        if xp < (1 - TOLERANCE) * base[_PEAK]:
            lines.append(f"- the ideal peak deviation under {fmt(cond['force_N'])} N for {fmt(cond['duration_s'])} s "
                         f"is {base[_PEAK]:.2f} cm (static F/K = {fmt(base['static_deflection_cm'])} "
                         f"cm); the paper's {xp:g} cm would need K_d ≳ F/x = {cond['force_N'] / (xp / 100):.0f} N/m.")
        for key in _KEYS:
            m, c = model(key, col)
            p, v = float(t2[key][col]), m.get(key, math.nan)
            if math.isfinite(v) and v > 0 and abs(p / v - 1) > TOLERANCE:
                metric = lookup(key)
                unit = f" {metric.unit}" if metric.unit else ""
                lines.append(f"- {metric.title.lower()}: paper {p:g}{unit} vs {fmt(v)}{unit} from the gains for "
                             f"{fmt(c['force_N'])} N, {fmt(c['duration_s'])} s (×{p / v:.2f}).")
        if len(lines) == 1:
            lines.append(f"- every checked figure is within ±{100 * TOLERANCE:.0f} % of the closed form.")
        notes.append("\n".join(lines))
    return notes
