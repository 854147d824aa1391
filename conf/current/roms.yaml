# ROMS-backed current (docs/OCEAN.md). Schema: CurrentConfig in auv_torchrl/ocean/config.py; every value is here.
defaults:
  - base_current
  - _self_

kind: roms
path: null  # null = the packaged synthetic ROMS file of the letter region; or a file / list of files
intensity: 0.5  # m/s: mean horizontal speed over the operating box and the episode window; null = native
intensity_range: null  # [lo, hi]: each episode's intensity drawn uniformly
anchor_lon: 119.25
anchor_lat: 21.5
spatial_scale: 100.0  # 1 sim metre = 100 ROMS metres horizontally: the ~160 m task box spans ~16 km
time_scale: 60.0  # 1 sim second = 1 ROMS minute: a 150 s episode spans 2.5 h of the data
start_time: null  # null = drawn per episode
time_outside: error
space_outside: error
bottom: log
z0: 0.01
depth_reference: local
direction_deg: 0.0  # uniform/tidal only
flip_v_prob: 0.0
turbulence: 0.0
turbulence_tau_s: 20.0
components: []  # kind=sum only
extra: {}
