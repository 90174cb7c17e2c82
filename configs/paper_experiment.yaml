# yaml-language-server: $schema=../docs/experiment.schema.json
# The paper's hardware experiment, in simulation: up to 10 N along +y, then 18 N along -y,
# during the approach; the arm yields, resumes its plan and grasps.
name: paper_experiment
seed: 2
task: grasp
trials:
  count: 5
  object_position_range_m: [0.03, 0.05, 0.0]
  object_yaw_range_deg: 10.0
controller:
  admittance: {M_d: 5.0, B_d: 50.0, K_d: 100.0}
  on_release: resume
forces:
  - {direction: +y, magnitude_N: 10.0, start_s: 1.0, duration_s: 1.5, shape: ramp, ramp_s: 0.1}
  - {direction: -y, magnitude_N: 18.0, start_s: 4.0, duration_s: 1.5, shape: ramp, ramp_s: 0.1}
sim:
  max_duration_s: 25.0
effort:
  enabled: true   # effort_reduction_pct: operator pull with admittance vs stiff (docs/metrics.md)
