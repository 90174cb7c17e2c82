# yaml-language-server: $schema=../docs/experiment.schema.json
# The human-effort study on its own (issue 38, part 3): the paper's gains, no push, one minimum-jerk
# reach of 5 cm by a simulated hand with the admittance and with each named baseline (free drive, the
# paper's gains, a high-damping admittance of a stated B_d, stop-and-guide; the stiff servo as a bound),
# the reduction curve over the baseline's damping, repeated with two more hands. effort.csv, manifest.json.
name: effort_study
seed: 3
task: hold
controller:
  admittance: {M_d: 5.0, B_d: 50.0, K_d: 100.0}
forces: []
trials:
  count: 1
sim:
  max_duration_s: 1.0
output:
  plots: none
effort:
  enabled: true
  baseline: high_damping      # effort_reduction_pct: admittance vs a high-damping admittance of B_d below
  high_damping_B_Ns_m: 200.0  # the baseline's damping, a number (M_d, K_d as configured)
  pull_distance_m: 0.05       # a minimum-jerk reach of 5 cm in 1 s (Flash & Hogan 1985), then a 0.5 s hold
  reach_duration_s: 1.0
  hold_s: 0.5
  hand_stiffness_N_m: 2000.0  # the headline's hand (a firm grip)
  hand_damping_Ns_m: 100.0
  curve_damping_Ns_m: [25, 50, 75, 100, 150, 200, 300, 400]   # the reduction curve over the baseline's damping
  hands:                      # the sweep over hand models
    - {stiffness_N_m: 400.0, damping_Ns_m: 20.0}    # a relaxed grip
    - {stiffness_N_m: 20000.0, damping_Ns_m: 20.0}  # a stiff grip with little damping: oscillates (flagged)
