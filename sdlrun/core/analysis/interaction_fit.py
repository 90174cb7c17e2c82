"""The identification part of the interaction metrics: the apparent and controller-side fits of one
push, the apparent lag, the damping ratio and the step overshoot, each empty with its reason where
it is undefined (docs/metrics.md, "Identification"; :mod:`sdlrun.core.analysis.identify`,
:mod:`sdlrun.core.analysis.apparent`). numpy only."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from sdlrun.core.analysis.apparent import apparent_lag_s, apparent_lag_se_s, plateau_s, sensing_offset_N
from sdlrun.core.analysis.estimators import deviation_overshoot_pct, log_decrement_zeta
from sdlrun.core.analysis.execution import Execution
from sdlrun.core.analysis.identify import Fit, identify_integral
from sdlrun.core.analysis.segments import piece_starts

if TYPE_CHECKING:
    from sdlrun.core.analysis.metrics import InteractionMetrics, MetricSettings

__all__ = ["PLATEAU_TIME_CONSTANTS", "identification"]

#: the overshoot metric's name: its estimator's (one spelling)
OVERSHOOT = deviation_overshoot_pct.__name__

#: overshoot needs a plateau this many slow time constants long (the transient within e⁻³ ≈ 5 %)
PLATEAU_TIME_CONSTANTS = 3.0
_FIT_FIELDS = (("M", "M_kg", "M_se_kg"), ("B", "B_Ns_m", "B_se_Ns_m"), ("K", "K_N_m", "K_se_N_m"))


def _put_fit(out: InteractionMetrics, prefix: str, fit: Fit) -> None:
    """A fit's values and standard errors into ``out``'s ``<prefix>_*`` fields, with each empty one's reason."""
    for p, value, se in _FIT_FIELDS:
        setattr(out, f"{prefix}_{se}", getattr(fit, se))
        if fit.problem(p):
            out.undefine(f"{prefix}_{value}", fit.problem(p))
        else:
            setattr(out, f"{prefix}_{value}", getattr(fit, value))


def identification(out: InteractionMetrics, e: Execution, *, window: np.ndarray, axis: np.ndarray,
                   settings: MetricSettings, tau_c_s: float) -> None:
    """The apparent and controller-side fits over the window, on the stretch between reference jumps
    that holds the onset (no derivative: :mod:`sdlrun.core.analysis.identify`), the apparent lag, the
    damping ratio (log decrement where it is defined, else the apparent fit's) and the step
    overshoot when the push has a plateau, into ``out`` (docs/metrics.md, "Identification").
    ``window`` (n,) bool: the scoring window; ``axis`` (3,): the force axis u; ``tau_c_s``: the
    target's slow time constant (inf without a spring)."""
    W, u, s, tau_c = window, axis, settings, tau_c_s
    t = e.t
    bounds = np.r_[0, piece_starts(e.xd), t.size]  # the model holds across a segment change, not across a jump
    j = int(np.searchsorted(bounds, int(np.argmax(t >= e.onset)), side="right")) - 1
    k = np.arange(t.size)
    P = W & (k >= bounds[j]) & (k < bounds[j + 1])
    dev_u, Fa_u, Fm_u = e.dev @ u, e.Fa @ u, e.Fm @ u
    # what a person feels: the applied force to the motion, with the sensing offset the loop follows
    # and the push does not carry (the sensor's residual bias and drift) added
    apparent = identify_integral(t[P], (Fa_u + sensing_offset_N(t, Fa_u, Fm_u, e.onset, e.release))[P], dev_u[P])
    # what the loop realises from its own input, with its timing: the motion over [t_k, t_k+1] carries
    # the measured force of t_k+1 (the command holds the end-of-period admittance velocity)
    controller = identify_integral(t[P], Fm_u[P], dev_u[P], force_lead=1)
    _put_fit(out, "apparent", apparent)
    _put_fit(out, "controller", controller)
    out.apparent_lag_ms = 1000 * apparent_lag_s(apparent=apparent, controller=controller)
    out.apparent_lag_se_ms = 1000 * apparent_lag_se_s(apparent=apparent, controller=controller)
    if not math.isfinite(out.apparent_lag_ms):
        out.undefine("apparent_lag_ms", "a mass or the controller-side damping was not identified")
    Wok = W & e.ok
    z_log = log_decrement_zeta(t[Wok], (e.dx_s @ u)[Wok], (e.dv @ u)[Wok], e.release, s.band_floor_m)
    out.damping_ratio_fit = apparent.damping_ratio
    out.damping_ratio, out.damping_ratio_method = (z_log, "log_decrement") if math.isfinite(z_log) \
        else (out.damping_ratio_fit, "fit")
    no_spring = apparent.problem("K").startswith("no stiffness")  # ζ needs a spring, whatever a decrement says
    if no_spring or not math.isfinite(out.damping_ratio):
        order = ("K", "M", "B") if no_spring else ("M", "B", "K")
        why = next((apparent.problem(p) for p in order if apparent.problem(p)), "no fit")
        out.undefine("damping_ratio_fit", why)
        out.undefine("damping_ratio", why)
        out.damping_ratio_method = "n/a"
    plateau = plateau_s(t[W], Fa_u[W])
    if math.isinf(tau_c):
        out.undefine(OVERSHOOT, "no stiffness: a held push has no equilibrium to overshoot")
    elif plateau < PLATEAU_TIME_CONSTANTS * tau_c:
        need = PLATEAU_TIME_CONSTANTS * tau_c
        out.undefine(OVERSHOOT, f"no plateau: the push held within 5 % of its peak for {plateau:.2f} "
                     f"s, less than {PLATEAU_TIME_CONSTANTS:g} slow time constants ({need:.2f} s)")
    else:
        out.deviation_overshoot_pct = deviation_overshoot_pct(dev_u[W], t[W], e.release)
