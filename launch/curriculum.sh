#!/usr/bin/env bash
# The curriculum variant: per seed, one run trained from scratch at BASE m/s (BASE_FRAMES frames), then the
# intensities in WARM warm-started (auv-train init_from=...) from their neighbour on the way out from BASE
# and trained STEP_FRAMES more frames there: 0.5 -> 0.75 -> 1.0 and 0.5 -> 0.25 with the defaults. An
# intensity of INTENSITIES not in WARM is evaluated with the base's policy (trained at BASE only). Each cell is
# 150 held-out episodes beside the los/random baselines; auv-report labels the row `sac-curriculum`.
#   bash launch/curriculum.sh                                # 240k frames at 0.5 m/s, then 100k per step
#   SEEDS=0,1 BASE=0.25 STEP_FRAMES=50000 bash launch/curriculum.sh
#   BASE_RUN=outputs/<make train run> bash launch/curriculum.sh   # a trained run is the base stage (one seed)
#   SELECT=agent WARM=1.0 WARMUP_UPDATES=2000 KEEP=3 bash launch/curriculum.sh   # the per-AUV procedure
#     (docs/RESULTS.md): each warm start begins at the checkpoint of its parent best on validation, and each
#     cell's policy is chosen per AUV among the kept checkpoints of the base and of the stages on the way to it
#   POOL=all SELECT=agent WARM=1.0 ... bash launch/curriculum.sh   # the same, every stage's checkpoints in each pool
# Settings: see launch/common.sh, plus BASE, BASE_FRAMES, STEP_FRAMES, BASE_RUN, WARM (comma-separated, default
# every intensity but BASE), WARMUP_UPDATES (algo.critic_warmup_updates of the warm-started stages); KEEP
# (checkpoint.keep) applies to every stage; FRAMES is not used. With SELECT=1|agent (select_pool in launch/common.sh)
# the candidates at an intensity are validated there; the choice lies in $SWEEP_DIR/select/i<intensity>_s<seed>/.
# POOL says whose kept checkpoints are candidates for a cell's policy: chain (default) the base's and those of the
# stages on the way out to its intensity; all the base's and every stage's of the seed. A warm start is chosen
# among the chain's either way. With POOL=all the cells' choices lie in select/i<intensity>_s<seed>_all/.
# Stages run one after another (each needs the one before); a stage whose policy.pt exists is kept, so a
# rerun with the same SWEEP_DIR continues after a failure. Layout: $SWEEP_DIR/train/i<intensity>_s<seed>/
# {policy.pt,eval.json,...}; an intensity without a stage: $SWEEP_DIR/transfer/i<intensity>_s<seed>/eval.json
# (with BASE_RUN the base stage's eval.json lies in $SWEEP_DIR/base_s<seed>/); $SWEEP_DIR/baselines/, report/.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
BASE="${BASE:-0.5}"
BASE_FRAMES="${BASE_FRAMES:-240000}"
STEP_FRAMES="${STEP_FRAMES:-100000}"
BASE_RUN="${BASE_RUN:-}"
WARM="${WARM:-}"
WARMUP_UPDATES="${WARMUP_UPDATES:-}"
POOL="${POOL:-chain}"
SWEEP_DIR="${SWEEP_DIR:-multirun/curriculum/$(date -u +%Y-%m-%d_%H-%M-%S)}"
GROUP="${GROUP:-curriculum-$(basename "$SWEEP_DIR")}"
[[ "$LAUNCHER" == slurm ]] && { echo "curriculum: LAUNCHER=slurm is not supported (stages are sequential)" >&2; exit 2; }
[[ -n "$FRAMES" ]] && { echo "curriculum: FRAMES is not used here; set BASE_FRAMES and STEP_FRAMES" >&2; exit 2; }
[[ -n "$BASE_RUN" && "$SEEDS" == *,* ]] && { echo "curriculum: BASE_RUN is one run: give one seed" >&2; exit 2; }
case "$POOL" in chain | all) ;; *) echo "curriculum: unknown POOL=$POOL (chain | all)" >&2; exit 2 ;; esac
[[ "$POOL" == all && "${SELECT:-0}" == 0 ]] && { echo "curriculum: POOL=all needs SELECT=1 or agent" >&2; exit 2; }
[[ -z "$BASE_RUN" || -f "$BASE_RUN/policy.pt" ]] || { echo "curriculum: BASE_RUN=$BASE_RUN has no policy.pt" >&2; exit 2; }
# the stages: "INTENSITY FROM" lines, FROM empty for the base; outward from BASE on both sides
PLAN="$("$PY" - "$INTENSITIES" "$BASE" "$WARM" <<'PYEOF'
import sys
levels = sorted({float(x) for x in sys.argv[1].split(",")})
base = float(sys.argv[2])
if base not in levels:
    print(f"curriculum: BASE={sys.argv[2]} is not among INTENSITIES={sys.argv[1]}", file=sys.stderr)
    sys.exit(2)
try:
    warm = {float(x) for x in sys.argv[3].split(",")} if sys.argv[3] else set(levels) - {base}
except ValueError:
    print(f"curriculum: WARM={sys.argv[3]} is not a comma-separated list of intensities", file=sys.stderr)
    sys.exit(2)
if not warm <= set(levels) - {base}:
    print(f"curriculum: WARM={sys.argv[3]} must be among INTENSITIES={sys.argv[1]} without BASE", file=sys.stderr)
    sys.exit(2)
