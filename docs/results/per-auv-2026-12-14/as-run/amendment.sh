#!/bin/bash
# amendment (PROTOCOL.md): wsc_i1.0 resumed to 200k, its 3 kept checkpoints added at 1.0 m/s (sel2_i1.0)
set -euo pipefail
cd /work/main
source launch/common.sh
P=/work/runs/pool; V=/work/main/docs/results/experiments-2026-12-14/validation; W=$P/val; R=/work/runs
while pgrep -f "resume=/work/runs/wsc_i1.0_more" > /dev/null; do sleep 10; done
date -u; echo training ended
for k in 180 190 200; do
  [[ -f $P/wscm_${k}k/policy.pt ]] || $PY -m auv_torchrl.training.export $R/wsc_i1.0_more/checkpoints/checkpoint-000000${k}000 $P/wscm_${k}k > /dev/null
done
for k in 180 190 200; do o=$W/wscm_${k}k_i1.0.json; [[ -f $o ]] || echo "$P/wscm_${k}k 1.0 $o"; done \
  | EVAL_JOBS=2 EPISODES=50 EVAL_ARGS="eval.seed_offset=2000000" eval_all
date -u; echo validated
[[ -f $P/sel2_i1.0/chosen.json ]] || $PY -m auv_torchrl.training.select $P/sel2_i1.0 \
  $V/policy0.5_230k_i1.0.json $W/mt_240k_i1.0.json $W/d1.0_130k_i1.0.json $W/d1.0_140k_i1.0.json \
  $W/x1_160k_i1.0.json $W/x1_170k_i1.0.json $W/cur1_90k_i1.0.json $W/cur1_100k_i1.0.json \
  $V/warmstart1.0_90k_i1.0.json $V/warmstart1.0_100k_i1.0.json \
  $V/warmstart1.0_critic_warmup_90k_i1.0.json $V/warmstart1.0_critic_warmup_100k_i1.0.json \
  $W/wscm_180k_i1.0.json $W/wscm_190k_i1.0.json $W/wscm_200k_i1.0.json
if cmp -s $P/sel2_i1.0/policy.pt $P/sel_i1.0/policy.pt; then echo "sel2 = sel (same file)"; fi
echo "$P/sel2_i1.0 1.0 $P/table1b/sel2_i1.0/eval.json" | OMP_NUM_THREADS=1 EVAL_LABEL=sac-per-auv eval_all &
echo "$P/sel2_i1.0 1.0 $P/confirm2/sel2_i1.0/eval.json" | OMP_NUM_THREADS=1 EVAL_LABEL=sac-per-auv EVAL_ARGS="eval.seed_offset=3000000" eval_all
wait
date -u; echo phase3 done
