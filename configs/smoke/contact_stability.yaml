# yaml-language-server: $schema=../../docs/experiment.schema.json
# A 2-point smoke of the stability map (the tests run it): one point stable in theory and in
# simulation (M_d = 5 kg on 3000 N/m, no delay), one unstable in both (10 ms of sensor delay on a
# 30 000 N/m surface).
name: contact_stability_smoke
seed: 24
task: contact
controller:
  admittance: {M_d: 5.0, B_d: 50.0, K_d: 100.0}
contact:
  approach_s: 1.0
  press_s: 2.0
  retract_s: 0.5
  steady_window_s: 0.5
sim:
  max_duration_s: 3.5
output:
  plots: none
sweep:
  mode: zip
  parameters:
    sensor.latency_s: [0.0, 0.01]
    contact.stiffness_N_m: [3000.0, 30000.0]
