# yaml-language-server: $schema=../docs/experiment.schema.json
# The paper's first simulation case: the grasp with no external force (admittance inactive).
name: no_force
seed: 3
task: grasp
trials:
  count: 5
  object_position_range_m: [0.03, 0.05, 0.0]
controller:
  admittance: {M_d: 5.0, B_d: 50.0, K_d: 100.0}
forces: []
sim:
  max_duration_s: 20.0
