set -euo pipefail
export MUJOCO_GL=egl PYTHONPATH=/work/wt_sweep SWEEP_DIR=/work/runs/sweep_flip SELECT=agent EVAL_JOBS=2
source launch/common.sh
out=/work/runs/sweep_flip_select
mkdir -p $out
lines=()
for i in 0.25 0.5 0.75 1.0; do
  job=$SWEEP_DIR/train/i${i}_s0
  p="$(select_checkpoint "$job" "$i")"
  cat "$p/chosen.json" | tr -d '\n' | cut -c1-400; echo
  lines+=("$p $i $out/eval_i$i.json")
done
printf '%s\n' "${lines[@]}" | EVAL_LABEL=sac-per-auv eval_all
