# yaml-language-server: $schema=../docs/experiment.schema.json
# The paper's hardware experiment, in simulation with hardware-like sensing: a person pushes up to
# 10 N along +y during the transit, then 18 N along -y during the descent; the arm yields, resumes
# its plan and grasps. The wrist force comes through the UR5e's built-in F/T sensor profile
# (noise, bias, drift, 500 Hz, 2 ms latency, 50 N range), torques act one control period late, and
# depth through a RealSense D435-class profile (docs/sensors.md).
name: paper_experiment
seed: 2
task: grasp
trials:
  count: 5
  object_position_range_m: [0.03, 0.05, 0.0]
  object_yaw_range_deg: 10.0
camera:
  depth: {profile: realsense_d435}     # depth error ~ z^2, invalid pixels at edges, dark and bright patches
  pixel_noise_std: 2.0                 # colour noise (0..255)
sensor:
  profile: ur5e_builtin                # every figure of the profile; override any field here
controller:
  admittance: {M_d: 5.0, B_d: 50.0, K_d: 100.0}
  on_release: resume
  latency_s: 0.002                     # one 500 Hz cycle from command to torque
planner:
  straight_line_first: false           # the paper's RRT* plans every motion (the shortcut is an option)
  velocity_scale: 0.15                 # a transit long enough for the 1.5 s push
grasp:
  push_threshold_N: 5.0                # above the built-in sensor's noise (sigma 1.75 N before filtering)
  release_threshold_N: 2.0
forces:
  - {direction: +y, magnitude_N: 10.0, phase: transit, start_s: 0.5, duration_s: 1.5, shape: ramp, ramp_s: 0.1}
  - {direction: -y, magnitude_N: 18.0, phase: descent, start_s: 0.3, duration_s: 1.5, shape: ramp, ramp_s: 0.1}
sim:
  max_duration_s: 25.0
effort:
  enabled: true   # effort_reduction_pct per baseline (docs/metrics.md)
