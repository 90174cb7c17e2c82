"""Settings of the numpy-only layer (``sdlrun.core``): the admittance gains (built here and only here),
the wrist F/T sensor, the force pulses and the metrics' thresholds. Imports nothing but
``sdlrun.core`` and the schema, so ``sdlrun.reporting`` may use it without reaching a simulator."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from sdlrun.core.analysis.metrics import MetricSettings
from sdlrun.core.dynamics.forces import ForceProfile, Pulse
from sdlrun.core.dynamics.wrench import lowpass_alpha
from sdlrun.core.sensors.ft_sensor import FTSensorSpec
from sdlrun.core.stability.contact_stability import ContactLoop
from sdlrun.experiment.schema import Experiment
from sdlrun.experiment.sections.base import RANDOM_HORIZONTAL
from sdlrun.experiment.sections.control import AdmittanceConfig

if TYPE_CHECKING:
    from sdlrun.core.dynamics.admittance import AdmittanceGains

__all__ = ["PUSH_STREAM", "admittance_gains", "contact_loop", "force_profile", "ft_sensor_spec", "metric_settings"]

#: the random stream of per-trial push draws
PUSH_STREAM = 0x9054


def admittance_gains(source: Experiment | AdmittanceConfig) -> AdmittanceGains:
    """The diagonal target dynamics of eq10 from an experiment (``controller.admittance``) or an
    :class:`~sdlrun.experiment.sections.control.AdmittanceConfig` (e.g. the paper's gains, validated as one)."""
    a = source.controller.admittance if isinstance(source, Experiment) else source
    return a.gains()


def _axis3(v) -> tuple[float, float, float]:
    return tuple(float(x) for x in v) if isinstance(v, tuple) else (float(v),) * 3


def ft_sensor_spec(exp: Experiment) -> FTSensorSpec:
    s = exp.sensor
    return FTSensorSpec(noise_std_N=_axis3(s.noise_std_N), bias_N=_axis3(s.bias_N), drift_N_s=s.drift_N_s,
                        rate_hz=s.rate_hz, latency_s=s.latency_s, quantum_N=s.quantum_N, range_N=_axis3(s.range_N))


def force_profile(exp: Experiment, seed: int | None = None) -> ForceProfile:
    """The configured pulses (``forces``) as the loop's force source. A pulse given by ranges or a
    random horizontal direction is drawn from SeedSequence([seed, PUSH_STREAM]) (one stream per
    trial, so the draws never shift the trial's other random numbers); ``seed=None`` takes the
    middle of each range and the base's +x direction (a deterministic stand-in, e.g. for a plot)."""
    rng = np.random.default_rng([seed, PUSH_STREAM]) if seed is not None else None
    pulses = []
    for p in exp.forces:
        direction = np.asarray(_draw_direction(p.direction, rng), float)
        pulses.append(Pulse(direction=direction, magnitude_N=_draw(p.magnitude_N, rng), start_s=_draw(p.start_s, rng),
                            duration_s=p.duration_s, shape=p.shape, ramp_s=p.ramp_s, phase=p.phase))
    return ForceProfile(pulses)


def _draw(v, rng) -> float:
    if not isinstance(v, tuple):
        return float(v)
    lo, hi = v
    return float(rng.uniform(lo, hi)) if rng is not None else 0.5 * (lo + hi)


def _draw_direction(v, rng):
    if v != RANDOM_HORIZONTAL:
        return v
    a = float(rng.uniform(0.0, 2.0 * math.pi)) if rng is not None else 0.0
    return (math.cos(a), math.sin(a), 0.0)


def metric_settings(exp: Experiment) -> MetricSettings:
    m = exp.metrics
    return MetricSettings(savgol_window_s=m.savgol_window_s, savgol_polyorder=m.savgol_polyorder,
                          recovery_band=m.recovery_band, settling_band=m.settling_band, band_floor_m=m.band_floor_m,
                          force_threshold_N=m.force_threshold_N, noise_band_sigmas=m.noise_band_sigmas,
                          final_window_s=m.final_window_s)


def contact_loop(exp: Experiment, axis: int, arm_mass_kg: float, sensor_mass_kg: float) -> ContactLoop:
    """The sampled contact loop (:class:`sdlrun.core.stability.contact_stability.ContactLoop`) of a config, along
    base axis ``axis`` (the surface normal), with the arm's operational-space mass m_a along it and the
    mass beyond the wrist sensor m_s. The sensor delay is ``sensor.latency_s``, the actuation delay
    ``controller.latency_s`` (both rounded to control periods, as the loop does)."""
    c, T = exp.controller, 1.0 / exp.controller.rate_hz
    g = admittance_gains(exp)
    return ContactLoop(
        M_d=float(g.M[axis]), B_d=float(g.B[axis]), K_d=float(g.K[axis]),
        K_e=exp.contact.stiffness_N_m, D_e=exp.contact.damping_Ns_m, period_s=T, substeps=exp.physics_substeps,
        sensor_delay_periods=int(round(ft_sensor_spec(exp).latency_s / T)),
        actuation_delay_periods=int(round(c.latency_s / T)),
        filter_alpha=lowpass_alpha(c.force_filter_hz, T), task_gain_1_s=c.task_gain_1_s, kp_1_s=c.pid.kp,
        ki_1_s2=c.pid.ki, arm_mass_kg=arm_mass_kg, sensor_mass_kg=sensor_mass_kg,
        discretisation=c.admittance.discretisation)
