# yaml-language-server: $schema=../docs/experiment.schema.json
# A self-driving-lab workcell where planning matters (issue 28): the book stands in a shelf
# compartment (side walls, a back wall, a board above; the board's height drawn per trial), with
# instruments and racks on the bench between the observation pose and the shelf (which of them are
# there is drawn per trial), after the mobile base docked with an error of up to +-2 cm and +-3 deg
# (the bench moves relative to the robot; vision finds the book where it is). The shelf and the
# instruments are in the lab's map, so the planner avoids them; a bottle that is not in the map stands
# on the bench in some trials (the protective stop and the replan are exercised).
#   sdlrun simulate configs/bench_lab.yaml --workers 2 && sdlrun report results/bench_lab/<run>
name: bench_lab
seed: 28
task: grasp
trials:
  count: 200
  object_position_range_m: [0.01, 0.02, 0.0]
  object_yaw_range_deg: 5.0
  docking_error_m: [0.02, 0.02]
  docking_error_deg: 3.0
  light_ambient_range: [0.4, 0.9]
  light_diffuse_range: [0.2, 0.6]
object:
  size_m: [0.03, 0.15, 0.21]
  texture: astronaut
  position_m: [0.55, 0.0, 0.0]
  shelf:
    side_gap_m: 0.12
    back_gap_m: 0.03
    board_clearance_m: 0.45
    board_clearance_range_m: 0.05
    depth_m: 0.16
  distractors:
    - kind: box                               # a tall rack on the robot's left, beside the way to the shelf
      size_m: [0.10, 0.12, 0.36]
      position_m: [0.36, 0.20]
      position_range_m: [0.03, 0.03]
      yaw_range_deg: 10.0
      clearance_m: 0.0
      probability: 0.9
    - kind: box                               # a centrifuge on the right
      size_m: [0.20, 0.20, 0.20]
      position_m: [0.34, -0.26]
      position_range_m: [0.03, 0.03]
      yaw_range_deg: 10.0
      clearance_m: 0.0
      probability: 0.7
    - kind: box                               # a low tube rack in front of the shelf
      size_m: [0.08, 0.18, 0.06]
      position_m: [0.40, 0.0]
      position_range_m: [0.02, 0.03]
      clearance_m: 0.0
      probability: 0.5
    - kind: box                               # a bottle nobody put in the map
      size_m: [0.06, 0.06, 0.20]
      position_m: [0.42, 0.16]
      position_range_m: [0.03, 0.03]
      clearance_m: 0.0
      known: false
      probability: 0.15
camera:
  depth: {profile: realsense_d435}
  pixel_noise_std: 3.0
controller:
  admittance: {M_d: 5.0, B_d: 50.0, K_d: 100.0}
  on_release: resume
  virtual_wall: {enabled: true}               # the push yields the arm up to the mapped racks, not into them
                                              # (without it 9/200 trials ended in a protective stop there)
planner:
  algorithm: rrt_star
  singular_floor: 0.03                        # plans keep off singularities: the observation pose is 7 mm from the
                                              # shoulder's, and paths through it let a push flip the arm's IK branch
  velocity_scale: 0.15
  attempts: 8                                 # seeded RRT* restarts: goals deep in the compartment are found by
                                              # few trees (with 2: 9/200 plans failed)
  time_limit_s: 240.0                         # a cap only, shared by the attempts: the iteration budget ends the
                                              # searches (reproducible under load; at 5 s, 11/200 plans ended
                                              # on the clock)
forces:
  - {direction: random_horizontal, magnitude_N: [8.0, 15.0], phase: transit, start_s: [0.2, 1.8],
     duration_s: 1.0, shape: ramp, ramp_s: 0.1}
sim:
  max_duration_s: 40.0
output:
  plots: first
