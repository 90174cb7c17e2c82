"""The "paper vs physics" note: where a paper figure cannot follow from the gains it states.

For each distinct (gains, force profile) among the runs, the ideal target model of eq10 gives the
damping ratio ζ = B/(2√(KM)), the static deflection F/K, the peak deviation, recovery and
settling times and the dissipated energy for the configured pulses. A paper figure is flagged when
it lies outside ±25 % of that closed-form value; ζ and the peak deviation get a sentence that
says what the gains would have to be for the paper's figure.
"""

from __future__ import annotations

import math

from sdlrun.report.runs import SimRun
from sdlrun.report.tables import fmt

__all__ = ["paper_vs_physics"]

TOLERANCE = 0.25
_KEYS = ("damping_ratio", "max_deviation_cm", "recovery_time_s", "settling_time_s", "energy_dissipated_J",
         "peak_jerk_m_s3")


def _gains_text(exp) -> str:
    a = exp.controller.admittance
    return f"M_d = {a.M_d}, B_d = {a.B_d}, K_d = {a.K_d}"


def _pulse_text(exp) -> str:
    return "; ".join(f"{p.magnitude_N:g} N along {tuple(round(c, 3) + 0.0 for c in p.direction)} "
                     f"for {p.duration_s:g} s ({p.shape})" for p in exp.forces)


def paper_vs_physics(sims: list[SimRun], ref: dict) -> list[str]:
    """Markdown paragraphs (one per distinct config), every number computed here."""
    seen: set[str] = set()
    notes: list[str] = []
    t2 = ref["table2"]
    for run in sims:
        key = _gains_text(run.exp) + "|" + _pulse_text(run.exp)
        if key in seen or not run.exp.forces:
            continue
        seen.add(key)
        m = run.model
        if not m:
            continue
        lines = [f"**{run.exp.name}** ({_gains_text(run.exp)}; {_pulse_text(run.exp)}):"]
        z = m["damping_ratio"]
        generic = list(_KEYS[2:]) if z >= 1.0 else ["damping_ratio", *_KEYS[2:]]
        for col in ("simulation", "experiment"):
            zp = float(t2["damping_ratio"][col])
            if z >= 1.0 > zp:
                a = run.exp.controller.admittance
                b_needed = 2 * zp * math.sqrt(_s(a.K_d) * _s(a.M_d))
                lines.append(f"- ζ = B/(2√(KM)) = {z:.3f} ≥ 1: the target model is overdamped and cannot show the "
                             f"paper's ζ = {zp:g} ({col}); that ζ would need B_d = {b_needed:.1f} "
                             f"N s/m with these M_d, K_d.")
        fmax = max(p.magnitude_N for p in run.exp.forces)
        for col in ("simulation", "experiment"):
            xp = float(t2["max_deviation_cm"][col])
            if xp < (1 - TOLERANCE) * m["max_deviation_cm"]:
                lines.append(f"- the ideal peak deviation is {m['max_deviation_cm']:.2f} cm (static F/K = "
                             f"{fmt(m['static_deflection_cm'])} cm); the paper's {xp:g} cm ({col}) would need "
                             f"K_d ≳ F/x = {fmax / (xp / 100):.0f} N/m.")
        for k in generic:
            for col in ("simulation", "experiment"):
                p = float(t2[k][col])
                v = m.get(k, math.nan)
                if math.isfinite(v) and v > 0 and abs(p / v - 1) > TOLERANCE:
                    unit = f" {t2[k]['unit']}" if t2[k]["unit"] else ""
                    lines.append(f"- {t2[k]['label'].lower()}: paper {p:g}{unit} ({col}) vs "
                                 f"{fmt(v)}{unit} from the gains (×{p / v:.2f}).")
        if len(lines) == 1:
            lines.append(f"- every checked figure is within ±{100 * TOLERANCE:.0f} % of the closed form.")
        notes.append("\n".join(lines))
    return notes


def _s(v) -> float:
    """A diagonal gain as one number (first axis when given per axis)."""
    return float(v[0]) if isinstance(v, tuple) else float(v)
