#!/usr/bin/env bash
# The robust variant: one domain-randomised policy per seed, trained with each episode's current intensity
# drawn from RANGE (default [0.25,1.0]), then evaluated at every intensity of Table 1 (150 held-out episodes
# each) beside the los/random baselines; auv-report labels it `sac-robust`.
#   bash launch/robust.sh
#   SEEDS=0,1 RANGE='[0.0,1.2]' LAUNCHER=local_parallel bash launch/robust.sh algo=vhm_sac_paper
#   EVAL_JOBS=2 bash launch/robust.sh      # the four evaluations two at a time (2 cores)
#   SELECT=agent bash launch/robust.sh     # at each intensity, each AUV's actor from the kept checkpoint
#                                          # where it did best on validation episodes there (select_pool)
# Settings: see launch/common.sh (plus RANGE). Layout: $SWEEP_DIR/train/dr_s<seed>/{policy.pt,
# eval_i<intensity>.json, select/i<intensity>/ (SELECT=1|agent)}, $SWEEP_DIR/baselines/, $SWEEP_DIR/report/.
# An eval_i<intensity>.json already there (a rerun) is kept.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
RANGE="${RANGE:-[0.25,1.0]}"
SWEEP_DIR="${SWEEP_DIR:-multirun/robust/$(date -u +%Y-%m-%d_%H-%M-%S)}"
GROUP="${GROUP:-robust-$(basename "$SWEEP_DIR")}"
mkdir -p "$SWEEP_DIR"
START=$(date +%s)

mapfile -t COMMON < <(train_common)
if [[ "$LAUNCHER" == local_parallel ]]; then
  for s in ${SEEDS//,/ }; do
    echo "dr_s$s current.intensity_range=$RANGE seed=$s ${COMMON[*]} ${TRAIN_ARGS[*]}"
  done | parallel_train
else
  "$BIN/auv-train" -m "current.intensity_range=$RANGE" "seed=$SEEDS" "${COMMON[@]}" "$LAUNCH_ARG" \
    "hydra.sweep.dir=$SWEEP_DIR/train" 'hydra.sweep.subdir=dr_s${seed}' \
    ${TRAIN_ARGS[@]+"${TRAIN_ARGS[@]}"}
fi

IFS=, read -r -a LEVELS <<< "$INTENSITIES"
for job in "$SWEEP_DIR"/train/*/; do
  job="${job%/}"
  [[ -f "$job/policy.pt" ]] || { echo "robust: $job has no policy.pt (training failed?)" >&2; exit 2; }
done
EVALS=()
for job in "$SWEEP_DIR"/train/*/; do
  job="${job%/}"
  for inten in "${LEVELS[@]}"; do
    [[ -f "$job/eval_i$inten.json" ]] && continue
    policy="$job"
    if [[ "${SELECT:-0}" != 0 ]]; then policy="$(select_pool "$job/select/i$inten" "$inten" "$job")"; fi
    EVALS+=("$policy $inten $job/eval_i$inten.json")
  done
done
if (( ${#EVALS[@]} )); then printf '%s\n' "${EVALS[@]}" | eval_all; fi
eval_baselines
echo "robust: sweep took $(( $(date +%s) - START )) s on $(hostname) ($(nproc) cores) -> $SWEEP_DIR"
report
