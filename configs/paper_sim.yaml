# yaml-language-server: $schema=../docs/experiment.schema.json
# The paper's simulation study: vision finds the book cover, RRT* plans the grasp, and during
# the transit to the pre-grasp a person pushes the tool with 12 N along -y for 2 s (M=5, B=50, K=100).
# The push is tied to the transit (forces[0].phase) and the transit is slowed (planner.velocity_scale
# 0.15, ~3.5-4 s instead of ~2.5 s) so the whole 2 s push, and its release, happen while the arm
# follows its plan: the paper's condition (12 N for 2 s) is kept rather than shortening the push.
name: paper_sim
seed: 1
task: grasp
trials:
  count: 5
  object_position_range_m: [0.03, 0.05, 0.0]   # +- uniform around object.position_m
  object_yaw_range_deg: 10.0
object:
  size_m: [0.03, 0.15, 0.21]                   # thickness, width, height (upright book)
  texture: astronaut                            # scikit-image photograph (or an image path)
  position_m: [0.55, 0.0, 0.0]                 # holder centre, base frame (z: above the table top)
  mass_kg: 0.45
camera:
  mount: eye_in_hand
  width: 640
  height: 480
  fov_v_deg: 42.0
vision:
  detector: sift
  matcher: flann
  pose_method: plane_fit
planner:
  algorithm: rrt_star
  straight_line_first: false                   # the paper's planner plans every motion (the shortcut is an option)
  velocity_scale: 0.15                         # of the joint velocity limits: a longer transit for the push
controller:
  admittance: {M_d: 5.0, B_d: 50.0, K_d: 100.0}
  on_release: resume
forces:
  - {direction: -y, magnitude_N: 12.0, phase: transit, start_s: 0.5, duration_s: 2.0, shape: ramp, ramp_s: 0.05}
sim:
  dt_s: 0.002
  max_duration_s: 20.0
effort:
  enabled: true   # effort_reduction_pct: a minimum-jerk reach, admittance vs a high-damping admittance (docs/metrics.md)
