"""What every task shares: trial seeds, a stage's failure, writing a control log (the trial's
record, :class:`~sdlrun.rundir.trials.TrialResult`, is the run format's)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sdlrun.choices import Outcome
from sdlrun.control.log import ControlLog


def trial_seed(run_seed: int, trial_id: int) -> int:
    """Seed of one trial from the run seed and the trial id only (not from execution order)."""
    return int(np.random.SeedSequence([run_seed, trial_id]).generate_state(1)[0])


def write_log(path, log: ControlLog, fmt="csv"):
    """Write a control log at ``path`` (``.../timeseries.csv``; the suffix follows ``fmt``:
    :mod:`sdlrun.rundir.timeseries`)."""
    from sdlrun.rundir.timeseries import write_log as write

    path = Path(path)
    return write(path.parent, log, fmt, stem=path.stem)



class TrialFailed(Exception):
    """A stage ended the trial with a recorded outcome (never ``success``/``ok``) and a reason."""

    def __init__(self, outcome: Outcome, reason: str):
        super().__init__(reason)
        self.outcome, self.reason = outcome, reason


def pulse_draws(exp, profile) -> dict:
    """The per-trial draws of randomised pulses (metrics columns ``force<i>_magnitude_N``,
    ``force<i>_azimuth_deg`` — the direction's heading in the base's x-y plane — and ``force<i>_start_s``)."""
    out = {}
    for i, (cfg, p) in enumerate(zip(exp.forces, profile.pulses, strict=True)):
        if cfg.randomised:
            out[f"force{i}_magnitude_N"] = p.magnitude_N
            out[f"force{i}_azimuth_deg"] = float(np.degrees(np.arctan2(p.direction[1], p.direction[0])))
            out[f"force{i}_start_s"] = p.start_s
    return out
