# The simulated task: three AUVs over a seabed pipeline (docs/SIM.md). Schema: EnvConfig in
# auv_torchrl/sim/config.py, which names and types these keys; every value is here.
defaults:
  - base_env
  - _self_

n_agents: 3
offsets: [-3.0, 0.0, 3.0]  # m, + left of the pipe: one formation slot per AUV
standoff: 2.0              # d_TH: vertical distance to the pipe top (m)
control_dt: 0.5            # s per action
physics_dt: 0.05           # s per MuJoCo step
max_steps: 300             # actions per episode (150 s)
reward: shaped             # shaped | paper_literal
reward_weights:            # the `shaped` preset's weights
  progress: 10.0
  success: 10.0
  lost: -5.0
  lateral: 0.1
camera:
  size: 64                 # pixels (auv-train composes 32: conf/config.yaml)
  backend: opengl          # opengl | raycast
  fovy: 90.0
  pitch_deg: 60.0
  aim_at_pipe: true
  view_range: 12.0
  fog_start: 3.0
  fog_end: 15.0
  water: fog               # raycast only: fog | exponential
  attenuation: [0.40, 0.14, 0.12]  # exponential water, 1/m per (R, G, B)
  backscatter: [0.14, 0.14, 0.14]
pipeline:
  length: 100.0
  diameter: 0.5
  n_bends: 2
  max_bend_deg: 30.0
  min_bend_deg: 10.0
  bend_radius: 15.0
  segment_length: 2.0
  route_seed: null         # null: a new route each episode
auv:
  length: 1.6
  diameter: 0.25
  cruise_speed: 2.0
  sway_speed: 1.5
  heave_speed: 1.0
  linear_damping: [20.0, 60.0, 60.0]      # (surge, sway, heave)
  quadratic_damping: [8.0, 200.0, 200.0]
  angular_linear_damping: [4.0, 30.0, 30.0]  # (roll, pitch, yaw)
  angular_quadratic_damping: [2.0, 20.0, 20.0]
  mass: 80.0
  metacentric_height: 0.05
  pressure_centre_height: 0.01
  fin_yaw_gain: 5.0
  start_jitter: 0.5
  start_yaw_jitter_deg: 5.0
thresholds:
  max_lateral: 6.0
  min_vertical: 0.5
  max_vertical: 6.0
  success_radius: 3.0
box_margin: 20.0           # m around the route: the current field's operating box
