"""The physics checks across sections, before anything runs: the physics rate is a whole multiple of
the control rate; the discrete admittance loop is stable at the control rate (eq14 and the sampled
loop's eigenvalues: :func:`sdlrun.core.dynamics.admittance.check_discrete_stability`), also against
the virtual wall (M_d, B_d + B_w, K_d + K_w); the joint velocity loop is stable with the actuation
latency (:func:`sdlrun.core.stability.joint_loop.joint_loop_radius` < 1). Each problem is a
:class:`~sdlrun.experiment.sections.base.LocatedError` on the field to change.
"""

from __future__ import annotations

from sdlrun.choices import ControlMode
from sdlrun.core.dynamics.admittance import AdmittanceGains, check_discrete_stability
from sdlrun.core.stability.joint_loop import joint_loop_radius
from sdlrun.experiment.sections.base import LocatedError

__all__ = ["physics_checks"]


def physics_checks(exp) -> None:
    """Raise a LocatedError for the first physics problem of an experiment (its sections validated)."""
    steps = 1.0 / (exp.sim.dt_s * exp.controller.rate_hz)
    if steps < 1.0 - 1e-9 or abs(steps - round(steps)) > 1e-6:
        raise LocatedError(
            ("sim", "dt_s"),
            f"physics rate 1/sim.dt_s = {1 / exp.sim.dt_s:g} Hz must be an integer multiple of "
            f"controller.rate_hz = {exp.controller.rate_hz:g} Hz"
        )
    ok, why = check_discrete_stability(
        exp.controller.admittance.gains(),
        1.0 / exp.controller.rate_hz,
        exp.controller.admittance.discretisation,
        exp.controller.task_gain_1_s,
    )
    if not ok:
        raise LocatedError(("controller", "rate_hz"), why)
    vw = exp.controller.virtual_wall
    if vw.step_m > vw.range_m:
        raise LocatedError(("controller", "virtual_wall", "step_m"), f"step_m = {vw.step_m:g} m exceeds range_m = "
                           f"{vw.range_m:g} m (the bounds are searched in steps up to the range)")
    if vw.enabled:  # in contact with the wall the target is M_d, B_d + B_w, K_d + K_w
        g = exp.controller.admittance.gains()
        walled = AdmittanceGains(g.M, g.B + vw.damping_Ns_m, g.K + vw.stiffness_N_m)
        ok, why = check_discrete_stability(walled, 1.0 / exp.controller.rate_hz,
                                           exp.controller.admittance.discretisation)
        if not ok:
            raise LocatedError(("controller", "virtual_wall", "stiffness_N_m"), f"against the wall: {why}")
    c = exp.controller
    T = 1.0 / c.rate_hz
    delay = int(round(c.latency_s * c.rate_hz))
    if c.mode is ControlMode.PID:
        rho = joint_loop_radius(c.pid.kp, c.pid.ki, T, delay)
        if rho >= 1.0:
            raise LocatedError(("controller", "pid", "kp"), (
                f"the joint velocity loop is unstable at {c.rate_hz:g} Hz with {delay} control period(s) of "
                f"actuation latency (spectral radius {rho:.3f} >= 1; kp*T = {c.pid.kp * T:.2f}): lower kp and ki, "
                "raise rate_hz or reduce controller.latency_s"))
