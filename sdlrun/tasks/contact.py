"""``task: contact``: the tool presses a compliant surface under admittance, is pushed, and retracts.

Per trial: the world with the compliant surface (:mod:`sdlrun.sim.bullet.surface`) ``gap_m`` from
the ball probe, settle and tare in free space, then three segments with the admittance live:
``approach`` (min-jerk to the reference ``depth_m`` beyond the surface), ``press`` (hold it; pushes
tied to ``phase: press`` count from its start) and ``retract`` (min-jerk back). The measured force
is the simulated wrist F/T reading through the loop's sensor model, compensation and filter; the
engine's own normal force is recorded beside it. The metrics row holds the contact metrics
(:mod:`sdlrun.core.dynamics.contact`), their closed form, and the analytic stability verdict of the sampled
loop (:mod:`sdlrun.core.stability.contact_stability`) beside the simulated one (no ``unstable`` outcome).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from sdlrun.choices import ForcePhase, Outcome
from sdlrun.control.log import ControlLog, Phase
from sdlrun.control.loop import AdmittanceExecutor, SegmentOutcome
from sdlrun.core.analysis.oscillation import BounceGuard
from sdlrun.core.dynamics.contact import (
    DECAY_BLOCK_S,
    DECAYING_SHARE,
    IMPACT_SKIP_S,
    ContactMetrics,
    closed_form_contact_force_N,
    contact_geometry,
    contact_metrics,
    normal_axis,
    oscillation_decay,
    settled_band_N,
)
from sdlrun.core.motion.trajectory import MinJerkLine
from sdlrun.core.stability.contact_stability import analyse
from sdlrun.experiment.schema import Experiment
from sdlrun.experiment.settings.control import control_settings
from sdlrun.experiment.settings.dynamics import contact_loop, force_profile, ft_sensor_spec
from sdlrun.experiment.settings.sim import surface_spec, world_spec
from sdlrun.metrics import METRIC
from sdlrun.robot.model import ArmModel
from sdlrun.rundir.trials import TrialResult
from sdlrun.sim.engines import open_world
from sdlrun.sim.protocol import WorldLike
from sdlrun.tasks.common import pulse_draws, write_log

__all__ = ["arm_mass_along_kg", "run_contact_trial"]

_FAILED = {SegmentOutcome.PROTECTIVE_STOP: Outcome.PROTECTIVE_STOP, SegmentOutcome.UNSTABLE: Outcome.UNSTABLE,
           SegmentOutcome.ERROR: Outcome.ERROR}


def arm_mass_along_kg(arm: ArmModel, q: np.ndarray, n_B: np.ndarray) -> float:
    """The arm's operational-space mass along the unit direction n (base frame) at q:
    m_a = 1 / (nᵀ (J M⁻¹ Jᵀ)_vv n), J the TCP Jacobian (6×6), M the joint-space inertia (kg)."""
    kin = arm.state(np.asarray(q, float), np.zeros(6))
    mobility = kin.J_tcp @ np.linalg.solve(kin.M, kin.J_tcp.T)
    return float(1.0 / (n_B @ mobility[:3, :3] @ n_B))


#: bounces during the press that make a contact limit cycle (BounceGuard)
MAX_BOUNCES = 3


@dataclass
class ContactRecord:
    """The metrics row of a contact trial, in ``metrics.csv`` order: the contact metrics, their
    closed form, the simulated verdict (settled; stable: settled and no ``unstable`` outcome) beside
    the analytic one of the sampled loop, the masses the loop model used, the per-trial pulse draws,
    the control periods run. Each field is a metric of :mod:`sdlrun.metrics.definitions`."""

    contact: ContactMetrics
    contact_force_closed_form_N: float
    contact_settled: bool
    contact_verdict: str
    contact_decay_time_s: float
    contact_stable: bool
    predicted_stable: bool
    predicted_limiting_phase: str
    stability_margin: float
    stability_spectral_radius: float
    free_space_spectral_radius: float
    critical_stiffness_N_m: float
    arm_mass_normal_kg: float
    sensor_mass_kg: float
    pulse_draws: dict = field(default_factory=dict)  # force<i>_magnitude_N, ... (randomised pulses)
    steps: int = 0

    def row(self) -> dict:
        out = self.contact.row()
        out.update({f.name: getattr(self, f.name) for f in fields(self)
                    if f.name not in ("contact", "pulse_draws", "steps")})
        out.update(self.pulse_draws)
        out[METRIC.steps.name] = self.steps
        return out


class _ContactMonitor:
    """A segment monitor: records the engine's normal force after every control period and, when
    given a :class:`BounceGuard`, ends the segment on a contact limit cycle."""

    def __init__(self, world: WorldLike, normal_B: np.ndarray, bounce: BounceGuard | None):
        self.world, self.n, self.bounce = world, normal_B, bounce
        self.values = [world.surface_force_N()]
        self.unstable = False

    def __call__(self, t_s, x, x_d, f_meas) -> str | None:
        self.values.append(self.world.surface_force_N())
        why = None if self.bounce is None else self.bounce.update(t_s, float(f_meas @ self.n))
        self.unstable = why is not None
        return why


def run_contact_trial(exp: Experiment, trial: int, seed: int, trial_dir: Path, plots: bool = True) -> TrialResult:
    t0 = time.perf_counter()
    c = exp.contact
    with open_world(world_spec(exp)) as world:
        arm = ArmModel(world.urdf)
        q0 = np.asarray(exp.robot.start_joints_rad, float)
        p0, R0 = arm.fk(q0)
        geo = contact_geometry(p0, c.surface, c.gap_m, c.depth_m, c.probe_radius_m)
        world.add_surface(surface_spec(exp, geo))
        settings = control_settings(exp)
        forces = force_profile(exp, seed)
        executor = AdmittanceExecutor(world, arm, settings, seed=seed)
        executor.start_deadline(exp.sim.trial_timeout_s)
        start = MinJerkLine(p0, R0, np.zeros(3), 0.0, 1.0)  # settle here: the reference is sampled as it runs
        approach = MinJerkLine(p0, R0, geo.reference_B_m - p0, 0.0, c.approach_s)
        press = MinJerkLine(geo.reference_B_m, R0, np.zeros(3), 0.0, 1.0)
        retract = MinJerkLine(geo.reference_B_m, R0, p0 - geo.reference_B_m, 0.0, c.retract_s)
        t_build = time.perf_counter() - t0
        res = executor.settle(start)
        logs, engine, outcome, reason = [], [], Outcome.OK, "completed"
        if res.outcome is not SegmentOutcome.OK:
            outcome, reason = _FAILED[res.outcome], res.reason
        else:
            segments = ((approach, c.approach_s, Phase.APPROACH, None),
                        (press, c.press_s, Phase.PRESS, ForcePhase.PRESS),
                        (retract, c.retract_s, Phase.RETRACT, ForcePhase.RETRACT))
            res, outcome, reason, logs, engine = _press(exp, executor, world, geo, forces, segments)
        q_contact = res.log.q[-1] if len(res.log) else q0
        m_a = arm_mass_along_kg(arm, q_contact, geo.normal_B)
        m_free = tuple(arm_mass_along_kg(arm, q0, e) for e in np.eye(3))  # the approach, per base axis
    t_exec = time.perf_counter() - t0 - t_build
    log = ControlLog.concat(logs) if logs else ControlLog.zeros(0)
    f_engine = np.concatenate(engine) if engine else np.zeros(0)
    write_log(trial_dir / "timeseries.csv", log, exp.output.timeseries_format)
    record = _record(exp, log, f_engine, geo, (m_a, arm.distal_mass_kg, m_free), outcome, forces)
    if record.contact_verdict == UNSTABLE and outcome is Outcome.OK:  # the verdict and the outcome agree
        outcome = Outcome.UNSTABLE
        reason = (f"unstable: the contact force kept oscillating above the settled band through the steady window "
                  f"(spread {record.contact.contact_force_spread_N:.1f} N), not stopped by the guard")
    record.pulse_draws, record.steps = pulse_draws(exp, forces), len(log)
    if plots and len(log) > 1:
        from sdlrun.figures.trial_plots import contact_plot, force_plot

        force_plot(log.t_s, log.f_ext, log.f_meas, trial_dir / "force.png", log.phase)
        contact_plot(log.t_s, log.f_meas @ geo.normal_B, f_engine, record.contact_force_closed_form_N,
                     (geo.surface_point_B_m - log.x) @ geo.normal_B + c.probe_radius_m, trial_dir / "contact.png",
                     log.phase)
    sim_s = len(log) / settings.rate_hz
    timing = {"build_s": t_build, "execute_s": t_exec, "real_time_factor": sim_s / t_exec if t_exec > 0 else None}
    return TrialResult(trial, seed, outcome, reason, record.row(), timing)


def _press(exp: Experiment, executor: AdmittanceExecutor, world: WorldLike, geo, forces, segments):
    """Run the approach, press and retract segments (reference, duration, phase, the force phase its
    pulses are tied to) until one ends otherwise than OK: (the last segment's result, outcome,
    reason, each segment's log, each segment's engine normal force (N)). The bounce guard watches
    the press when the stability guard is on."""
    logs, engine = [], []
    guard_cfg = exp.controller.stability_guard
    bounce = BounceGuard(guard_cfg.amplitude_N, exp.metrics.force_threshold_N, MAX_BOUNCES) \
        if guard_cfg.enabled else None
    res = None
    for ref, dur, phase, tie in segments:
        if tie is not None:
            forces.start_phase(tie, executor.t_s)
        monitor = _ContactMonitor(world, geo.normal_B, bounce if phase is Phase.PRESS else None)
        res = executor.run_segment(ref, forces, dur, monitor=monitor, phase=phase, stop_N=exp.contact.stop_N)
        logs.append(res.log)
        engine.append(np.asarray(monitor.values[:len(res.log)]))
        if monitor.unstable:
            return res, Outcome.UNSTABLE, f"{res.reason} ({phase.name.lower()})", logs, engine
        if res.outcome is not SegmentOutcome.OK:
            return res, _FAILED[res.outcome], res.reason, logs, engine
    return res, Outcome.OK, "completed", logs, engine


def _record(exp: Experiment, log: ControlLog, f_engine: np.ndarray, geo, masses_kg: tuple, outcome: Outcome,
            forces) -> ContactRecord:
    """The trial's record; ``masses_kg`` = (the arm's mass along the normal, the mass beyond the
    sensor, the arm's masses along x, y, z at the start: the free-space loops). The steady window
    ends at the press's end or at the first push felt after the press started, whichever comes
    first."""
    c, m = exp.contact, exp.metrics
    m_a, m_s, m_free = masses_kg
    loop = contact_loop(exp, normal_axis(c.surface), m_a, m_s)
    verdict = analyse(loop, free_space=tuple(contact_loop(exp, i, m, m_s) for i, m in enumerate(m_free)))
    closed = closed_form_contact_force_N(loop.K_d, c.stiffness_N_m, c.depth_m)
    press_start = c.approach_s
    onsets = [forces.onset_s(p) for p in forces.pulses]
    end = min([press_start + c.press_s] + [t for t in onsets if t is not None and t > press_start])
    window = (end - c.steady_window_s, end)
    f_n = log.f_meas @ geo.normal_B if len(log) else np.zeros(0)
    cm = contact_metrics(log.t_s, f_n, f_engine, approach_start_s=0.0, window=window, closed_form_N=closed,
                         threshold_N=m.force_threshold_N, band_share=m.settling_band,
                         noise_sigmas=m.noise_band_sigmas, band_floor_N=0.05)
    noise = float(np.abs(np.asarray(ft_sensor_spec(exp).noise_std_N, float) @ geo.normal_B))
    band = settled_band_N(closed, noise)
    settled = bool(cm.contact_force_spread_N <= band)  # nan (no window) is not settled
    first_contact = cm.time_to_contact_s if np.isfinite(cm.time_to_contact_s) else press_start  # approach starts at 0
    verdict_sim, decay_s = _simulated_verdict(log.t_s, f_n, outcome, settled, start_s=first_contact + IMPACT_SKIP_S,
                                              end_s=end, band_N=band)
    return ContactRecord(cm, closed, settled, verdict_sim, decay_s, verdict_sim != UNSTABLE, verdict.stable,
                         verdict.limiting_phase, verdict.margin, verdict.spectral_radius,
                         verdict.free_space_spectral_radius, verdict.critical_stiffness_N_m, m_a, m_s)


#: the simulated verdicts (metric contact_verdict)
STABLE, SETTLED_LATE, UNSTABLE = "stable", "settled_late", "unstable"


def _simulated_verdict(t_s, f_n, outcome: Outcome, settled: bool, *, start_s: float, end_s: float, band_N: float
                       ) -> tuple[str, float]:
    """(the simulated verdict, the decay time 1/λ of the contact force's oscillation, s): ``unstable``
    when the guard ended the trial, or when the force has not settled and its oscillation, still
    above the settled band at the window's end, is not decaying (its fitted envelope, from
    IMPACT_SKIP_S after the first contact, kept more than DECAYING_SHARE over the press: sustained
    or growing); ``settled_late`` when it has not settled but decays; else ``stable``."""
    lam, ratio = oscillation_decay(t_s, f_n, start_s=start_s, end_s=end_s)
    decay_s = 1.0 / lam if np.isfinite(lam) and lam > 0 else float("nan")
    if outcome is Outcome.UNSTABLE:
        return UNSTABLE, decay_s
    if settled:
        return STABLE, decay_s
    last = np.asarray(t_s) >= end_s - DECAY_BLOCK_S
    env_end = float(np.ptp(np.asarray(f_n)[last])) if last.any() else float("nan")
    sustained = env_end > band_N and not (np.isfinite(ratio) and ratio < DECAYING_SHARE)
    return (UNSTABLE if sustained else SETTLED_LATE), decay_s
