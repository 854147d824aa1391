defaults:
  - base_model
  - _self_

cnn_channels: [8, 16, 32]
mlp_cells: [128, 128]
position_scale: 0.02
height_scale: 0.5  # z (1-6.5 m in the lost-track band) -> O(1); x, y use position_scale
