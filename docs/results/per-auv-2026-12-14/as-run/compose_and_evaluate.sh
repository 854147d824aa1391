#!/bin/bash
# per-AUV choice (PROTOCOL.md): compose per intensity, evaluate on Table 1 episodes and the confirmation set
set -euo pipefail
cd /work/main
source launch/common.sh
P=/work/runs/pool; V=/work/main/docs/results/experiments-2026-12-14/validation; W=$P/val
sel() { local i="$1"; shift; [[ -f "$P/sel_i$i/chosen.json" ]] || $PY -m auv_torchrl.training.select "$P/sel_i$i" "$@"; }
sel 0.25 $W/mt_230k_i0.25.json $W/mt_240k_i0.25.json $W/d0.25_130k_i0.25.json $W/d0.25_140k_i0.25.json
sel 0.5 $V/policy0.5_230k_i0.5.json $V/policy0.5_240k_i0.5.json $W/d0.5_130k_i0.5.json $W/d0.5_140k_i0.5.json
sel 0.75 $W/mt_230k_i0.75.json $W/mt_240k_i0.75.json $W/d0.75_130k_i0.75.json $W/d0.75_140k_i0.75.json \
  $V/run0.75_230k_i0.75.json $V/run0.75_240k_i0.75.json $W/cur075_90k_i0.75.json $W/cur075_100k_i0.75.json
sel 1.0 $V/policy0.5_230k_i1.0.json $W/mt_240k_i1.0.json $W/d1.0_130k_i1.0.json $W/d1.0_140k_i1.0.json \
  $W/x1_160k_i1.0.json $W/x1_170k_i1.0.json $W/cur1_90k_i1.0.json $W/cur1_100k_i1.0.json \
  $V/warmstart1.0_90k_i1.0.json $V/warmstart1.0_100k_i1.0.json \
  $V/warmstart1.0_critic_warmup_90k_i1.0.json $V/warmstart1.0_critic_warmup_100k_i1.0.json
date -u; echo composed
todo() { while read -r d i o; do [[ -f "$o" ]] || echo "$d $i $o"; done; }
for i in 0.25 0.5 0.75 1.0; do echo "$P/sel_i$i $i $P/table1/sel_i$i/eval.json"; done | todo \
  | EVAL_JOBS=2 EVAL_LABEL=sac-per-auv eval_all
date -u; echo table1 done
for i in 0.25 0.5 0.75 1.0; do echo "$P/sel_i$i $i $P/confirm/sel_i$i/eval.json"; done | todo \
  | EVAL_JOBS=2 EVAL_LABEL=sac-per-auv EVAL_ARGS="eval.seed_offset=3000000" eval_all
for i in 0.25 0.5 0.75 1.0; do echo "/work/runs/mt_230k $i $P/confirm/mt_230k_i$i/eval.json"; done | todo \
  | EVAL_JOBS=2 EVAL_ARGS="eval.seed_offset=3000000" eval_all
date -u; echo confirm done
