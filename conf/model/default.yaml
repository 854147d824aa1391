defaults:
  - base_model
  - _self_

cnn_channels: [8, 16, 32]
mlp_cells: [128, 128]
position_scale: 0.02
