#!/usr/bin/env bash
# Which AUV training leaves weak: its slot (index, seed) or its side of the pipe? Seed 5, make train's recipe at
# 0.5 m/s for 140k frames (auv-train defaults: 32x32 OpenGL cameras, roms current, 2 workers), code of ef4d9c4.
#   control: seed 5's base stage (docs/results/procedure-2026-12-14/seed5/dea1163: the same recipe to 240k)
#   mirror:  the formation mirrored, AUV1 at +3 m (left of the route), AUV3 at -3 m (right)
#   uniS:    the formation as usual, the ROMS current replaced by a uniform 0.5 m/s one towards the south
#   start025: as usual, the first 60k frames collected at 0.25 m/s (collector.start_intensity)
#   flip:     as usual, the current's v negated in half the training episodes (collector.flip_current_v=0.5)
# then each run's final policy on seed 5's 50 validation episodes (launch/common.sh's eval_checkpoint: the run's
# own env and current, env seeds 2000005..), and end reasons (ends.py).
set -euo pipefail
cd "$(dirname "$0")/../../.."
OUT=${OUT:-/work/runs/mirror}
export MUJOCO_GL=egl PYOPENGL_PLATFORM=egl AUV_NO_PROGRESS=1
T="current.intensity=0.5 seed=5 collector.total_frames=140000 logger=csv checkpoint.keep=3"
.venv/bin/python -m auv_torchrl.train $T 'env.offsets=[3.0,0.0,-3.0]' hydra.run.dir=$OUT/s5
.venv/bin/python -m auv_torchrl.train $T current=uniform current.direction_deg=270 hydra.run.dir=$OUT/s5_uniS
.venv/bin/python -m auv_torchrl.train $T collector.start_intensity=0.25 collector.start_frames=60000 \
  hydra.run.dir=$OUT/s5_start025
python3 docs/results/side-2026-12-22/curve.py /work/runs/s5_dea1163/train/i0.5_s5 $OUT/s5 $OUT/s5_uniS $OUT/s5_start025
source launch/common.sh
export EPISODES=50 EVAL_ARGS="eval.seed_offset=2000000"
eval_checkpoint $OUT/s5 0.5 $OUT/val_s5_mirror_140k.json
eval_checkpoint $OUT/s5_uniS 0.5 $OUT/val_s5_uniS_140k_uniS.json
EVAL_ARGS="eval.seed_offset=2000000 current.kind=roms current.direction_deg=0.0" \
  eval_checkpoint $OUT/s5_uniS 0.5 $OUT/val_s5_uniS_140k_roms.json
eval_checkpoint $OUT/s5_start025 0.5 $OUT/val_s5_start025_140k.json
# 2026-12-22, 57a7fb2: each outer AUV in both roles
.venv/bin/python -m auv_torchrl.train $T collector.flip_current_v=0.5 hydra.run.dir=$OUT/s5_flip
eval_checkpoint $OUT/s5_flip 0.5 $OUT/val_s5_flip_140k.json
python3 docs/results/side-2026-12-22/curve.py $OUT/s5_flip
