"""Every metric sdlrun records or reports, defined once (:class:`~sdlrun.metrics.registry.Metric`).

This module is where a metric's name is spelled; everything else refers to these records (or to
the typed results of :mod:`sdlrun.core.analysis.metrics` whose fields carry the same names). The order of
:data:`TABLE_II` is the order of the report's Table II. Definitions in prose: docs/metrics.md
(its metric table is generated from here: ``python -m sdlrun.experiment.docgen``).
"""

from __future__ import annotations

from sdlrun.metrics.registry import Better, Kind, Metric, MetricPattern, Table

__all__ = ["ALL", "CONSOLE", "CONTACT", "PATTERNS", "RECORD", "SWEEP", "SWEEP_FIGURE", "TABLE_I", "TABLE_II", "VERBOSE"]

F, INT, B, T = Kind.FLOAT, Kind.INT, Kind.BOOL, Kind.TEXT
LO, HI, NO = Better.LOWER, Better.HIGHER, Better.NONE
_INTER = "sdlrun.core.analysis.metrics.interaction_metrics"
_IDENT = "sdlrun.core.analysis.identify.identify_integral"
_EXTENT = "sdlrun.core.analysis.metrics.deviation_extent"
_LOOK = "sdlrun.tasks.grasp.look.observe"
_TARGETS = "sdlrun.tasks.grasp.trial.GraspTrial.targets"
_GRASP = "sdlrun.tasks.grasp.trial.GraspTrial.grasp"
_PLAN = "sdlrun.tasks.grasp.outputs.plan_metrics"
_TIMING = "sdlrun.planning.timing.parameterise"  # and peak_jerk_rad_s3 on the reference's samples
_HOLD = "sdlrun.tasks.hold.deviation_metrics"
_NO_PULSE = "no force pulse was felt in the interaction phases (no window to score)"


def _t2(name, unit, kind, better, doc, **kw) -> Metric:
    return Metric(name, unit, Table.II, kind, better, kw.pop("by", _INTER), doc,
                  missing=kw.pop("missing", _NO_PULSE), **kw)


def _ix(name, unit, kind, better, doc, by=_INTER, missing=_NO_PULSE, se="") -> Metric:
    """A companion of Table II computed by the same estimator (not a row of the paper's table)."""
    return Metric(name, unit, Table.OTHER, kind, better, by, doc, missing=missing, se=se)


def _fit_metrics(what: str, *names: str) -> tuple[Metric, ...]:
    """M̂, B̂, K̂ and their standard errors of one identification (sdlrun.core.analysis.identify):
    ``names`` the six columns, value and SE for M, B, K in turn."""
    fit = ("of the least-squares fit of the twice-integrated model ∫∫F = M̂ Δ_u + B̂ ∫Δ_u + K̂ ∫∫Δ_u + c₀ + c₁t "
           f"over the window between reference jumps (no derivative), from {what}")
    why = "no pulse, or undefined for this fit (no stiffness, non-physical, SE > 50 %: undefined_metrics says which)"
    out = []
    for (value, se), sym, unit in zip(zip(names[::2], names[1::2], strict=True), "MBK", ("kg", "N s/m", "N/m"),
                                      strict=True):
        out.append(_ix(value, unit, F, NO, f"{sym}̂ {fit}", by=_IDENT, missing=why, se=se))
        out.append(_ix(se, unit, F, NO, f"standard error of {value} (a sandwich estimator for a force noise "
                       "integrated twice and a displacement noise: sdlrun.core.analysis.identify)", by=_IDENT,
                       missing="no pulse, or no fit"))
    return tuple(out)


def _o(name, unit, kind, better, by, doc, **kw) -> Metric:
    return Metric(name, unit, Table.OTHER, kind, better, by, doc, **kw)


# --- the trial record's own fields ------------------------------------------------------------
RECORD = (
    _o("trial", "", INT, NO, "sdlrun.campaign.trial.run_trial", "trial id"),
    _o("seed", "", INT, NO, "sdlrun.tasks.common.trial_seed", "the trial's seed, from (run seed, trial id)"),
    _o("outcome", "", T, NO, "sdlrun.campaign.trial.run_trial",
       "ok, protective_stop, error (+ no_detection, ik_failed, plan_failed, grasp_failed, success: grasp)"),
    _o("reason", "", T, NO, "sdlrun.campaign.trial.run_trial", "why the trial ended as it did"),
)

