"""The closed-form column of Table II: what the ideal target model gives for each simulated run."""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from sdlrun.core.analysis.metrics import model_prediction
from sdlrun.experiment.settings.dynamics import admittance_gains, force_profile, metric_settings
from sdlrun.metrics.aborted import ABORTED
from sdlrun.rundir.readers import SimRun
from sdlrun.tasks.scoring import log_model_metrics

__all__ = ["closed_form"]


def _finite_mean(values) -> float:
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return float(v.mean()) if v.size else float("nan")


def closed_form(run: SimRun) -> dict:
    """The closed-form column: for each trial, the ideal target model (x_d fixed) driven by the
    force the trial logged as applied, over the same span and scored by the same estimator as
    the trial (:func:`~sdlrun.tasks.scoring.log_model_metrics`); the mean over the trials that ran to
    their end (an aborted one's log stops short of the response). Without such logs, the
    configured absolute pulses over ``sim.max_duration_s``. {} without a pulse. Computed once per run
    and report (kept in ``run.derived``)."""
    if "closed_form" not in run.derived:
        run.derived["closed_form"] = _closed_form(run)
    return run.derived["closed_form"]


def _closed_form(run: SimRun) -> dict:
    exp = run.exp
    gains, settings = admittance_gains(exp), metric_settings(exp)
    # an aborted trial's log stops short of the response: the model over it would time a truncated window
    logs = [log for outcome, log in run.trial_logs if outcome not in ABORTED]
    per_trial = [asdict(m) for m in (log_model_metrics(log, gains, settings) for log in logs) if m]
    if not per_trial:
        if logs or any(p.phase is not None for p in exp.forces):
            return {}
        T = 1.0 / exp.controller.rate_hz
        t = np.arange(0.0, exp.sim.max_duration_s + T / 2, T)
        m = model_prediction(gains, t, force_profile(exp).sample(t), settings)
        return asdict(m) if m is not None else {}
    keys = [k for k, v in per_trial[0].items() if isinstance(v, (int, float)) and not isinstance(v, bool)]
    return {k: _finite_mean([m.get(k, np.nan) for m in per_trial]) for k in keys}
