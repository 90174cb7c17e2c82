"""The effort study's controllers by name, and the headline's baseline in words with its numbers:
what the study runs and what the report reads (pure Python beside the config)."""

from __future__ import annotations

from sdlrun.choices import EffortBaseline
from sdlrun.experiment.schema import Experiment

__all__ = ["CURVE_MODE", "MODES", "baseline_definition"]

#: the controllers compared, in the order they run: the configured admittance, the named baselines,
#: the stiff servo (a bound)
MODES = ("admittance", *(b.value for b in EffortBaseline))
#: effort.csv's rows of the reduction curve (a high-damping admittance at each curve damping)
CURVE_MODE = "damping_curve"



def baseline_definition(exp: Experiment) -> str:
    """The headline's baseline in words, with its numbers (no free factor)."""
    c, a = exp.effort, exp.controller.admittance
    return {
        "free_drive": f"free drive (M_d {a.M_d}, B_d {a.B_d} N s/m, K_d = 0: hand guiding)",
        "paper_gains": f"the paper's gains (M_d {c.paper_gains.M_d} kg, B_d {c.paper_gains.B_d} N s/m, "
                       f"K_d {c.paper_gains.K_d} N/m)",
        "high_damping": f"a high-damping admittance (B_d = {c.high_damping_B_Ns_m:g} N s/m, M_d and K_d as configured)",
        "stop_and_guide": f"stop-and-guide (stiff for {c.guide_switch_s:g} s, then free drive)",
    }[str(c.baseline)]