# --- Table II (per trial unless level="run"), in the paper's order ---------------------------
TABLE_II = (
    _t2("force_tracking_rmse_N", "N", F, LO,
        "√(mean over the window of ‖F̃_m − (M_d Δẍ + B_d Δẋ + K_d Δx̃)‖²), F̃_m the measured force through the "
        "same Savitzky–Golay filter as the derivatives: the admittance model's force residual, how far the "
        "realised motion is from the configured mass-spring-damper in force units (no force reference is "
        "tracked; the closed-form column shows the estimator's own floor)",
        label="Force tracking error (RMSE)"),
    _t2("max_deviation_cm", "cm", F, LO,
        "max ‖x − x_d‖ (whole trial for hold, the interaction phases for grasp)", by=_EXTENT,
        missing="no interaction phase was executed (the trial ended before the transit)",
        label="Maximum trajectory deviation"),
    _t2("recovery_time_s", "s", F, LO,
        "from release until ‖Δ‖ stays below max(recovery_band · peak‖Δ‖, band_floor_m) = max(5 %, 2 mm)",
        censored="not recovered", label="Recovery time",
        missing="no pulse, no stiffness, an aborted trial (unstable, protective stop, error), or outside the "
                "recovery band at the end of the interaction window (censored)"),
    _t2("settling_time_s", "s", F, LO,
        "from release until the filtered deviation stays within settling_band_mm of its final value (the "
        "median over the last metrics.final_window_s), the band max(2 % of the peak, noise_band_sigmas · σ "
        "at rest before the push, band_floor_m) (python-control's step_info convention)",
        censored="not settled", label="Settling time",
        missing="no pulse, an aborted trial (unstable, protective stop, error), or still moving beyond the "
                "settling band at the end of the log (censored)"),
    _t2("damping_ratio", "", F, NO,
        "identified ζ: the logarithmic decrement of the free response after release when it oscillates "
        "(consecutive extrema above the floor on opposite sides of the equilibrium), else B̂/(2√(K̂M̂)) of the "
        "apparent fit (damping_ratio_fit): what a person feels", label="Damping ratio",
        missing="no pulse, no stiffness, or no physical fit (undefined_metrics says which)"),
    _t2("energy_dissipated_J", "J", F, NO,
        "∫ Σ_i B_d,i Δẋ_i² dt over the window (trapezoid): energy the target damper dissipates",
        label="Energy dissipation"),
    _t2("velocity_overshoot_pct", "%", F, NO,
        "100 (peak_speed_m_s / model_peak_speed_m_s − 1), signed (never clipped): how much faster (> 0) or "
        "slower than the configured model, driven by the force the controller felt, the tool moved",
        label="Velocity overshoot"),
    _t2("peak_jerk_m_s3", "m/s³", F, LO,
        "max ‖d³Δ/dt³‖ of the deviation from the current reference over the window (Savitzky–Golay, piece by "
        "piece: never across a reference jump or a segment change; the plan's own motion excluded); a ramp "
        "of rise r gives a model jerk ≈ F/(M r) at its corners; beside it jerk_noise_floor_m_s3",
        label="Peak jerk"),
    _t2("effort_reduction_pct", "%", F, HI,
        "100 (1 − W_admittance / W_baseline), W = ∫F·ẋ dt the operator's work over the same minimum-jerk reach "
        "(effort.pull_distance_m in effort.reach_duration_s, then effort.hold_s) with the configured hand; the "
        "baseline effort.baseline, named with its numbers (default a high-damping admittance of B_d = "
        "effort.high_damping_B_Ns_m); the curve over the baseline's damping and every other baseline beside it "
        "(effort.csv, manifest)",
        by="sdlrun.tasks.effort.study.run_effort_study", level="run", label="Human effort reduction",
        missing="no effort study among the runs (effort.enabled), or a pull that did not reach its target"),
)

