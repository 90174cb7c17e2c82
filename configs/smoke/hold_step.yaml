# yaml-language-server: $schema=../../docs/experiment.schema.json
# CI smoke: 12 N along -y for 1 s while holding the start pose, 4 s simulated.
name: smoke_hold_step
seed: 11
task: hold
controller:
  admittance: {M_d: 5.0, B_d: 50.0, K_d: 100.0}
forces:
  - {direction: -y, magnitude_N: 12.0, start_s: 0.5, duration_s: 1.0, shape: ramp, ramp_s: 0.05}
sim:
  max_duration_s: 4.0
output:
  plots: all
effort:
  enabled: true   # effort_reduction_pct: a minimum-jerk reach, admittance vs a high-damping admittance (docs/metrics.md)
