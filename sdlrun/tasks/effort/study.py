"""The run-level human-effort study: what the same reach costs a person's hand with the configured
admittance and with named, physically defined baselines, and the reduction as a curve over the
baseline's damping.

The task: the operator's hand (:mod:`.hand`: a spring-damper grip whose target makes a
minimum-jerk reach of ``effort.pull_distance_m`` in ``effort.reach_duration_s``, Flash & Hogan
1985) moves the tool and holds it for ``effort.hold_s``. Per pull (:mod:`.measures`): the hand's work
W = ∫F·ẋ dt, its mean and peak force, whether the tool got there.

Controllers (``mode``): ``admittance`` (the configured gains); ``free_drive`` (zero impedance but the
inertia and damping: the configured M_d, B_d with K_d = 0, a cobot's hand-guiding mode);
``paper_gains`` (``effort.paper_gains``: M_d 5, B_d 50, K_d 100 as stated in the paper);
``high_damping`` (the configured M_d, K_d with B_d = ``effort.high_damping_B_Ns_m``, a number);
``stop_and_guide`` (stiff for ``effort.guide_switch_s`` after the reach starts, as a cobot that stops
when touched, then free drive); ``stiff`` (admittance off: the position servo holds the plan). A
hand cannot move the stiff servo, so "without admittance" has no effort to compare: its pull is
reported as a bound (how far the tool moved at the force limit), never as a baseline.

``effort_reduction_pct`` = 100 (1 − W_admittance / W_baseline) against ``effort.baseline`` (default
high_damping), empty when either pull did not reach; the manifest holds the reduction against every
mode and the curve: the same against a high-damping admittance at each of
``effort.curve_damping_Ns_m`` (rows ``damping_curve`` of effort.csv). Every mode is pulled by the
configured hand and each of ``effort.hands``; a pull whose hand force oscillates or bounces is
flagged (``hand_oscillates``) and listed in the manifest.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np
import pandas as pd

from sdlrun.control.log import ControlLog
from sdlrun.control.loop import AdmittanceExecutor, SegmentOutcome
from sdlrun.core.dynamics.admittance import AdmittanceGains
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
from sdlrun.tasks.effort.baselines import CURVE_MODE, MODES, baseline_definition
from sdlrun.tasks.effort.hand import OperatorHand
from sdlrun.tasks.effort.measures import PullMeasures, hand_oscillation, pull_measures

__all__ = ["EFFORT_COLUMNS", "EFFORT_STREAM", "EffortPull", "hands", "headline", "pull", "run_effort_study"]

#: the study's seed is trial_seed(run seed, EFFORT_STREAM): a stream of its own, beyond any trial id
#: (trials.count ≤ 100 000), so adding trials never changes it
EFFORT_STREAM = 1_000_000
@dataclass
class EffortPull:
    """One row of ``effort.csv``: a mode's pull with one hand (fields in column order)."""

    mode: str
    hand: int
    hand_stiffness_N_m: float
    hand_damping_Ns_m: float
    damping_Ns_m: float  # the controller's B_d along the reach (nan: the stiff servo)
    outcome: str
    reached: bool
    distance_m: float  # where the tool ended along the reach (m)
    duration_s: float
    work_J: float
    mean_force_N: float
    peak_force_N: float
    saturated_s: float  # time the hand pressed at its force limit
    hand_oscillates: bool
    hand_oscillation: str  # why, or ''


EFFORT_COLUMNS = tuple(f.name for f in fields(EffortPull))


def _settings(exp: Experiment, mode: str, damping_Ns_m: float | None = None):
    """The loop's settings for a mode (module docstring); ``damping_Ns_m`` the curve's B_d."""
    s = control_settings(exp)
    if mode == "stiff":
        return replace(s, admittance_enabled=False)
    if mode in ("free_drive", "stop_and_guide"):  # hand guiding: the same M_d, B_d, K_d = 0 (after the stop)
        return replace(s, gains=replace(s.gains, K=np.zeros(3)))
    if mode == "paper_gains":
        p = exp.effort.paper_gains
        return replace(s, gains=AdmittanceGains.from_diagonal(p.M_d, p.B_d, p.K_d))
    if mode in ("high_damping", CURVE_MODE):
        B = exp.effort.high_damping_B_Ns_m if damping_Ns_m is None else damping_Ns_m
        return replace(s, gains=replace(s.gains, B=np.full(3, float(B))))
    return s