# --- Table II's companions: the identification and the estimator's parts ---------------------
INTERACTION = (
    _ix("damping_ratio_method", "", T, NO, "log_decrement, fit, or n/a (no pulse)"),
    _ix("damping_ratio_fit", "", F, NO, "ζ = B̂ / (2√(K̂ M̂)) of the apparent fit (apparent_M_kg, ...)",
        missing="no pulse, or the apparent fit has no stiffness or is not physical (undefined_metrics says why)"),
    _ix("damping_ratio_design", "", F, NO, "B_d / (2√(K_d M_d)) along u (−y without a pulse): the configured value",
        missing="no stiffness (K_d = 0 along the push)"),
    _ix("at_noise_floor", "", Kind.TEXT_LIST, NO, "the metrics whose value is within 2× their noise floor measured "
        "at rest before the push (peak_jerk_m_s3 against jerk_noise_floor_m_s3): mostly noise, not the response",
        missing="no metric at its noise floor"),
    _ix("undefined_metrics", "", Kind.TEXT_LIST, NO, "'metric: why' for each metric left empty for a reason of "
        "this trial: no stiffness, a non-physical or unidentified fit, no plateau, not settled, an aborted "
        "execution (the report's Table II counts them by reason)", missing="every metric has a value"),
    *_fit_metrics("the applied force F_a·u (the push; on a robot the tared wrist wrench) to the tool's "
                  "motion Δ_u, with the sensing offset the loop follows added (the sensor's residual bias and "
                  "drift): what a person pushing the tool feels, sensing, filter and actuation lags included",
                  "apparent_M_kg", "apparent_M_se_kg", "apparent_B_Ns_m", "apparent_B_se_Ns_m", "apparent_K_N_m",
                  "apparent_K_se_N_m"),
    _ix("apparent_lag_ms", "ms", F, NO, "τ of the delayed-loop model M_app = M_c + B_c τ + K_c τ²/2 from the "
        "apparent and controller-side fits (sdlrun.core.analysis.apparent): how far the felt response lags "
        "the push", by="sdlrun.core.analysis.apparent.apparent_lag_s",
        missing="a mass or the controller-side damping was not identified (undefined_metrics says which)",
        se="apparent_lag_se_ms"),
    _ix("apparent_lag_se_ms", "ms", F, NO, "standard error of apparent_lag_ms to first order: √(SE(M_app)² + "
        "SE(M_c)²) / B_c", by="sdlrun.core.analysis.apparent.apparent_lag_se_s",
        missing="no pulse, or a mass's standard error is unknown"),
    *_fit_metrics("the measured force F_m·u the controller used (paired with the loop's timing: "
                  "F_m[k+1] held over [t_k, t_k+1]) to the tool's motion Δ_u: the law the loop realises "
                  "from its own input",
                  "controller_M_kg", "controller_M_se_kg", "controller_B_Ns_m", "controller_B_se_Ns_m",
                  "controller_K_N_m", "controller_K_se_N_m"),
    _ix("deviation_overshoot_pct", "%", F, LO,
        "100 (max Δ_u before release / Δ_u at release − 1), ≥ 0: the step overshoot, defined only when the "
        "push holds a plateau (within 5 % of its peak) for 3 slow time constants of the target",
        missing="no pulse, no stiffness, or no plateau (a half-sine push): undefined_metrics says which"),
    _ix("force_work_J", "J", F, NO, "∫ F_a · ẋ dt over the window: work the push does on the tool"),
    _ix("peak_speed_m_s", "m/s", F, NO, "max |Δẋ · u| over the window"),
    _ix("model_peak_speed_m_s", "m/s", F, NO,
        "the same for the target model (eq10, x_d fixed) driven by the measured force F_m the controller felt "
        "(its sensor noise included, so the ratio is the loop's overshoot over its own target)"),
    _ix("jerk_noise_floor_m_s3", "m/s³", F, NO, "the same jerk estimate over the samples at rest before the "
        "push: what noise alone gives", missing="fewer than 10 samples at rest before the push"),
    _ix("tool_tracking_error_mm", "mm", F, LO, "√(mean over the window of ‖x − x_cmd‖²): how far the tool was "
        "from the commanded position x_cmd = x_d + Δx_adm (eq13)",
        missing="no pulse, or no commanded position logged"),
    _ix("settling_band_mm", "mm", F, NO, "the settling band used: max(settling_band · peak ‖Δ̃‖, "
        "noise_band_sigmas · σ at rest, band_floor_m)"),
)

