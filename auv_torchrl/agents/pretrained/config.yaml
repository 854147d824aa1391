seed: 0
device: auto
resume: null
init_from: stages/1ef4f603a934269a/checkpoints/checkpoint-000000240000
env:
  n_agents: 3
  offsets:
  - -3.0
  - 0.0
  - 3.0
  standoff: 2.0
  control_dt: 0.5
  physics_dt: 0.05
  max_steps: 300
  reward: shaped
  reward_weights:
    progress: 10.0
    success: 10.0
    lost: -5.0
    lateral: 0.1
  camera:
    size: 32
    backend: opengl
    fovy: 90.0
    pitch_deg: 60.0
    aim_at_pipe: true
    view_range: 12.0
    fog_start: 3.0
    fog_end: 15.0
    water: fog
    attenuation:
    - 0.4
    - 0.14
    - 0.12
    backscatter:
    - 0.14
    - 0.14
    - 0.14
  pipeline:
    length: 100.0
    diameter: 0.5
    n_bends: 2
    max_bend_deg: 30.0
    min_bend_deg: 10.0
    bend_radius: 15.0
    segment_length: 2.0
    route_seed: null
  auv:
    length: 1.6
    diameter: 0.25
    cruise_speed: 2.0
    sway_speed: 1.5
    heave_speed: 1.0
    linear_damping:
    - 20.0
    - 60.0
    - 60.0
    quadratic_damping:
    - 8.0
    - 200.0
    - 200.0
    angular_linear_damping:
    - 4.0
    - 30.0
    - 30.0
    angular_quadratic_damping:
    - 2.0
    - 20.0
    - 20.0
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
  box_margin: 20.0
current:
  kind: roms
  path: null
  intensity: 1.0
  intensity_range: null
  anchor_lon: 119.25
  anchor_lat: 21.5
  spatial_scale: 100.0
  time_scale: 60.0
  start_time: null
  time_outside: error
  space_outside: error
  bottom: log
  z0: 0.01
  depth_reference: local
  direction_deg: 0.0
  flip_v_prob: 0.0
  turbulence: 0.0
  turbulence_tau_s: 20.0
  components: []
  extra: {}
algo:
  name: discrete_sac
  lr: 0.0003
  batch_size: 64
  gamma: 0.98
  tau: 0.01
  alpha_init: 0.05
  target_entropy: null
  min_alpha: 0.0001
  max_alpha: null
  updates_per_batch: 16
  init_random_frames: 1000
  front_bias: 0.0
  critic_warmup_updates: 2000
model:
  cnn_channels:
  - 8
  - 16
  - 32
  mlp_cells:
  - 128
  - 128
  position_scale: 0.02
  height_scale: 0.5
collector:
  total_frames: 100000
  frames_per_batch: 200
  num_workers: 2
  sync: true
  torch_threads: 1
  start_intensity: null
  start_frames: 0
  flip_current_v: 0.5
  policy_device: cpu
  backend: local
  envs_per_worker: 1
ray:
  address: null
  num_cpus_per_worker: 1.0
buffer:
  size: 140000
  compact: true
  scratch_dir: null
eval:
  episodes: 10
  every_frames: 10000
  output: null
  seed_offset: 1000000
  video: false
  torch_threads: 1
  intensity: 0.5
logger:
  backend: csv
  project: auv-torchrl
  group: null
  mode: offline
  log_every_frames: 1000
checkpoint:
  every_frames: 10000
  keep: 3
  save_buffer: true
recipe:
  name: table1
  policy: sac
  start_intensity: 0.5
  start_frames: 240000
  warm_frames: 100000
  warmup_updates: 2000
  flip: 0.5
  select: policy
  val_episodes: 50
  val_intensities:
  - 0.25
  - 0.5
  - 0.75
  - 1.0
  val_seed_offset: 2000000
  keep: 3
  episodes: 150
  eval_intensities:
  - 0.25
  - 0.5
  - 0.75
  - 1.0
  stage_dir: null
  eval_workers: 2
