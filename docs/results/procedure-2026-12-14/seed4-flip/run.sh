# Seed 4 with the cross current flipped in half the training episodes (2026-12-22, PROTOCOL.md's amendments of
# 02:49 and 03:50 UTC). Run from a worktree of 7694f87 with PYTHONPATH at it and BIN at a venv.
set -euo pipefail
B=${B:-/work/runs/s4_flip_base} R=${R:-/work/runs/proc_s4_flip}
# the base alone: 240k frames at 0.5 m/s, its kept checkpoints validated, the per-AUV choice on the Table 1 episodes
SEEDS=4 INTENSITIES=0.5 SWEEP_DIR=$B SELECT=agent KEEP=3 EVAL_JOBS=2 BASELINES=0 \
  bash launch/curriculum.sh collector.flip_current_v=0.5
# the rest of the procedure on that base (warm stage 100k at 1 m/s, every checkpoint validated at every intensity)
SEEDS=4 SWEEP_DIR=$R BASE_RUN=$B/train/i0.5_s4 POOL=all SELECT=agent WARM=1.0 WARMUP_UPDATES=2000 KEEP=3 \
  EVAL_JOBS=2 BASELINES=0 bash launch/curriculum.sh collector.flip_current_v=0.5
# the headline: the composed policies on the confirmation set (env seeds 3000004..3000153). As run, its JSON went
# to $R/confirm, inside the sweep dir, which made the command's closing auv-report fail (two results at 0.5 m/s);
# outside it, as here, it does not.
source launch/common.sh
for i in 0.25 0.5 0.75 1.0; do echo "$R/select/i${i}_s4_all/agents $i $R-confirm/eval_i${i}_s4.json"; done |
  EPISODES=150 EVAL_LABEL=sac-curriculum EVAL_ARGS="eval.seed_offset=3000000" EVAL_JOBS=2 eval_all
"$BIN/auv-report" "$R-confirm" --out "$R-confirm/report"