def hands(exp: Experiment) -> list[tuple[float, float]]:
    """(stiffness N/m, damping N s/m) of every hand pulled with: the configured one first, then ``effort.hands``."""
    c = exp.effort
    return [(c.hand_stiffness_N_m, c.hand_damping_Ns_m)] + [(h.stiffness_N_m, h.damping_Ns_m) for h in c.hands]


def pull(exp: Experiment, mode: str, seed: int, *, hand: int = 0, damping_Ns_m: float | None = None
         ) -> tuple[EffortPull, ControlLog]:
    """One reach with the controller ``mode`` (one of :data:`MODES`, or :data:`CURVE_MODE` with its
    ``damping_Ns_m``) and hand ``hand`` (index into :func:`hands`): its effort.csv row and its log."""
    c = exp.effort
    k_h, b_h = hands(exp)[hand]
    u = np.asarray(c.direction, float)
    settings = _settings(exp, mode, damping_Ns_m)
    B_u = float(u**2 @ settings.gains.B) if settings.admittance_enabled else math.nan
    ident = (mode, hand, k_h, b_h, B_u)
    span = c.reach_duration_s + c.hold_s
    with open_world(world_spec(exp)) as world:
        arm = ArmModel(world.urdf)
        ex = AdmittanceExecutor(world, arm, settings, seed=seed)
        p0, R0 = arm.fk(np.asarray(exp.robot.start_joints_rad, float))
        reference = HoldPose(p0, R0)
        pre = ex.settle(reference)
        if pre.outcome is not SegmentOutcome.OK:
            m = PullMeasures()
            return EffortPull(*ident, pre.outcome, False, m.distance_m, 0.0, m.work_J, m.mean_force_N,
                              m.peak_force_N, 0.0, False, ""), pre.log
        x0 = arm.fk(world.read_arm().q)[0]
        hand_model = OperatorHand(x0_m=x0, direction=u, distance_m=c.pull_distance_m, duration_s=c.reach_duration_s,
                                  t_start_s=ex.t_s, stiffness_N_m=k_h, damping_Ns_m=b_h, force_limit_N=c.force_limit_N,
                                  period_s=1.0 / exp.controller.rate_hz)
        if mode == "stop_and_guide":  # held stiff until the switch, then guided by hand
            res = ex.run_segment(reference, hand_model, min(c.guide_switch_s, span), admittance=False)
            logs = [res.log]
            if res.outcome is SegmentOutcome.OK and span > c.guide_switch_s:
                res = ex.run_segment(reference, hand_model, span - c.guide_switch_s)
                logs.append(res.log)
            log = ControlLog.concat(logs)
        else:
            res = ex.run_segment(reference, hand_model, span)
            log = res.log
    m = pull_measures(t_s=log.t_s, x_m=log.x, F_hand_N=log.f_ext, x0_m=x0, u=u, distance_m=c.pull_distance_m)
    why = hand_oscillation(log.t_s, log.f_ext, u, exp)
    row = EffortPull(*ident, res.outcome, m.reached, m.distance_m, len(log) / exp.controller.rate_hz, m.work_J,
                     m.mean_force_N, m.peak_force_N, hand_model.saturated_s, bool(why), why)
    return row, log


def _reduction(adm: EffortPull, base: EffortPull) -> float:
    """100 (1 − W_adm / W_base) when both reached and W_base > 0, else nan."""
    ok = adm.reached and base.reached and base.work_J > 0
    return reduction_pct(adm.work_J, base.work_J) if ok else math.nan