# --- Table I (run level: pooled over the report's runs) ---------------------------------------
TABLE_I = (
    Metric("grasp_success_pct", "%", Table.I, F, HI, "sdlrun.core.stats.wilson_interval",
           "k/n over task: grasp trials (every outcome counts in n), with the Wilson 95 % interval",
           missing="no grasp trials among the runs", label="Grasping success rate", level="run"),
    Metric("pose_error_cm", "cm", Table.I, F, LO, "sdlrun.core.detection_metrics.detection_summary",
           "position distance between the detected and the simulator's cover pose (every detected positive "
           "frame; per grasp trial: the look that found the book)", missing="no detection (the trial's looks "
           "all failed) or no true pose", label="Pose estimation error"),
    Metric("pose_error_deg", "deg", Table.I, F, LO, "sdlrun.core.detection_metrics.detection_summary",
           "geodesic angle between the detected and the true cover orientation, pooled as pose_error_cm",
           missing="no detection", label="Pose estimation error (rotation)", level="run"),
    Metric("detection_latency_ms", "ms", Table.I, F, LO, "sdlrun.core.detection_metrics.detection_summary",
           "wall-clock ms of features + matching + homography + pose per frame (median and p95)",
           missing="no detections timed", label="Detection latency", level="run"),
    Metric("precision_pct", "%", Table.I, F, HI, "sdlrun.core.detection_metrics.detection_summary",
           "correct / detected over judged evaluate-vision frames", label="Detection precision", level="run",
           missing="needs an evaluate-vision run (negative frames)"),
    Metric("recall_pct", "%", Table.I, F, HI, "sdlrun.core.detection_metrics.detection_summary",
           "correct / frames with the book present, over judged evaluate-vision frames",
           label="Detection recall", level="run", missing="needs an evaluate-vision run"),
    Metric("fps", "FPS", Table.I, F, HI, "sdlrun.core.detection_metrics.detection_summary",
           "1000 / median detection latency (detection only, rendering excluded)", label="Runtime performance",
           level="run", missing="no detections timed"),
)

