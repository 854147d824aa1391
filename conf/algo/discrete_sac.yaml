defaults:
  - base_algo
  - _self_

name: discrete_sac
