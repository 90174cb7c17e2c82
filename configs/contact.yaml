# yaml-language-server: $schema=../docs/experiment.schema.json
# Contact with a compliant surface: the tool's ball probe moves down under admittance to a
# reference 5 cm beyond a table pad 4 cm below it, presses, is pushed down by the person (8 N for
# 1 s), and retracts. The surface is a PyBullet soft contact (K_e = 5000 N/m, D_e = 10 N s/m).
# Springs in series: the steady force is K_d K_e / (K_d + K_e) * depth = 100*5000/5100*0.05 = 4.90 N.
name: contact
seed: 11
task: contact
trials:
  count: 1
controller:
  admittance: {M_d: 5.0, B_d: 50.0, K_d: 100.0}
contact:
  surface: table            # table: a pad under the tool (normal +z); wall: ahead of it (normal -x)
  stiffness_N_m: 5000.0     # K_e
  damping_Ns_m: 10.0        # D_e
  friction: 0.5
  gap_m: 0.04               # probe to surface at the start pose
  depth_m: 0.05             # the reference beyond the surface
  approach_s: 1.5
  press_s: 4.0
  retract_s: 1.0
  steady_window_s: 0.5      # contact_force_N: mean over the last 0.5 s before the push
forces:
  - {direction: -z, magnitude_N: 8.0, start_s: 2.5, duration_s: 1.0, shape: ramp, ramp_s: 0.1, phase: press}
sim:
  max_duration_s: 6.5
output:
  plots: all
