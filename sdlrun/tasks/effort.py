"""Run-level human-effort study: the operator's effort to move the tool a distance d, under the
configured admittance and under named baselines, at equal displacement.

A simulated operator grips the tool with a spring-damper hand whose anchor a(t) walks along the
unit pull direction u at the speed v_h, starting at the tool's rest position x₀:

    a(t) = x₀ + v_h t u,    F(t) = sat_Fmax( k_h (a(t) − x) − b_h (ẋ − v_h u) )

The effort is the mean force along u over the first d of displacement, i.e. the work per metre:

    E = W(d) / d,   W(d) = ∫₀^d F_u dx_u      (N; x_u = (x − x₀)·u, F_u = F·u)

computed from the logged force and displacement (trapezoidal rule in x_u). It depends on the
controller and on v_h, not on how long the person keeps pushing. When a controller cannot be moved
the distance by the hand's force limit (the stiff arm), the pull stops once the hand has been
saturated for GIVE_UP_S, and W(d) is extrapolated from its stiffness: the least-squares fit through
the origin F_u = k x_u over the samples with 0.2 F_max < ‖F‖ < 0.9 F_max (the hand pressing, not yet
saturated), W(d) = k d²/2 (flagged ``extrapolated``; nan when k is not positive).

Controllers (``mode``): ``admittance`` (the configured gains); the compliant baselines
``free_drive`` (hand guiding: the configured M_d, B_d with K_d = 0, a cobot's free-drive mode),
``high_damping`` (the configured admittance with B_d × ``effort.high_damping_factor``, a cautious
setting) and ``stop_and_guide`` (the arm holds stiff for ``effort.guide_switch_s`` after the pull
starts, as a cobot that stops when touched, then switches to hand guiding); and ``stiff``
(admittance off: the position-controlled arm, the joint PID holds the plan; its fitted TCP
stiffness is reported) — a bound, not a fair baseline: an integrating servo's static stiffness is
unbounded, so its extrapolated effort is a property of the simulated hand.
``effort_reduction_pct`` = 100 (1 − E_admittance / E_baseline), ``effort.baseline`` (default
high_damping); the manifest holds the reduction against every mode. Every mode is pulled by the
configured hand and each of ``effort.hands`` (the sweep over hand models); a pull whose hand force
oscillates or bounces (:func:`hand_oscillation`) is flagged in effort.csv (``hand_oscillates``) and
listed in the manifest. ``effort.time_limit_s`` is only a safety cap.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np
import pandas as pd

from sdlrun.choices import EffortBaseline
from sdlrun.control.log import ControlLog
from sdlrun.control.loop import AdmittanceExecutor, SegmentOutcome
from sdlrun.core.analysis.oscillation import OscillationGuard
from sdlrun.core.motion.trajectory import HoldPose
from sdlrun.core.stats import reduction_pct
from sdlrun.experiment.schema import Experiment
from sdlrun.experiment.settings.control import control_settings
from sdlrun.experiment.settings.sim import world_spec
from sdlrun.metrics import METRIC
from sdlrun.robot.model import ArmModel
from sdlrun.rundir.directory import write_csv_atomic
from sdlrun.sim.engines import open_world
from sdlrun.tasks.common import trial_seed, write_log

#: the study's seed is trial_seed(run seed, EFFORT_STREAM): a stream of its own, beyond any trial id
#: (trials.count ≤ 100 000), so adding trials never changes it
EFFORT_STREAM = 1_000_000
#: a hand saturated this long has given up (s)
GIVE_UP_S = 0.5
#: the controllers compared, in the order they run: the configured admittance, the compliant
#: baselines (free drive, a high-damping admittance) and the stiff position servo (a bound)
MODES = ("admittance", *(b.value for b in EffortBaseline))


@dataclass
class PullEffort:
    """The effort of one pull, E = W(d)/d (see the module docstring): reached the distance d, or
    extrapolated from the fitted stiffness k (W = k d²/2) when it did not; J, N, N/m."""

    reached: bool = False
    extrapolated: bool = False
    work_J: float = math.nan
    effort_N: float = math.nan
    stiffness_N_m: float = math.nan


@dataclass
class EffortPull:
    """One row of ``effort.csv``: a mode's pull with one hand (fields in column order)."""

    mode: str
    hand: int
    hand_stiffness_N_m: float
    hand_damping_Ns_m: float
    outcome: str
    reached: bool
    extrapolated: bool
    distance_m: float  # the farthest the tool went along u (m)
    duration_s: float
    work_J: float
    effort_N: float
    mean_force_N: float  # along u
    peak_force_N: float  # ‖F‖
    stiffness_N_m: float
    hand_oscillates: bool
    hand_oscillation: str  # why, or ''


EFFORT_COLUMNS = tuple(f.name for f in fields(EffortPull))


