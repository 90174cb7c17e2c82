"""Settings of the control loop (``sdlrun.control``)."""

from __future__ import annotations

import numpy as np

from sdlrun.control.loop import ControlSettings
from sdlrun.experiment.schema import Experiment
from sdlrun.experiment.settings.dynamics import admittance_gains, ft_sensor_spec

__all__ = ["control_settings"]


def control_settings(exp: Experiment) -> ControlSettings:
    c = exp.controller
    return ControlSettings(
        rate_hz=c.rate_hz,
        substeps=exp.physics_substeps,
        gains=admittance_gains(exp),
        discretisation=c.admittance.discretisation,
        admittance_enabled=c.enabled,
        mode=c.mode,
        task_gain_1_s=c.task_gain_1_s,
        dls_damping=c.dls_damping,
        dls_damping_max=c.dls_damping_max,
        manipulability_threshold=c.manipulability_threshold,
        kp=c.pid.kp,
        ki=c.pid.ki,
        kd=c.pid.kd,
        velocity_limits_rad_s=np.asarray(exp.robot.joint_velocity_limits_rad_s, float),
        torque_limits_Nm=np.asarray(exp.robot.joint_torque_limits_Nm, float),
        protective_stop_N=c.protective_stop_N,
        limit_violation_s=c.limit_violation_s,
        force_filter_hz=c.force_filter_hz,
        force_deadband_N=c.force_deadband_N,
        ft_sensor=ft_sensor_spec(exp),
        latency_s=c.latency_s,
        settle_s=c.settle_s,
        tare_s=c.tare_s,
        stability_amplitude_N=c.stability_guard.amplitude_N if c.stability_guard.enabled else None,
        stability_min_frequency_hz=c.stability_guard.min_frequency_hz,
    )

