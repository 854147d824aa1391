# csv's settings, written by TensorBoard's logger instead
defaults:
  - csv
  - _self_

backend: tensorboard