_G = "sdlrun.tasks.grasp.trial"
GRASP = (
    _o("grasp_success", "", B, HI, _GRASP, "book raised ≥ grasp.success_lift_m and touching both fingers at "
       "the end (physics)"),
    _o("rot_error_deg", "deg", F, LO, _LOOK, "geodesic angle between the detected and the true cover "
       "orientation", missing="no detection"),
    _o("distractors", "", INT, NO, "sdlrun.tasks.grasp.trial.GraspTrial.setup", "distractor objects on the table"),
    _o("looks", "", INT, NO, _LOOK, "observations taken: 1 + the retries from vision.retry_viewpoints"),
    _o("inliers", "", INT, HI, _LOOK, "RANSAC inliers of the last look's detection"),
    _o("top_edge_offset_mm", "mm", F, NO, _TARGETS, "where the depth image puts the top edge, from the "
       "detected one along the cover's up axis", missing="the depth image does not show the top edge"),
    _o("grasp_refinement_mm", "mm", F, NO, _TARGETS, "correction applied to the grasp height from it (0 "
       "within the ±2 mm deadband or beyond ±20 mm)"),
    _o("grasp_candidates", "", INT, NO, _TARGETS, "grasp candidates that passed IK and clearance"),
    _o("grasp_ik_margin_rad", "rad", F, HI, _TARGETS, "the chosen grasp's smallest distance of a joint to "
       "its limit"),
    _o("replans", "", INT, NO, f"{_G}.GraspTrial.transit", "replans after a release (on_release: replan)"),
    _o("transit_duration_s", "s", F, NO, f"{_G}.GraspTrial.transit", "length of the transit phase (all its "
       "segments, replans included), on the execution clock"),
    _o("recovered_deviation_cm", "cm", F, LO, f"{_G}.GraspTrial.transit", "‖x − x_d‖ when the recover phase "
       "ended (approach start)"),
    _o("virtual_wall_s", "s", F, NO, f"{_G}.GraspTrial.transit", "execution time the virtual wall held the "
       "admittance displacement at a known obstacle (controller.virtual_wall)",
       missing="controller.virtual_wall is off"),
    _o("finger_axis_error_deg", "deg", F, LO, _GRASP, "angle between the fingers' closing axis and the true "
       "book's thickness axis (lines)"),
    _o("grasp_height_error_mm", "mm", F, NO, _GRASP, "planned grasp height − (true top edge − grasp.depth_m)"),
    _o("approach_interruptions", "", INT, NO, _GRASP, "pushes that paused the descent"),
    _o("contact_above_grasp_mm", "mm", F, NO, _GRASP, "height above the planned grasp at which the descent "
       "stopped on contact", missing="the descent did not stop on contact"),
    _o("book_lift_cm", "cm", F, HI, _GRASP, "the book's rise at the end of the hold (grasp judgement input)"),
    _o("finger_contacts_left", "", INT, NO, _GRASP, "contact points of the left finger with the book at the end"),
    _o("finger_contacts_right", "", INT, NO, _GRASP, "contact points of the right finger with the book at the end"),
    _o("force_warnings", "", Kind.TEXT_LIST, NO, "sdlrun.core.dynamics.forces.ForceProfile.outlasting",
       "one entry per phase-tied pulse still acting when its phase ended; '; '-separated in metrics.csv",
       missing="no warning"),
    _o("planner", "", T, NO, _PLAN, "the first plan's planner"),
    _o("plan_solved", "", B, HI, _PLAN, "the first plan was solved"),
    _o("path_length_rad", "rad", F, LO, _PLAN, "returned (simplified) joint path length of the first plan"),
    _o("path_length_first_rad", "rad", F, LO, _PLAN, "the first plan's length at its first solution"),
    _o("path_length_raw_rad", "rad", F, LO, _PLAN, "the first plan's length before simplification"),
    _o("plan_iterations", "", INT, NO, _PLAN, "planner iterations (deterministic)"),
    _o("plan_iterations_to_first_solution", "", INT, NO, _PLAN, "iterations to the first solution"),
    _o("plan_states", "", INT, NO, _PLAN, "states in the planner's tree"),
    _o("plan_collision_checks", "", INT, NO, _PLAN, "state validity checks"),
    _o("plan_hit_time_limit", "", B, NO, _PLAN, "the wall-clock cap ended a search (that plan then depends "
       "on machine load)"),
    _o("path_clearance_m", "m", F, HI, _PLAN, "the first plan's least distance to an obstacle at its true size (the "
       "mount and the floor left out), at 0.05 rad spacing"),
    _o("plan_timing", "", T, NO, _TIMING, "how the first plan was timed: toppra or trapezoid (the trapezoid also "
       "when the spline through the waypoints collided)"),
    _o("planned_duration_s", "s", F, LO, _TIMING, "the first plan's timed duration"),
    _o("planned_jerk_rad_s3", "rad/s³", F, LO, _TIMING, "the first plan's largest joint jerk as fed to the "
       "controller (finite differences of q̈ at the control rate; bang-bang profiles: Δq̈ × rate)"),
    _o("plans", "", INT, NO, _PLAN, "plans in the trial"),
    _o("plan_attempts", "", INT, NO, _PLAN, "seeded searches over all plans (planner.attempts)"),
)

HOLD = (
    _o("final_deviation_cm", "cm", F, LO, _EXTENT, "‖x − x_d‖ at the last sample (of the interaction phases "
       "for grasp)"),
    _o("model_peak_deviation_cm", "cm", F, NO, _HOLD, "max ‖Δx_model‖, the closed-form model driven by the "
       "logged applied force"),
    _o("model_rmse_cm", "cm", F, LO, _HOLD, "RMSE of (x − x_d) − Δx_model over the trial (3-D)"),
    _o("model_rmse_pct_of_peak", "% of peak", F, LO, _HOLD, "model_rmse_cm / model_peak_deviation_cm × 100",
       missing="the closed-form model has no peak (no push)"),
    _o("steps", "", INT, NO, "sdlrun.control.loop.AdmittanceExecutor", "control periods executed"),
)

