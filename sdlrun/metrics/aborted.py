"""No timing of an aborted execution, and no infinite value anywhere. A trial that ended
``unstable``, in a protective stop or in an error never completed the response its settling,
recovery and steady-contact times describe, so its record leaves them empty and says why in
``undefined_metrics`` (whatever its log happened to give before the stop); an infinite number is
emptied the same way (:func:`finite_only`). Pure Python."""

from __future__ import annotations

import math

from sdlrun.choices import Outcome
from sdlrun.metrics import METRIC
from sdlrun.metrics.table import parse_list

__all__ = ["ABORTED", "RESPONSE_TIMINGS", "finite_only", "void_aborted"]

#: the outcomes of an execution that did not run to its end
ABORTED = frozenset({Outcome.UNSTABLE, Outcome.PROTECTIVE_STOP, Outcome.ERROR})
#: the times of a response's events after the push: defined only for a completed execution
RESPONSE_TIMINGS = (METRIC.settling_time_s, METRIC.recovery_time_s, METRIC.time_to_steady_contact_s)


def void_aborted(metrics: dict, outcome: str) -> dict:
    """``metrics`` with every response timing it holds emptied (nan) when ``outcome`` is aborted, each
    with its reason in ``undefined_metrics`` (once); unchanged otherwise."""
    if Outcome(outcome) not in ABORTED:
        return metrics
    present = [m for m in RESPONSE_TIMINGS if m.name in metrics]
    if not present:
        return metrics
    out = dict(metrics)
    notes = parse_list(out.get(METRIC.undefined_metrics.name))
    for m in present:
        out[m.name] = math.nan
        notes = [n for n in notes if not n.startswith(f"{m.name}: ")]
        notes.append(f"{m.name}: {outcome} trial (an aborted execution has no response time)")
    out[METRIC.undefined_metrics.name] = notes
    return out


def finite_only(metrics: dict) -> dict:
    """``metrics`` with every infinite number emptied (nan) and said in ``undefined_metrics``: no
    metric is ever written as ``inf`` (a division by a zero the estimator did not foresee is a
    value that does not exist, not an infinitely large one); unchanged when all are finite."""
    bad = [k for k, v in metrics.items() if isinstance(v, float) and math.isinf(v)]
    if not bad:
        return metrics
    out = dict(metrics)
    notes = parse_list(out.get(METRIC.undefined_metrics.name))
    for k in bad:
        out[k] = math.nan
        notes.append(f"{k}: infinite (a division by zero: no value)")
    out[METRIC.undefined_metrics.name] = notes
    return out
