#!/bin/bash
# per-AUV choice: export candidates, validate the ones not yet validated (PROTOCOL.md)
set -euo pipefail
cd /work/main
source launch/common.sh
R=/work/runs; P=$R/pool; V=/work/main/docs/results/experiments-2026-12-14/validation
exp() { [[ -f "$P/$1/policy.pt" ]] || $PY -m auv_torchrl.training.export "$2" "$P/$1" > /dev/null; }
exp mt_230k $R/mt_resume/checkpoints/checkpoint-000000230000
exp mt_240k $R/mt_resume/checkpoints/checkpoint-000000240000
for i in 0.25 0.5 0.75 1.0; do for k in 130 140; do
  exp d${i}_${k}k $R/table1_default/train/i${i}_s0/checkpoints/checkpoint-000000${k}000; done; done
exp x075_230k $R/x240_i0.75/checkpoints/checkpoint-000000230000
exp x075_240k $R/x240_i0.75/checkpoints/checkpoint-000000240000
exp cur075_90k $R/curriculum/train/i0.75_s0/checkpoints/checkpoint-000000090000
exp cur075_100k $R/curriculum/train/i0.75_s0/checkpoints/checkpoint-000000100000
exp x1_160k $R/x240_i1.0/checkpoints/checkpoint-000000160000
exp x1_170k $R/x240_i1.0/checkpoints/checkpoint-000000170000
exp cur1_90k $R/cur_i1.0/checkpoints/checkpoint-000000090000
exp cur1_100k $R/cur_i1.0/checkpoints/checkpoint-000000100000
echo exported; date -u
{
  for c in mt_230k mt_240k d0.25_130k d0.25_140k; do echo "$P/$c 0.25 $P/val/${c}_i0.25.json"; done
  for c in d0.5_130k d0.5_140k; do echo "$P/$c 0.5 $P/val/${c}_i0.5.json"; done
  for c in mt_230k mt_240k d0.75_130k d0.75_140k cur075_90k cur075_100k; do echo "$P/$c 0.75 $P/val/${c}_i0.75.json"; done
  for c in mt_240k d1.0_130k d1.0_140k x1_160k x1_170k cur1_90k cur1_100k; do echo "$P/$c 1.0 $P/val/${c}_i1.0.json"; done
} | while read -r d i o; do [[ -f "$o" ]] || echo "$d $i $o"; done \
  | EVAL_JOBS=2 EPISODES=50 EVAL_ARGS="eval.seed_offset=2000000" eval_all
echo validated; date -u
