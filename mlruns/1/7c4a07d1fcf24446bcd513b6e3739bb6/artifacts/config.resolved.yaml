name: smoke_hold_step.p001
seed: 11
task: hold
trials:
  count: 1
  object_position_range_m:
  - 0.0
  - 0.0
  - 0.0
  object_yaw_range_deg: 0.0
  camera_noise_scale: 1.0
  light_ambient_range: null
  light_diffuse_range:
  - 0.2
  - 0.5
robot:
  model: ur5e
  base_position_m:
  - 0.0
  - 0.0
  - 0.0
  base_yaw_deg: 0.0
  mount_height_m: 0.45
  start_joints_rad:
  - 0.0
  - -1.9
  - 1.9
  - -1.571
  - -1.571
  - 0.0
  joint_velocity_limits_rad_s:
  - 3.141592653589793
  - 3.141592653589793
  - 3.141592653589793
  - 3.141592653589793
  - 3.141592653589793
  - 3.141592653589793
  joint_torque_limits_Nm:
  - 150.0
  - 150.0
  - 150.0
  - 28.0
  - 28.0
  - 28.0
  joint_friction_Nm: 0.0
  joint_damping_Nms: 0.0
gripper:
  model: hand_e
  stroke_m: 0.05
  force_N: 100.0
  mass_kg: 1.0
  finger_mass_kg: 0.05
object:
  size_m:
  - 0.03
  - 0.15
  - 0.21
  texture: astronaut
  position_m:
  - 0.55
  - 0.0
  - 0.0
  yaw_deg: 0.0
  mass_kg: 0.45
  friction: 1.0
  distractors: []
camera:
  mount: eye_in_hand
  observe_eye_m:
  - 0.2
  - 0.1
  - 0.55
  observe_target_m:
  - 0.535
  - 0.0
  - 0.36
  offset_xyz_m:
  - 0.0
  - -0.07
  - 0.03
  offset_rpy_deg:
  - 0.0
  - 0.0
  - 0.0
  world_xyz_m:
  - 0.0
  - 0.0
  - 1.0
  world_rpy_deg:
  - 0.0
  - 0.0
  - 0.0
  width: 640
  height: 480
  fov_v_deg: 42.0
  near_m: 0.05
  far_m: 3.0
  depth_noise_std_m: 0.0
  pixel_noise_std: 0.0
  depth:
    profile: ideal
    baseline_m: 0.0
    subpixel: 0.0
    focal_px: 1.0
    min_z_m: 0.0
    edge_invalid_px: 0
    edge_jump_m: 0.05
    dark_threshold: 0
    specular_threshold: 256
  renderer: tiny
vision:
  detector: sift
  matcher: flann
  ratio: 0.75
  ransac_reproj_px: 4.0
  min_inliers: 15
  max_features: 2000
  pose_method: plane_fit
  image_scale: 0.4
  fallback_scale: 0.7
  correct_position_cm: 2.0
  correct_rotation_deg: 10.0
  retry_viewpoints:
  - eye_m:
    - 0.22
    - 0.22
    - 0.58
    target_m:
    - 0.55
    - 0.0
    - 0.36
  - eye_m:
    - 0.22
    - -0.18
    - 0.58
    target_m:
    - 0.55
    - 0.0
    - 0.36
  - eye_m:
    - 0.32
    - 0.05
    - 0.72
    target_m:
    - 0.55
    - 0.0
    - 0.36
  max_tilt_deg: 20.0
  plausible_margin_m: 0.1
  frames: 40
  negative_share: 0.25
  distance_range_m:
  - 0.4
  - 0.6
  off_normal_range_deg:
  - 0.0
  - 40.0
  distractor_texture: coffee
  overlays: 4
  light_ambient_range:
  - 0.45
  - 0.8
  light_diffuse_range:
  - 0.2
  - 0.5
  occlusion_share: 0.2
  occlusion_width_range:
  - 0.15
  - 0.3
planner:
  algorithm: rrt_star
  max_iterations: 5000
  refine_iterations: 0
  time_limit_s: 5.0
  range_rad: 1.0
  goal_bias: 0.2
  check_resolution_rad: 0.01
  recheck_resolution_rad: 0.005
  joint_window_rad: 1.0
  collision_margin_m: 0.01
  simplify: true
  straight_line_first: true
  velocity_scale: 0.25
  acceleration_rad_s2: 1.5
  max_replans: 2
  attempts: 2
ik:
  damping: 0.05
  tolerance_m: 0.0001
  tolerance_rad: 0.001
  max_iterations: 200
  restarts: 8
  max_step_rad: 0.5
grasp:
  pregrasp_offset_m: 0.08
  depth_m: 0.02
  approach_speed_m_s: 0.05
  close_s: 0.6
  lift_m: 0.1
  lift_s: 1.5
  hold_s: 1.0
  success_lift_m: 0.05
  recovery_tolerance_m: 0.005
  recovery_timeout_s: 8.0
  release_threshold_N: 1.0
  push_threshold_N: 3.0
  release_hold_s: 0.2
  contact_stop_N: 150.0
  contact_force_N: 6.0
  contact_window_m: 0.03
  refine_from_depth: true
  monitor_filter_hz: 5.0
controller:
  rate_hz: 500.0
  mode: pid
  admittance:
    M_d: 5.0
    B_d: 60.0
    K_d: 100.0
    discretisation: zoh
  enabled: true
  task_gain_1_s: 30.0
  dls_damping: 0.01
  dls_damping_max: 0.1
  manipulability_threshold: 0.01
  pid:
    kp: 300.0
    ki: 22500.0
    kd: 0.0
  on_release: resume
  force_filter_hz: 40.0
  force_deadband_N: 0.0
  latency_s: 0.0
  protective_stop_N: 60.0
  limit_violation_s: 0.1
  settle_s: 0.8
  tare_s: 0.5
sensor:
  profile: ideal
  noise_std_N: 0.0
  bias_N: 0.0
  drift_N_s: 0.0
  rate_hz: 10000.0
  latency_s: 0.0
  quantum_N: 0.0
  range_N: 1000000000.0
forces:
- direction:
  - -0.0
  - -1.0
  - -0.0
  magnitude_N: 12.0
  start_s: 0.5
  duration_s: 1.0
  shape: ramp
  ramp_s: 0.05
  phase: null
sim:
  dt_s: 0.002
  max_duration_s: 4.0
  trial_timeout_s: 900.0
  gui: false
  solver_iterations: 50
hold:
  move_m:
  - 0.0
  - 0.0
  - 0.0
  move_start_s: 0.0
  move_duration_s: 1.0
metrics:
  savgol_window_s: 0.05
  savgol_polyorder: 3
  recovery_band: 0.05
  settling_band: 0.02
  band_floor_m: 0.002
  force_threshold_N: 0.5
effort:
  enabled: false
  pull_distance_m: 0.05
  direction:
  - 0.0
  - -1.0
  - 0.0
  hand_stiffness_N_m: 400.0
  hand_damping_Ns_m: 20.0
  hand_speed_m_s: 0.1
  force_limit_N: 30.0
  time_limit_s: 4.0
sweep: null
output:
  dir: null
  plots: none
  timeseries_format: csv
  mlflow_uri: null
