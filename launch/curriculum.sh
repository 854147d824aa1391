#!/usr/bin/env bash
# The curriculum variant: per seed, one run trained from scratch at BASE m/s (BASE_FRAMES frames), then every
# other intensity of Table 1 warm-started (auv-train init_from=...) from its neighbour on the way out from
# BASE and trained STEP_FRAMES more frames there: 0.5 -> 0.75 -> 1.0 and 0.5 -> 0.25 with the defaults. Each
# run is evaluated at its own intensity (150 held-out episodes) beside the los/random baselines; auv-report
# labels the row `sac-curriculum`.
#   bash launch/curriculum.sh                                # 240k frames at 0.5 m/s, then 100k per step
#   SEEDS=0,1 BASE=0.25 STEP_FRAMES=50000 bash launch/curriculum.sh
#   BASE_RUN=outputs/<make train run> bash launch/curriculum.sh   # a trained run is the base stage (one seed)
# Settings: see launch/common.sh, plus BASE, BASE_FRAMES, STEP_FRAMES and BASE_RUN (FRAMES is not used).
# Stages run one after another (each needs the one before); a stage whose policy.pt exists is kept, so a
# rerun with the same SWEEP_DIR continues after a failure. Layout: $SWEEP_DIR/train/i<intensity>_s<seed>/
# {policy.pt,eval.json,...} (with BASE_RUN the base stage's eval.json lies in $SWEEP_DIR/base_s<seed>/),
# $SWEEP_DIR/baselines/, $SWEEP_DIR/report/.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
BASE="${BASE:-0.5}"
BASE_FRAMES="${BASE_FRAMES:-240000}"
STEP_FRAMES="${STEP_FRAMES:-100000}"
BASE_RUN="${BASE_RUN:-}"
SWEEP_DIR="${SWEEP_DIR:-multirun/curriculum/$(date -u +%Y-%m-%d_%H-%M-%S)}"
GROUP="${GROUP:-curriculum-$(basename "$SWEEP_DIR")}"
[[ "$LAUNCHER" == slurm ]] && { echo "curriculum: LAUNCHER=slurm is not supported (stages are sequential)" >&2; exit 2; }
[[ -n "$FRAMES" ]] && { echo "curriculum: FRAMES is not used here; set BASE_FRAMES and STEP_FRAMES" >&2; exit 2; }
[[ -n "$BASE_RUN" && "$SEEDS" == *,* ]] && { echo "curriculum: BASE_RUN is one run: give one seed" >&2; exit 2; }
[[ -z "$BASE_RUN" || -f "$BASE_RUN/policy.pt" ]] || { echo "curriculum: BASE_RUN=$BASE_RUN has no policy.pt" >&2; exit 2; }
# the stages: "INTENSITY FROM" lines, FROM empty for the base; outward from BASE on both sides
PLAN="$("$PY" - "$INTENSITIES" "$BASE" <<'PYEOF'
import sys
levels = sorted({float(x) for x in sys.argv[1].split(",")})
base = float(sys.argv[2])
if base not in levels:
    print(f"curriculum: BASE={sys.argv[2]} is not among INTENSITIES={sys.argv[1]}", file=sys.stderr)
    sys.exit(2)
fmt = lambda x: format(x, "g") if x != int(x) else f"{x:.1f}"
print(fmt(base))
for side in ([x for x in levels if x > base], [x for x in reversed(levels) if x < base]):
    prev = base
    for x in side:
        print(f"{fmt(x)} {fmt(prev)}")
        prev = x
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

for s in ${SEEDS//,/ }; do
  evals=()
  for stage in "${STAGES[@]}"; do
    read -r inten from <<< "$stage"
    job="$SWEEP_DIR/train/i${inten}_s$s"
    if [[ -z "$from" && -n "$BASE_RUN" ]]; then
      mkdir -p "$SWEEP_DIR/base_s$s"
      evals+=("$BASE_RUN $inten $SWEEP_DIR/base_s$s/eval.json")
      continue
    fi
    if [[ -z "$from" ]]; then
      train_stage "i${inten}_s$s" "current.intensity=$inten" "seed=$s" "collector.total_frames=$BASE_FRAMES"
    else
      parent="$SWEEP_DIR/train/i${from}_s$s"
      [[ "$from" == "$BASE" && -n "$BASE_RUN" ]] && parent="$BASE_RUN"
      train_stage "i${inten}_s$s" "current.intensity=$inten" "seed=$s" "collector.total_frames=$STEP_FRAMES" \
        "init_from=$(cd "$parent" && pwd)"
    fi
    evals+=("$job $inten $job/eval.json")
  done
  for line in "${evals[@]}"; do
    read -r _ _ out <<< "$line"
    [[ -f "$out" ]] || echo "$line"
  done | eval_all
done
eval_baselines
echo "curriculum: took $(( $(date +%s) - START )) s on $(hostname) ($(nproc) cores) -> $SWEEP_DIR"
report
