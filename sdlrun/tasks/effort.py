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

Controllers (``mode``): ``admittance`` (the configured gains), ``stiff`` (admittance off: the
position-controlled arm, the joint PID holds the plan; its fitted TCP stiffness is reported),
``free_drive`` (hand guiding: the configured M_d, B_d with K_d = 0, a cobot's free-drive mode).
``effort_reduction_pct`` = 100 (1 − E_admittance / E_stiff); the same against ``free_drive``.
``effort.time_limit_s`` is only a safety cap.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from sdlrun.control.log import ControlLog
from sdlrun.control.loop import AdmittanceExecutor, SegmentOutcome
from sdlrun.core.stats import reduction_pct
from sdlrun.core.trajectory import HoldPose
from sdlrun.experiment.schema import Experiment
from sdlrun.experiment.settings.control import control_settings
from sdlrun.experiment.settings.sim import world_spec
from sdlrun.metrics import METRIC
from sdlrun.robot.model import ArmModel
from sdlrun.rundir.directory import write_csv_atomic
from sdlrun.sim.world import World
from sdlrun.tasks.common import trial_seed, write_log

#: the study's seed is trial_seed(run seed, EFFORT_STREAM): a stream of its own, beyond any trial id
#: (trials.count ≤ 100 000), so adding trials never changes it
EFFORT_STREAM = 1_000_000
#: a hand saturated this long has given up (s)
GIVE_UP_S = 0.5
#: the controllers compared, in the order they run
MODES = ("admittance", "stiff", "free_drive")
EFFORT_COLUMNS = ("mode", "outcome", "reached", "extrapolated", "distance_m", "duration_s", "work_J", "effort_N",
                  "peak_force_N", "stiffness_N_m")


class OperatorHand:
    """The hand's force on the tool (N, base frame) from time and the TCP state the loop passes in,
    and the monitor that ends the pull (distance reached, or the hand saturated for GIVE_UP_S)."""

    def __init__(self, x0_m: np.ndarray, direction: np.ndarray, cfg, t_start_s: float, rate_hz: float):
        self.x0, self.u, self.cfg, self.t0 = np.asarray(x0_m, float), np.asarray(direction, float), cfg, t_start_s
        self.saturated = 0
        self.give_up = max(1, int(round(GIVE_UP_S * rate_hz)))

    def at(self, t_s: float, p_m: np.ndarray, v_m_s: np.ndarray) -> np.ndarray:
        c = self.cfg
        anchor = self.x0 + c.hand_speed_m_s * max(0.0, t_s - self.t0) * self.u
        f = c.hand_stiffness_N_m * (anchor - p_m) - c.hand_damping_Ns_m * (v_m_s - c.hand_speed_m_s * self.u)
        n = float(np.linalg.norm(f))
        self.saturated = self.saturated + 1 if n > c.force_limit_N else 0
        return f * (c.force_limit_N / n) if n > c.force_limit_N else f

    def reached(self, t_s: float, p: np.ndarray, p_d: np.ndarray, f_meas: np.ndarray) -> str | None:
        if (p - self.x0) @ self.u >= self.cfg.pull_distance_m:
            return "pull distance reached"
        return "the hand gave up (saturated)" if self.saturated >= self.give_up else None


def effort_from_log(x_u_m: np.ndarray, F_u_N: np.ndarray, d_m: float, F_max_N: float) -> dict:
    """E = W(d)/d from a pull's displacement and force along u (see the module docstring)."""
    x, F = np.asarray(x_u_m, float), np.asarray(F_u_N, float)
    out = {"reached": False, "extrapolated": False, "work_J": np.nan, "effort_N": np.nan, "stiffness_N_m": np.nan}
    if x.size < 2:
        return out
    free = F < 0.9 * F_max_N
    first_sat = int(np.argmin(free)) if not free.all() else x.size
    use = np.arange(x.size) < first_sat
    use &= F > 0.2 * F_max_N
    if use.sum() >= 3 and float(x[use] @ x[use]) > 0:
        k = float(F[use] @ x[use] / (x[use] @ x[use]))
        out["stiffness_N_m"] = k
    hit = np.nonzero(x >= d_m)[0]
    if hit.size:
        j = int(hit[0])
        xs = np.append(x[:j], d_m)
        Fs = np.append(F[:j], F[j - 1] + (F[j] - F[j - 1]) * (d_m - x[j - 1]) / (x[j] - x[j - 1]) if j else F[0])
        w = float(np.trapezoid(Fs, xs))
        out.update(reached=True, work_J=w, effort_N=w / d_m)
    elif out["stiffness_N_m"] > 0:
        w = 0.5 * out["stiffness_N_m"] * d_m**2
        out.update(extrapolated=True, work_J=float(w), effort_N=float(w / d_m))
    return out


def _settings(exp: Experiment, mode: str):
    """The loop's settings for a mode: the configured ones, without the admittance (stiff), or
    without the admittance's spring (free drive)."""
    s = control_settings(exp)
    if mode == "stiff":
        return replace(s, admittance_enabled=False)
    if mode == "free_drive":
        return replace(s, gains=replace(s.gains, K=np.zeros(3)))  # free drive: the same M_d, B_d, K_d = 0
    return s


def pull(exp: Experiment, mode: str, seed: int) -> tuple[dict, ControlLog]:
    """One pull with the controller ``mode`` (one of :data:`MODES`): its effort.csv row and its log."""
    c = exp.effort
    u = np.asarray(c.direction, float)
    with World(world_spec(exp)) as world:
        arm = ArmModel(world.urdf)
        ex = AdmittanceExecutor(world, arm, _settings(exp, mode), seed=seed)
        p0, R0 = arm.fk(np.asarray(exp.robot.start_joints_rad, float))
        reference = HoldPose(p0, R0)
        pre = ex.settle(reference)
        if pre.outcome is not SegmentOutcome.OK:
            row = dict.fromkeys(EFFORT_COLUMNS, float("nan"))
            row.update(mode=mode, outcome=pre.outcome, reached=False, extrapolated=False)
            return row, pre.log
        x0 = arm.fk(world.read_arm().q)[0]
        hand = OperatorHand(x0, u, c, ex.t_s, exp.controller.rate_hz)
        res = ex.run_segment(reference, hand, c.time_limit_s, monitor=hand.reached)
    log = res.log
    x_u, F_u = (log.x - x0) @ u, log.f_ext @ u
    row = {"mode": mode, "outcome": res.outcome, "distance_m": float(x_u.max()) if len(log) else 0.0,
           "duration_s": len(log) / exp.controller.rate_hz,
           "peak_force_N": float(np.linalg.norm(log.f_ext, axis=1).max()) if len(log) else 0.0,
           **effort_from_log(x_u, F_u, c.pull_distance_m, c.force_limit_N)}
    return row, log


def run_effort_study(exp: Experiment, out_dir: Path) -> dict:
    """Every mode's pull; writes ``effort.csv`` and ``effort/<mode>_timeseries.csv``; returns the
    run-level figures (manifest)."""
    seed = trial_seed(exp.seed, EFFORT_STREAM)
    rows = {}
    for mode in MODES:
        row, log = pull(exp, mode, seed)
        rows[mode] = row
        write_log(out_dir / "effort" / f"{mode}_timeseries.csv", log)
    write_csv_atomic(out_dir / "effort.csv", pd.DataFrame(list(rows.values()), columns=list(EFFORT_COLUMNS)))
    e = {m: rows[m]["effort_N"] for m in MODES}
    out = {f"effort_{m}_N": e[m] for m in MODES}
    out[METRIC.effort_reduction_pct.name] = reduction_pct(e["admittance"], e["stiff"])
    out["effort_reduction_vs_free_drive_pct"] = reduction_pct(e["admittance"], e["free_drive"])
    out["stiff_stiffness_N_m"] = rows["stiff"]["stiffness_N_m"]
    out["stiff_extrapolated"] = bool(rows["stiff"]["extrapolated"])
    return out

