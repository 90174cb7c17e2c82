# yaml-language-server: $schema=../docs/experiment.schema.json
# The stability map of the contact task: virtual mass M_d x environment stiffness K_e x sensor
# delay tau (4 x 5 x 3 = 60 points, one trial each; no push: the impact of the approach excites
# the loop). Each point's metrics carry the analytic verdict of the sampled loop
# (predicted_stable, stability_margin: docs/contact.md) beside the simulated one (contact_stable);
# RUN/stability.csv has one row per point and `sdlrun report RUN` draws the map per latency.
# ~45 s with 1 worker, ~25 s with --workers 2 on 2 cores (benchmarks/bench_contact_stability.py).
name: contact_stability
seed: 24
task: contact
trials:
  count: 1
controller:
  admittance: {M_d: 5.0, B_d: 50.0, K_d: 100.0}
contact:
  surface: table
  stiffness_N_m: 5000.0
  damping_Ns_m: 10.0
  gap_m: 0.04
  depth_m: 0.05
  approach_s: 1.5
  press_s: 4.0
  retract_s: 1.0
sim:
  max_duration_s: 6.5
output:
  plots: none
sweep:
  mode: grid
  parameters:
    sensor.latency_s: [0.0, 0.004, 0.01]
    controller.admittance.M_d: [1.0, 2.0, 5.0, 10.0]
    contact.stiffness_N_m: [1000.0, 3000.0, 10000.0, 30000.0, 100000.0]
