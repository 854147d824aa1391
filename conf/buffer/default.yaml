defaults:
  - base_buffer
  - _self_

size: 140000  # the whole default run fits: nothing is overwritten
compact: true
scratch_dir: null  # null: <run dir>/replay