_CT = "sdlrun.core.dynamics.contact.contact_metrics"
_CTASK = "sdlrun.tasks.contact.run_contact_trial"
_STAB = "sdlrun.core.stability.contact_stability.analyse"
_NO_TOUCH = "the probe never touched the surface before the window's end"
CONTACT = (
    _o("contact_force_N", "N", F, NO, _CT, "steady contact force: mean measured normal force (wrist F/T after "
       "compensation and filter, along the surface's outward normal) over the last contact.steady_window_s of "
       "the press before its first push", missing="the trial ended before the steady window"),
    _o("contact_force_closed_form_N", "N", F, NO, "sdlrun.core.dynamics.contact.closed_form_contact_force_N",
       "K_d K_e / (K_d + K_e) · depth: the admittance and the surface as springs in series, K_d along the normal"),
    _o("contact_force_error_pct", "%", F, NO, _CT, "100 (contact_force_N / contact_force_closed_form_N − 1)",
       missing="no steady window, or a zero closed form (K_d = 0)"),
    _o("contact_force_engine_N", "N", F, NO, _CT, "the engine's own normal force (sum over contact points), mean "
       "over the same window: what the sensor should read", missing="the trial ended before the steady window"),
    _o("peak_impact_force_N", "N", F, LO, _CT, "max measured normal force from first contact to the window's "
       "end", missing=_NO_TOUCH),
    _o("contact_force_overshoot_pct", "%", F, LO, _CT, "100 (peak_impact_force_N / contact_force_N − 1)",
       missing=_NO_TOUCH),
    _o("time_to_contact_s", "s", F, NO, _CT, "from the approach's start to the first measured normal force above "
       "metrics.force_threshold_N", missing=_NO_TOUCH),
    _o("time_to_steady_contact_s", "s", F, LO, _CT, "from first contact until the measured normal force stays "
       "within contact_band_N of contact_force_N up to the window's end",
       missing=f"{_NO_TOUCH}, or an aborted trial (unstable, protective stop, error)"),
    _o("contact_band_N", "N", F, NO, _CT, "max(metrics.settling_band · contact_force_N, noise_band_sigmas · σ "
       "of the force at rest before the first contact, 0.05 N): never widened by the oscillation it should show",
       missing=_NO_TOUCH),
    _o("contact_force_spread_N", "N", F, LO, _CT, "max |F − contact_force_N| over the steady window",
       missing="the trial ended before the steady window"),
    _o("contact_settled", "", B, HI, _CTASK, "contact_force_spread_N ≤ max(10 % of the closed form, 5 σ of the "
       "sensor's noise along the normal, 0.25 N): the contact force converged"),
    _o("contact_verdict", "", T, NO, _CTASK, "the simulated verdict: unstable (a guard ended the trial, or the contact "
       "force, not settled, still oscillates above the settled band at the window's end without decaying: its "
       "envelope kept more than half its first value), settled_late (not settled, decaying), or stable (settled)"),
    _o("contact_decay_time_s", "s", F, NO, "sdlrun.core.dynamics.contact.oscillation_decay", "1/λ of the contact "
       "force's oscillation envelope (peak-to-peak per 0.1 s block, log-linear fit) from first contact to the "
       "window's end", missing="no contact, or the envelope does not decay"),
    _o("contact_stable", "", B, HI, _CTASK, "simulated verdict as a boolean: contact_verdict is stable or settled_late "
       "(a slow decay is a stable loop); an unstable verdict is also the trial's outcome"),
    _o("predicted_stable", "", B, NO, _STAB, "analytic verdict of the trial: the spectral radius of the sampled loop "
       "< 1 in every phase it passes through — the free-space approach and retract (K_e = 0) and the contact "
       "(docs/contact.md)"),
    _o("predicted_limiting_phase", "", T, NO, _STAB, "the phase whose loop the analytic verdict fails in: contact, "
       "free space, or free space and contact", missing="predicted stable"),
    _o("free_space_spectral_radius", "", F, NO, _STAB, "max |eigenvalue| of the sampled loop with K_e = 0 (the "
       "approach and the retract)"),
    _o("stability_margin", "", F, NO, _STAB, "±|K_e* − K_e| / max(K_e*, K_e), K_e* the nearest stiffness where "
       "the analytic verdict changes, the sign the verdict's (> 0 stable); ±1: no boundary in 1 N/m to 10⁸ N/m (−1 "
       "also when the free-space loop is unstable: no stiffness helps the approach)"),
    _o("stability_spectral_radius", "", F, NO, _STAB, "max |eigenvalue| of the sampled contact loop's matrix Φ"),
    _o("critical_stiffness_N_m", "N/m", F, NO, _STAB, "K_e*: the nearest stiffness where the analytic verdict "
       "changes", missing="no boundary in 1 N/m to 10⁸ N/m"),
    _o("arm_mass_normal_kg", "kg", F, NO, "sdlrun.tasks.contact.arm_mass_along_kg", "the arm's operational-space "
       "mass along the normal, 1 / (nᵀ (J M⁻¹ Jᵀ)_vv n), at the last logged configuration (the model's m_a)"),
    _o("sensor_mass_kg", "kg", F, NO, "sdlrun.robot.model.ArmModel._distal_inertia", "the mass beyond the wrist "
       "F/T sensor (gripper, fingers, probe): the model's m_s"),
)

