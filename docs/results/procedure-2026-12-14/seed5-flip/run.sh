# Seed 5's per-AUV procedure with the cross current flipped in half the training episodes (2026-12-22,
# PROTOCOL.md's amendment of 02:01 UTC). Run from a worktree of 7694f87 with PYTHONPATH at it and BIN at a venv.
set -euo pipefail
R=${R:-/work/runs/proc_s5_flip}
# the procedure (base 240k at 0.5 m/s, warm stage 100k at 1 m/s, validation, per-AUV choice, Table 1 episodes)
SEEDS=5 SWEEP_DIR=$R POOL=all SELECT=agent WARM=1.0 WARMUP_UPDATES=2000 KEEP=3 EVAL_JOBS=2 BASELINES=0 \
  bash launch/curriculum.sh collector.flip_current_v=0.5
# the composed policies on the confirmation set (env seeds 3000005..3000154). As run, EVAL_LABEL was not set,
# so auv-report files the cells under two labels (sac / sac-curriculum, from each composed policy's config);
# the numbers do not depend on the label.
source launch/common.sh
for i in 0.25 0.5 0.75 1.0; do echo "$R/select/i${i}_s5_all/agents $i $R/confirm/eval_i${i}_s5.json"; done |
  EPISODES=150 EVAL_ARGS="eval.seed_offset=3000000" EVAL_JOBS=2 eval_all
"$BIN/auv-report" "$R/confirm" --out "$R/confirm/report"
