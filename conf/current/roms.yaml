# ROMS-backed current (docs/OCEAN.md). Every key is typed by auv_torchrl/ocean/config.py.
defaults:
  - base_current
  - _self_

kind: roms
path: null  # null = the packaged synthetic ROMS file of the letter region; or a file / list of files
intensity: 0.5  # m/s: mean horizontal speed over the operating box and the episode window; null = native
anchor_lon: 119.25
anchor_lat: 21.5
spatial_scale: 100.0  # 1 sim metre = 100 ROMS metres horizontally: the ~160 m task box spans ~16 km
time_scale: 60.0  # 1 sim second = 1 ROMS minute: a 150 s episode spans 2.5 h of the data
time_outside: error
bottom: log