class OperatorHand:
    """The hand's force on the tool (N, base frame) from time and the TCP state the loop passes in,
    and the monitor that ends the pull (distance reached, or the hand saturated for GIVE_UP_S)."""

    def __init__(self, x0_m: np.ndarray, direction: np.ndarray, cfg, t_start_s: float, rate_hz: float,
                 stiffness_N_m: float, damping_Ns_m: float):
        self.x0, self.u, self.cfg, self.t0 = np.asarray(x0_m, float), np.asarray(direction, float), cfg, t_start_s
        self.k_h, self.b_h = float(stiffness_N_m), float(damping_Ns_m)
        self.saturated = 0
        self.give_up = max(1, int(round(GIVE_UP_S * rate_hz)))

    def at(self, t_s: float, p_m: np.ndarray, v_m_s: np.ndarray) -> np.ndarray:
        c = self.cfg
        anchor = self.x0 + c.hand_speed_m_s * max(0.0, t_s - self.t0) * self.u
        f = self.k_h * (anchor - p_m) - self.b_h * (v_m_s - c.hand_speed_m_s * self.u)
        n = float(np.linalg.norm(f))
        self.saturated = self.saturated + 1 if n > c.force_limit_N else 0
        return f * (c.force_limit_N / n) if n > c.force_limit_N else f

    def reached(self, t_s: float, p: np.ndarray, p_d: np.ndarray, f_meas: np.ndarray) -> str | None:
        if (p - self.x0) @ self.u >= self.cfg.pull_distance_m:
            return "pull distance reached"
        return "the hand gave up (saturated)" if self.saturated >= self.give_up else None


def effort_from_log(x_u_m: np.ndarray, F_u_N: np.ndarray, d_m: float, F_max_N: float) -> PullEffort:
    """E = W(d)/d from a pull's displacement and force along u (see the module docstring)."""
    x, F = np.asarray(x_u_m, float), np.asarray(F_u_N, float)
    out = PullEffort()
    if x.size < 2:
        return out
    free = F < 0.9 * F_max_N
    first_sat = int(np.argmin(free)) if not free.all() else x.size
    use = np.arange(x.size) < first_sat
    use &= F > 0.2 * F_max_N
    if use.sum() >= 3 and float(x[use] @ x[use]) > 0:
        out.stiffness_N_m = float(F[use] @ x[use] / (x[use] @ x[use]))
    hit = np.nonzero(x >= d_m)[0]
    if hit.size:
        j = int(hit[0])
        xs = np.append(x[:j], d_m)
        Fs = np.append(F[:j], F[j - 1] + (F[j] - F[j - 1]) * (d_m - x[j - 1]) / (x[j] - x[j - 1]) if j else F[0])
        w = float(np.trapezoid(Fs, xs))
        out.reached, out.work_J, out.effort_N = True, w, w / d_m
    elif out.stiffness_N_m > 0:
        w = 0.5 * out.stiffness_N_m * d_m**2
        out.extrapolated, out.work_J, out.effort_N = True, float(w), float(w / d_m)
    return out


def _settings(exp: Experiment, mode: str):
    """The loop's settings for a mode: the configured ones; without the admittance's spring (free
    drive); with its damping times ``effort.high_damping_factor`` (high damping); without the
    admittance (stiff)."""
    s = control_settings(exp)
    if mode == "stiff":
        return replace(s, admittance_enabled=False)
    if mode in ("free_drive", "stop_and_guide"):  # hand guiding: the same M_d, B_d, K_d = 0 (after the stop)
        return replace(s, gains=replace(s.gains, K=np.zeros(3)))
    if mode == "high_damping":
        return replace(s, gains=replace(s.gains, B=s.gains.B * exp.effort.high_damping_factor))
    return s


def hands(exp: Experiment) -> list[tuple[float, float]]:
    """(stiffness N/m, damping N s/m) of every hand pulled with: the configured one first, then ``effort.hands``."""
    c = exp.effort
    return [(c.hand_stiffness_N_m, c.hand_damping_Ns_m)] + [(h.stiffness_N_m, h.damping_Ns_m) for h in c.hands]


#: a hand that pushes back against its own pull by this share of its peak pull has bounced
BOUNCE_SHARE = 0.2


def hand_oscillation(t_s: np.ndarray, F_N: np.ndarray, u: np.ndarray, exp: Experiment) -> str:
    """Why the hand's force oscillated during a pull, or "": the stability guard's test
    (:class:`~sdlrun.core.analysis.oscillation.OscillationGuard`) over the logged hand force, or a bounce —
    the force along the pull reversing by more than ``BOUNCE_SHARE`` of its peak (a stiff grip
    ringing against the tool's mass: its "effort" is then no steady pull)."""
    g = exp.controller.stability_guard
    guard = OscillationGuard(1.0 / exp.controller.rate_hz, g.amplitude_N, g.min_frequency_hz)
    for t, f in zip(t_s, F_N, strict=True):
        why = guard.update(float(t), f)
        if why:
            return why.removeprefix("unstable: ")
    F_u = np.asarray(F_N, float) @ u
    if F_u.size < 3:
        return ""
    peak, back = float(F_u.max()), float(-F_u.min())
    if peak > 0 and back > BOUNCE_SHARE * peak:
        c = F_u - F_u.mean()
        crossings = int(np.sum(np.sign(c[1:]) != np.sign(c[:-1])))
        freq = crossings / (2.0 * (float(t_s[-1]) - float(t_s[0]))) if t_s[-1] > t_s[0] else float("nan")
        return (f"bounced: the hand's force along the pull swung from {peak:.1f} N to {-back:.1f} N "
                f"(≈ {freq:.1f} Hz)")
    return ""