PATTERNS = (
    MetricPattern("force{i}_magnitude_N", "N", F, NO, "sdlrun.experiment.settings.dynamics.force_profile",
                  "the push forces[i]'s magnitude as drawn for this trial"),
    MetricPattern("force{i}_azimuth_deg", "deg", F, NO, "sdlrun.tasks.common.pulse_draws",
                  "the push forces[i]'s heading in the base's x-y plane as drawn"),
    MetricPattern("force{i}_start_s", "s", F, NO, "sdlrun.experiment.settings.dynamics.force_profile",
                  "the push forces[i]'s start as drawn (from its phase's start when tied to one)"),
)

ALL: tuple[Metric, ...] = RECORD + TABLE_I + TABLE_II + INTERACTION + GRASP + HOLD + CONTACT
_BY_NAME = {m.name: m for m in ALL}
if len(_BY_NAME) != len(ALL):
    raise RuntimeError("a metric is defined twice")

#: the console summary's metrics, in order (when the run has them)
CONSOLE = tuple(_BY_NAME[n] for n in (
    "pose_error_cm", "rot_error_deg", "looks", "max_deviation_cm", "recovered_deviation_cm", "final_deviation_cm",
    "model_rmse_pct_of_peak", "force_tracking_rmse_N", "recovery_time_s", "settling_time_s", "damping_ratio",
    "energy_dissipated_J", "apparent_M_kg", "apparent_B_Ns_m", "apparent_K_N_m", "apparent_lag_ms",
    "controller_M_kg", "peak_jerk_m_s3", "path_length_rad", "contact_force_N", "contact_force_closed_form_N",
    "contact_force_error_pct", "peak_impact_force_N", "time_to_steady_contact_s", "contact_stable",
    "predicted_stable"))
#: the per-trial columns ``simulate --verbose`` prints
VERBOSE = tuple(_BY_NAME[n] for n in (
    "trial", "outcome", "grasp_success", "pose_error_cm", "rot_error_deg", "path_length_rad", "max_deviation_cm",
    "recovered_deviation_cm", "final_deviation_cm", "model_rmse_pct_of_peak"))
#: the means in ``sweep.csv``
SWEEP = tuple(_BY_NAME[n] for n in ("grasp_success", "max_deviation_cm", "settling_time_s", "damping_ratio"))
#: the report's sweep figure: one panel per metric, with its axis label
SWEEP_FIGURE = tuple((_BY_NAME[n], label) for n, label in (
    ("max_deviation_cm", "max deviation (cm)"), ("settling_time_s", "settling time (s)"),
    ("recovery_time_s", "recovery time (s)"), ("damping_ratio", "identified ζ"),
    ("force_tracking_rmse_N", "force-tracking RMSE (N)"), ("energy_dissipated_J", "energy (J)"),
    ("peak_jerk_m_s3", "peak jerk (m/s³)"), ("grasp_success", "grasp success")))
