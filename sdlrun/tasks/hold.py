"""``task: hold``: the arm holds its start pose (or a straight min-jerk move) under the force pulses.

No vision and no planning: this checks the admittance dynamics against the closed-form model.
Per trial it writes ``timeseries.csv`` and the two plots; its metrics row compares the real tool
deviation x − x_d with the configured mass-spring-damper driven by the *logged applied* force.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from sdlrun.choices import Outcome
from sdlrun.control.log import ControlLog
from sdlrun.control.loop import AdmittanceExecutor
from sdlrun.core.analysis.metrics import DeviationExtent, InteractionMetrics, deviation_extent
from sdlrun.core.dynamics.model import predict_deviation
from sdlrun.core.motion.trajectory import MinJerkLine
from sdlrun.experiment.schema import Experiment
from sdlrun.experiment.settings.control import control_settings
from sdlrun.experiment.settings.dynamics import force_profile, metric_settings
from sdlrun.experiment.settings.sim import world_spec
from sdlrun.metrics import METRIC
from sdlrun.robot.model import ArmModel
from sdlrun.rundir.trials import TrialResult
from sdlrun.sim.engines import open_world
from sdlrun.tasks.common import write_log
from sdlrun.tasks.scoring import log_interaction_metrics


@dataclass
class ModelComparison:
    """The tool's deviation x − x_d beside the closed-form model driven by the logged applied force:
    the model's peak ‖Δx‖, and the RMS of their difference (cm, and % of the model's peak; nan
    without a model peak)."""

    model_peak_deviation_cm: float
    model_rmse_cm: float
    model_rmse_pct_of_peak: float


@dataclass
class HoldRecord:
    """The metrics row of a hold trial, in ``metrics.csv`` order: the deviation's extent, the
    comparison with the closed form, the interaction metrics of Table II, the control periods run.
    Each field is a metric of :mod:`sdlrun.metrics.definitions` under its name."""

    extent: DeviationExtent
    model: ModelComparison
    interaction: InteractionMetrics | None = None
    steps: int = 0

    def row(self) -> dict:
        out = {**self.extent.row(), **asdict(self.model)}
        if self.interaction is not None:
            out.update(self.interaction.row())
        out[METRIC.steps.name] = self.steps
        return out


def deviation_metrics(log: ControlLog, gains) -> tuple[HoldRecord, np.ndarray, np.ndarray]:
    """(the record's deviation fields, deviation x − x_d (n, 3) m, closed-form model deviation (n, 3) m)
    of a logged run, the model driven by the logged applied force."""
    t = log.t_s
    dev = log.deviation
    model = predict_deviation(gains.M, gains.B, gains.K, t, log.f_ext)
    peak_model = float(np.linalg.norm(model, axis=1).max()) if len(t) else 0.0
    rmse = float(np.sqrt(np.mean(np.sum((dev - model) ** 2, axis=1)))) if len(t) else float("nan")
    comparison = ModelComparison(100 * peak_model, 100 * rmse,
                                 100 * rmse / peak_model if peak_model > 0 else float("nan"))
    return HoldRecord(deviation_extent(dev), comparison), dev, model


def write_hold_outputs(exp: Experiment, log: ControlLog, trial_dir: Path, plots: bool) -> HoldRecord:
    """Write a hold log's ``timeseries`` and plots into ``trial_dir``; its record (the deviation
    against the closed form, Table II). Shared by simulated and imported (recorded) holds."""
    gains = control_settings(exp).gains
    write_log(trial_dir / "timeseries.csv", log, exp.output.timeseries_format)
    record, dev, model = deviation_metrics(log, gains)
    record.interaction = log_interaction_metrics(log, gains, metric_settings(exp))
    record.steps = len(log)
    if plots and len(log) > 1:
        from sdlrun.figures.trial_plots import displacement_plot, force_plot

        force_plot(log.t_s, log.f_ext, log.f_meas, trial_dir / "force.png", log.phase)
        displacement_plot(log.t_s, dev, model, trial_dir / "displacement.png", log.phase)
    return record


def run_hold_trial(exp: Experiment, trial: int, seed: int, trial_dir: Path, plots: bool = True) -> TrialResult:
    t0 = time.perf_counter()
    with open_world(world_spec(exp)) as world:
        arm = ArmModel(world.urdf)
        settings = control_settings(exp)
        p0, R0 = arm.fk(np.asarray(exp.robot.start_joints_rad, float))
        h = exp.hold
        reference = MinJerkLine(p0, R0, np.asarray(h.move_m), h.move_start_s, h.move_duration_s)
        executor = AdmittanceExecutor(world, arm, settings, seed=seed)
        executor.start_deadline(exp.sim.trial_timeout_s)
        t_build = time.perf_counter() - t0
        res = executor.run(reference, force_profile(exp, seed), exp.sim.max_duration_s)
    t_exec = time.perf_counter() - t0 - t_build
    record = write_hold_outputs(exp, res.log, trial_dir, plots)
    record.steps = res.steps
    sim_s = res.steps / settings.rate_hz
    timing = {"build_s": t_build, "execute_s": t_exec, "real_time_factor": sim_s / t_exec if t_exec > 0 else None}
    return TrialResult(trial, seed, Outcome(str(res.outcome)), res.reason, record.row(), timing)
