defaults:
  - base_model
  - _self_

cnn_channels: [16, 32, 32]
mlp_cells: [256, 256]
position_scale: 0.02