fmt = lambda x: format(x, "g") if x != int(x) else f"{x:.1f}"
print(fmt(base))
for side in ([x for x in levels if x > base], [x for x in reversed(levels) if x < base]):
    prev = base
    for x in side:
        if x in warm:
            print(f"{fmt(x)} {fmt(prev)}")
            prev = x
        else:  # evaluated with the base's policy: "INTENSITY -"
            print(f"{fmt(x)} -")
PYEOF
)"
mapfile -t STAGES <<< "$PLAN"
mkdir -p "$SWEEP_DIR/train"
START=$(date +%s)
export EVAL_LABEL="${EVAL_LABEL:-sac-curriculum}"

mapfile -t COMMON < <(train_common)
train_stage() {  # train_stage SUBDIR OVERRIDE...: one auv-train in $SWEEP_DIR/train/SUBDIR, logged beside it
  local sub="$1"; shift
  [[ -f "$SWEEP_DIR/train/$sub/policy.pt" ]] && { echo "curriculum: $sub done, kept"; return 0; }
  echo "curriculum: training $sub ($*)"
  "$BIN/auv-train" "$@" "${COMMON[@]}" ${TRAIN_ARGS[@]+"${TRAIN_ARGS[@]}"} \
    "hydra.run.dir=$SWEEP_DIR/train/$sub" > "$SWEEP_DIR/train/$sub.log" 2>&1 \
    || { echo "curriculum: training $sub failed (see $SWEEP_DIR/train/$sub.log)" >&2; exit 1; }
}

declare -A JOB=() PARENT=()  # per seed: intensity -> its stage's run dir; -> the intensity it started from
TRAINED=()  # per seed: the warm stages' run dirs in the order they were trained
pool_jobs() {  # pool_jobs INTENSITY [all]: the runs whose kept checkpoints are candidates there (base, stages
  local i="$1" chain=()  # out to it; with all, every stage of the seed)
  [[ "${2:-}" == all ]] && { printf '%s\n' "$base_job" ${TRAINED[@]+"${TRAINED[@]}"}; return 0; }
  while [[ -n "${PARENT[$i]:-}" ]]; do chain=("${JOB[$i]}" ${chain[@]+"${chain[@]}"}); i="${PARENT[$i]}"; done
  printf '%s\n' "$base_job" ${chain[@]+"${chain[@]}"}
}
cell_policy() {  # cell_policy INTENSITY: the policy dir evaluated there (SELECT=0: its stage, or the base without one)
  local jobs out="$SWEEP_DIR/select/i${1}_s$s"
  [[ "${SELECT:-0}" == 0 ]] && { echo "${JOB[$1]:-$base_job}"; return 0; }
  mapfile -t jobs < <(pool_jobs "$1" "$POOL")
  if [[ "$POOL" == all ]]; then out+="_all"; fi  # not the warm start's choice at that intensity
  select_pool "$out" "$1" "${jobs[@]}"
}

for s in ${SEEDS//,/ }; do
  JOB=() PARENT=() TRAINED=()
  base_job="$SWEEP_DIR/train/i${BASE}_s$s"
  [[ -n "$BASE_RUN" ]] && base_job="$(cd "$BASE_RUN" && pwd)"
  for stage in "${STAGES[@]}"; do
    read -r inten from <<< "$stage"
    if [[ -z "$from" ]]; then
      [[ -z "$BASE_RUN" ]] && train_stage "i${inten}_s$s" "current.intensity=$inten" "seed=$s" \
        "collector.total_frames=$BASE_FRAMES"
      JOB[$inten]="$base_job"
      continue
    fi
    [[ "$from" == - ]] && continue  # no stage here: evaluated with the base's candidates
    start="$(cd "${JOB[$from]}" && pwd)"
    if [[ "${SELECT:-0}" != 0 && ! -f "$SWEEP_DIR/train/i${inten}_s$s/policy.pt" ]]; then
      # the checkpoint best on validation at the parent's intensity (mean success) is the start
      mapfile -t jobs < <(pool_jobs "$from")
      best="$(SELECT=1 select_pool "$SWEEP_DIR/select/i${from}_s$s" "$from" "${jobs[@]}")" \
        || { echo "curriculum: no start for the $inten m/s stage (validation at $from m/s failed)" >&2; exit 1; }
      start="$(checkpoint_of "$best")"
    fi
    train_stage "i${inten}_s$s" "current.intensity=$inten" "seed=$s" "collector.total_frames=$STEP_FRAMES" \
      "init_from=$start" ${WARMUP_UPDATES:+"algo.critic_warmup_updates=$WARMUP_UPDATES"}
    JOB[$inten]="$SWEEP_DIR/train/i${inten}_s$s"
    PARENT[$inten]="$from"
    TRAINED+=("${JOB[$inten]}")
  done
  cells=()
  for stage in "${STAGES[@]}"; do
    read -r inten from <<< "$stage"
    if [[ "$from" == - ]]; then out="$SWEEP_DIR/transfer/i${inten}_s$s/eval.json"
    elif [[ -z "$from" && -n "$BASE_RUN" ]]; then out="$SWEEP_DIR/base_s$s/eval.json"
    else out="${JOB[$inten]}/eval.json"
    fi
    [[ -f "$out" ]] && continue
    policy="$(cell_policy "$inten")" || { echo "curriculum: no policy chosen at $inten m/s" >&2; exit 1; }
    cells+=("$policy $inten $out")
  done
  if (( ${#cells[@]} )); then printf '%s\n' "${cells[@]}" | eval_all; fi
done
eval_baselines
echo "curriculum: took $(( $(date +%s) - START )) s on $(hostname) ($(nproc) cores) -> $SWEEP_DIR"
report
