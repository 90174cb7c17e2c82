# yaml-language-server: $schema=../docs/experiment.schema.json
# The human-effort study on its own (issue 23, part 4): the paper's gains, no push, one pull of 5 cm
# by a simulated hand with the admittance and with each baseline (free drive, a high-damping
# admittance, the stiff servo as a bound), repeated with two stiffer hands. effort.csv, manifest.json.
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
  baseline: high_damping      # effort_reduction_pct: admittance vs B_d x high_damping_factor
  high_damping_factor: 4.0
  hand_stiffness_N_m: 400.0   # the headline's hand (a relaxed grip)
  hand_damping_Ns_m: 20.0
  hands:                      # the sweep over hand models
    - {stiffness_N_m: 2000.0, damping_Ns_m: 40.0}
    - {stiffness_N_m: 20000.0, damping_Ns_m: 20.0}   # a stiff grip with little damping: oscillates (flagged)