def run_effort_study(exp: Experiment, out_dir: Path) -> dict:
    """Every mode's reach with every hand and the damping curve; writes ``effort.csv`` and
    ``effort/<mode>[_hand<i>]_timeseries.csv``; returns the run-level figures (manifest): the headline
    against ``effort.baseline`` (named, with its numbers), the reduction against every other mode,
    the curve, the stiff servo's bound and the oscillating pulls."""
    seed = trial_seed(exp.seed, EFFORT_STREAM)
    done: dict[tuple, tuple[EffortPull, ControlLog]] = {}

    def pulled(mode: str, hand: int = 0, damping_Ns_m: float | None = None) -> tuple[EffortPull, ControlLog]:
        """A mode's pull, simulated once per loop: controllers with the same gains (the paper's when
        they are the configured ones, the curve's point at the configured or the baseline's damping)
        run the same deterministic reach, so it is run once and relabelled."""
        s = _settings(exp, mode, damping_Ns_m)
        key = (mode == "stop_and_guide", s.admittance_enabled, hand, *(tuple(g) for g in (s.gains.M, s.gains.B,
                                                                                              s.gains.K)))
        if key not in done:
            done[key] = pull(exp, mode, seed, hand=hand, damping_Ns_m=damping_Ns_m)
        row, log = done[key]
        return replace(row, mode=mode), log

    rows, main = [], {}
    for h in range(len(hands(exp))):
        for mode in MODES:
            row, log = pulled(mode, h)
            rows.append(row)
            if h == 0:
                main[mode] = row
            write_log(out_dir / "effort" / (f"{mode}_timeseries.csv" if h == 0 else f"{mode}_hand{h}_timeseries.csv"),
                      log)
    curve = [pulled(CURVE_MODE, damping_Ns_m=B)[0] for B in exp.effort.curve_damping_Ns_m]
    rows += curve
    write_csv_atomic(out_dir / "effort.csv", pd.DataFrame([asdict(r) for r in rows], columns=list(EFFORT_COLUMNS)))
    base = str(exp.effort.baseline)
    adm = main["admittance"]
    out = {f"effort_{m}_J": main[m].work_J for m in MODES}
    out["effort_baseline"] = base
    out["effort_baseline_definition"] = baseline_definition(exp)
    out[METRIC.effort_reduction_pct.name] = _reduction(adm, main[base])
    for m in MODES[1:-1]:
        out[f"effort_reduction_vs_{m}_pct"] = _reduction(adm, main[m])
    out["effort_curve"] = [[r.damping_Ns_m, _reduction(adm, r)] for r in curve]
    out["stiff_distance_m"] = main["stiff"].distance_m
    out["stiff_reached"] = bool(main["stiff"].reached)
    out["oscillating_pulls"] = [f"{r.mode} with hand {r.hand} ({r.hand_stiffness_N_m:g} N/m): {r.hand_oscillation}"
                                for r in rows if r.hand_oscillates]
    return out


def _pct(v: float) -> str:
    return "undefined (a pull did not reach)" if not math.isfinite(v) else f"{v:.1f} %"


def headline(exp: Experiment, study: dict) -> str:
    """The study's console sentence: the task, the admittance's work against the named baseline's,
    the reduction, the other baselines, and the stiff servo as a bound."""
    c, base = exp.effort, study["effort_baseline"]
    others = "; ".join(f"vs {m.replace('_', ' ')} {_pct(study[f'effort_reduction_vs_{m}_pct'])}"
                       for m in MODES[1:-1] if m != base)
    stiff = (f"the stiff servo moved {1000 * study['stiff_distance_m']:.1f} mm at the {c.force_limit_N:g} N limit, "
             "so 'without admittance' is undefined")
    return (f"effort study: a {100 * c.pull_distance_m:g} cm minimum-jerk reach in {c.reach_duration_s:g} s costs the "
            f"hand {study['effort_admittance_J']:.3f} J with the admittance and {study[f'effort_{base}_J']:.3f} J with "
            f"{study['effort_baseline_definition']}: a reduction of {_pct(study[METRIC.effort_reduction_pct.name])}; "
            f"{others}; {stiff} (effort.csv)")
