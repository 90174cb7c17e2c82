"""Sensor profiles: the published figures of real sensors, as data (standard library only).

Every number here is either a manufacturer's figure (source in the comment, and in
docs/sensors.md) or marked *assumed* where no figure is published. The config's ``sensor`` and
``camera.depth`` sections start from a profile; any field given in the config overrides it.
"""

from __future__ import annotations

from sdlrun.choices import DepthProfile, SensorProfile

__all__ = ["DEPTH_PROFILES", "FT_PROFILES"]

#: no saturation (a finite stand-in for infinity: configs and run records stay plain JSON numbers)
NO_LIMIT_N = 1.0e9

FT_PROFILES: dict[SensorProfile, dict] = {
    SensorProfile.IDEAL: {
        "noise_std_N": 0.0, "bias_N": 0.0, "drift_N_s": 0.0, "rate_hz": 10000.0, "latency_s": 0.0,
        "quantum_N": 0.0, "range_N": NO_LIMIT_N,
    },
    # Universal Robots, UR5e technical specifications (e-Series), "FT sensor, force x-y-z":
    # range 50 N, precision 3.5 N, accuracy 4.0 N. Precision is read as a ±2σ band (σ = 1.75 N) and
    # accuracy as the bias bound. Controller and sensor cycle 500 Hz. Latency: one 2 ms controller
    # cycle (assumed). Drift: UR asks for re-zeroing before force work, no rate published (assumed
    # 0.02 N/s). No resolution published (none applied).
    SensorProfile.UR5E_BUILTIN: {
        "noise_std_N": 1.75, "bias_N": 4.0, "drift_N_s": 0.02, "rate_hz": 500.0, "latency_s": 0.002,
        "quantum_N": 0.0, "range_N": 50.0,
    },
    # ATI Industrial Automation, Axia80-M20, manual 9610-05-Ethernet Axia-09: calibration SI-500-20,
    # ranges Fx, Fy 500 N, Fz 900 N; sample rates 488-7912 Hz (7912 Hz used); "jumps in readings
    # (unloaded) greater than 0.05 % of full scale counts are abnormal": read as 3σ, so
    # σ = 0.0005·FS/3 = 0.083 N (x, y), 0.15 N (z); counts per force 1 000 000 (1 µN resolution).
    # Bias ±1 N, drift 0.001 N/s and 0.5 ms latency (one Ethernet packet) are assumed.
    SensorProfile.ATI_AXIA80_M20: {
        "noise_std_N": (0.0833, 0.0833, 0.15), "bias_N": 1.0, "drift_N_s": 0.001, "rate_hz": 7912.0,
        "latency_s": 0.0005, "quantum_N": 1.0e-6, "range_N": (500.0, 500.0, 900.0),
    },
}

DEPTH_PROFILES: dict[DepthProfile, dict] = {
    DepthProfile.IDEAL: {
        "baseline_m": 0.0, "subpixel": 0.0, "focal_px": 1.0, "min_z_m": 0.0, "edge_invalid_px": 0,
        "edge_jump_m": 0.05, "dark_threshold": 0, "specular_threshold": 256,
    },
    # Intel RealSense D435 (D400 Series datasheet; Grunnet-Jepsen, Sweetser, Woodfill, "Tuning depth
    # cameras for best performance", Intel white paper): stereo baseline 50 mm, depth HFOV ~87-90°,
    # 848 px wide depth stream, so f = 848/(2 tan 45°) ≈ 424 px; RMS depth error
    # σ_z = z² · subpixel / (f · baseline) with subpixel RMS ≈ 0.08 px on a textured target;
    # MinZ ≈ 0.28 m at 848x480 (datasheet). Invalid depth: a band along depth discontinuities
    # (occlusion shadows, 2 px, assumed), and IR-dark (RGB < 20) or specular (RGB > 250) patches (assumed).
    DepthProfile.REALSENSE_D435: {
        "baseline_m": 0.050, "subpixel": 0.08, "focal_px": 424.0, "min_z_m": 0.28, "edge_invalid_px": 2,
        "edge_jump_m": 0.05, "dark_threshold": 20, "specular_threshold": 250,
    },
}
