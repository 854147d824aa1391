#!/usr/bin/env bash
# Table 1 of the letter: one training run per (current intensity, seed), each evaluated at its own intensity
# on held-out routes and seeds (150 episodes), los/random baselines evaluated the same way, then auv-report.
#   bash launch/table1.sh                                   # the default recipe (make sweep)
#   SEEDS=0,1,2 LAUNCHER=local_parallel AUV_N_JOBS=4 bash launch/table1.sh algo=vhm_sac_paper
#   INTENSITIES=0.25,1.0 FRAMES=400 EPISODES=3 bash launch/table1.sh   # a tiny sweep
#   SELECT=1 bash launch/table1.sh      # each run's kept checkpoint that is best on validation episodes
# Settings: see launch/common.sh. Layout: $SWEEP_DIR/train/i<intensity>_s<seed>/{policy.pt,eval.json,...},
# $SWEEP_DIR/baselines/<policy>_i<intensity>/eval.json, $SWEEP_DIR/report/ (docs/REPORTING.md).
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
SWEEP_DIR="${SWEEP_DIR:-multirun/table1/$(date -u +%Y-%m-%d_%H-%M-%S)}"
GROUP="${GROUP:-table1-$(basename "$SWEEP_DIR")}"
mkdir -p "$SWEEP_DIR"
START=$(date +%s)

mapfile -t COMMON < <(train_common)
if [[ "$LAUNCHER" == local_parallel ]]; then
  for i in ${INTENSITIES//,/ }; do for s in ${SEEDS//,/ }; do
    echo "i${i}_s$s current.intensity=$i seed=$s ${COMMON[*]} ${TRAIN_ARGS[*]}"
  done; done | parallel_train
else
  "$BIN/auv-train" -m "current.intensity=$INTENSITIES" "seed=$SEEDS" "${COMMON[@]}" \
    "$LAUNCH_ARG" hydra/output=table1 "hydra.sweep.dir=$SWEEP_DIR/train" ${TRAIN_ARGS[@]+"${TRAIN_ARGS[@]}"}
fi

# each job's evaluation at its own intensity (auv-train's own evaluator only writes the learning curve,
# eval/step_<frames>.json); an eval.json already there (a rerun) is kept
for job in "$SWEEP_DIR"/train/*/; do
  job="${job%/}"
  [[ -f "$job/policy.pt" ]] || { echo "table1: $job has no policy.pt (training failed?)" >&2; exit 2; }
done
EVALS=()  # with SELECT=1, each job's checkpoint is chosen on validation episodes first (launch/common.sh)
for job in "$SWEEP_DIR"/train/*/; do
  job="${job%/}"
  [[ -f "$job/eval.json" ]] && continue
  inten="$(job_field "$job" current.intensity)"
  policy="$(select_checkpoint "$job" "$inten")"
  EVALS+=("$policy $inten $job/eval.json")
done
if (( ${#EVALS[@]} )); then printf '%s\n' "${EVALS[@]}" | eval_all; fi
eval_baselines
echo "table1: sweep took $(( $(date +%s) - START )) s on $(hostname) ($(nproc) cores) -> $SWEEP_DIR"
report