def pull(exp: Experiment, mode: str, seed: int, hand: int = 0) -> tuple[EffortPull, ControlLog]:
    """One pull with the controller ``mode`` (one of :data:`MODES`) and hand ``hand`` (index into
    :func:`hands`): its effort.csv row and its log."""
    c = exp.effort
    k_h, b_h = hands(exp)[hand]
    ident = (mode, hand, k_h, b_h)
    u = np.asarray(c.direction, float)
    with open_world(world_spec(exp)) as world:
        arm = ArmModel(world.urdf)
        ex = AdmittanceExecutor(world, arm, _settings(exp, mode), seed=seed)
        p0, R0 = arm.fk(np.asarray(exp.robot.start_joints_rad, float))
        reference = HoldPose(p0, R0)
        pre = ex.settle(reference)
        if pre.outcome is not SegmentOutcome.OK:
            nan = float("nan")
            return EffortPull(*ident, pre.outcome, False, False, nan, nan, nan, nan, nan, nan, nan, False, ""), pre.log
        x0 = arm.fk(world.read_arm().q)[0]
        operator = OperatorHand(x0, u, c, ex.t_s, exp.controller.rate_hz, k_h, b_h)
        if mode == "stop_and_guide":  # held stiff until the switch, then guided by hand
            res = ex.run_segment(reference, operator, min(c.guide_switch_s, c.time_limit_s), admittance=False,
                                 monitor=operator.reached)
            logs = [res.log]
            if res.outcome is SegmentOutcome.OK and c.time_limit_s > c.guide_switch_s:
                res = ex.run_segment(reference, operator, c.time_limit_s - c.guide_switch_s, monitor=operator.reached)
                logs.append(res.log)
            log = ControlLog.concat(logs)
        else:
            res = ex.run_segment(reference, operator, c.time_limit_s, monitor=operator.reached)
            log = res.log
    x_u, F_u = (log.x - x0) @ u, log.f_ext @ u
    why = hand_oscillation(log.t_s, log.f_ext, u, exp)
    e = effort_from_log(x_u, F_u, c.pull_distance_m, c.force_limit_N)
    row = EffortPull(*ident, res.outcome, e.reached, e.extrapolated,
                     distance_m=float(x_u.max()) if len(log) else 0.0, duration_s=len(log) / exp.controller.rate_hz,
                     work_J=e.work_J, effort_N=e.effort_N,
                     mean_force_N=float(np.mean(F_u)) if len(log) else float("nan"),
                     peak_force_N=float(np.linalg.norm(log.f_ext, axis=1).max()) if len(log) else 0.0,
                     stiffness_N_m=e.stiffness_N_m, hand_oscillates=bool(why), hand_oscillation=why)
    return row, log


def run_effort_study(exp: Experiment, out_dir: Path) -> dict:
    """Every mode's pull with every hand; writes ``effort.csv`` (one row per mode and hand) and
    ``effort/<mode>_timeseries.csv`` (the configured hand; ``<mode>_hand<i>_timeseries.csv`` for the
    others); returns the run-level figures (manifest): the headline against ``effort.baseline``
    (with the configured hand), the reduction against every other mode, the oscillating pulls."""
    seed = trial_seed(exp.seed, EFFORT_STREAM)
    rows, main = [], {}
    for h in range(len(hands(exp))):
        for mode in MODES:
            row, log = pull(exp, mode, seed, h)
            rows.append(row)
            if h == 0:
                main[mode] = row
            write_log(out_dir / "effort" / (f"{mode}_timeseries.csv" if h == 0 else f"{mode}_hand{h}_timeseries.csv"),
                      log)
    write_csv_atomic(out_dir / "effort.csv", pd.DataFrame([asdict(r) for r in rows], columns=list(EFFORT_COLUMNS)))
    e = {m: main[m].effort_N for m in MODES}
    base = str(exp.effort.baseline)
    out = {f"effort_{m}_N": e[m] for m in MODES}
    out["effort_baseline"] = base
    out[METRIC.effort_reduction_pct.name] = reduction_pct(e["admittance"], e[base])
    for m in MODES[1:]:
        out[f"effort_reduction_vs_{m}_pct"] = reduction_pct(e["admittance"], e[m])
    out["stiff_stiffness_N_m"] = main["stiff"].stiffness_N_m
    out["stiff_extrapolated"] = bool(main["stiff"].extrapolated)
    out["oscillating_pulls"] = [f"{r.mode} with hand {r.hand} ({r.hand_stiffness_N_m:g} N/m): {r.hand_oscillation}"
                                for r in rows if r.hand_oscillates]
    return out

