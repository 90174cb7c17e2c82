"""Scoring a control log, for a trial and for the report alike (numpy only, no simulator).

Both score the same samples: the contiguous span of the rows where the admittance is live
(:data:`~sdlrun.control.log.INTERACTION_PHASES`).
"""

from __future__ import annotations

import numpy as np

from sdlrun.control.log import INTERACTION_PHASES, ControlLog
from sdlrun.core.analysis.metrics import (
    ClosedForm,
    InteractionMetrics,
    MetricSettings,
    interaction_metrics,
    model_prediction,
)
from sdlrun.core.detection_metrics import detection_summary
from sdlrun.metrics import METRIC
from sdlrun.metrics.table import parse_bools

__all__ = ["frames_summary", "interaction_span", "log_interaction_metrics", "log_model_metrics"]


def interaction_span(log: ControlLog) -> slice:
    """The rows from the first to the last interaction-phase row."""
    idx = np.nonzero(log.in_phases(INTERACTION_PHASES))[0]
    return slice(int(idx[0]), int(idx[-1]) + 1) if idx.size else slice(0, 0)


def log_interaction_metrics(log: ControlLog, gains, settings: MetricSettings) -> InteractionMetrics:
    """The Table II per-trial metrics of a log (:func:`~sdlrun.core.analysis.metrics.interaction_metrics`)."""
    phase = log.phase
    breaks = np.r_[False, phase[1:] != phase[:-1]]  # a segment of another phase starts
    return interaction_metrics(log.t_s, log.x, log.x_d, log.f_ext, log.f_meas, gains, settings,
                               mask=log.in_phases(INTERACTION_PHASES), breaks=breaks, xcmd_m=log.x_cmd)


def _bools(values) -> np.ndarray:
    return parse_bools(values).fillna(False).to_numpy(bool)


def _floats(values) -> np.ndarray:
    out = []
    for v in values:
        try:
            out.append(float(v))
        except (TypeError, ValueError):
            out.append(np.nan)
    return np.asarray(out, float)


def frames_summary(frames) -> dict:
    """:func:`~sdlrun.core.detection_metrics.detection_summary` of a frames.csv table (a mapping of
    columns: ``object_present, detected, correct, pos_error_cm, rot_error_deg, latency_ms`` and, where
    some frames have no true pose, ``judged``)."""
    judged = _bools(frames["judged"]) if "judged" in frames else None
    return detection_summary(_bools(frames["object_present"]), _bools(frames["detected"]), _bools(frames["correct"]),
                             _floats(frames["pos_error_cm"]), _floats(frames[METRIC.rot_error_deg.name]),
                             _floats(frames["latency_ms"]), judged)


def log_model_metrics(log: ControlLog, gains, settings: MetricSettings) -> ClosedForm | None:
    """The closed-form counterpart for the same trial: the ideal target model driven by the force
    the trial logged as applied over the same span, scored by the same estimator
    (:func:`~sdlrun.core.analysis.metrics.model_prediction`); None without a pulse."""
    span = interaction_span(log)
    if span.stop - span.start < 3:
        return None
    return model_prediction(gains, log.t_s[span], log.f_ext[span], settings)
