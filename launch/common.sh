# Shared by launch/table1.sh, robust.sh and curriculum.sh (sourced, not run). Settings come from the environment:
#   INTENSITIES  current intensities (m/s), comma-separated        default 0.25,0.5,0.75,1.0
#   SEEDS        training seeds, comma-separated                    default 0
#   FRAMES       collector.total_frames per run (empty: the recipe's default)
#   KEEP         checkpoint.keep of every training run (empty: the recipe's default)
#   EPISODES     evaluation episodes per (policy, intensity, seed)  default 150
#   TRAIN_EVAL_EPISODES, EVAL_EVERY  the training-time learning-curve evaluator (eval.episodes,
#                eval.every_frames of auv-train; empty: the recipe's defaults). Table 1 cells come from the
#                separate EPISODES-episode auv-eval of each run's final policy.pt, never from these.
#   LAUNCHER     basic | local_parallel | slurm (submitit)           default basic (table1.sh: local_parallel)
#                (local_parallel: parallel auv-train processes, auv-eval sweeps via joblib)
#   AUV_N_JOBS   jobs at once with LAUNCHER=local_parallel          default 2
#   LOGGER       csv | tensorboard | wandb                          default csv
#   SWEEP_DIR    the sweep's folder                                 default multirun/<name>/<UTC time>
#   BASELINES    1: also evaluate los and random the same way       default 1
#   REPORT       1: run auv-report on the sweep at the end          default 1
#   VIDEO        1: auv-report --video (one episode, overview camera) default 0
#   EVAL_LABEL   auv-eval label=... of every checkpoint evaluation (auv-report's row group; empty: from the
#                run: sac, sac-robust or sac-curriculum)                             default empty
#   EVAL_ARGS    extra auv-eval overrides for every checkpoint evaluation, split on spaces (e.g.
#                eval.seed_offset=2000000: validation episodes, disjoint from the Table 1 ones) default empty
#   SELECT       1: evaluate each run's kept checkpoint that scores best on validation episodes
#                (select_checkpoint below) instead of its final policy.pt; agent: each AUV's actor from
#                the kept checkpoint where that AUV scored best (auv_torchrl.training.select) default 0
#   VAL_EPISODES, VAL_OFFSET  SELECT=1|agent: validation episodes per checkpoint, their first env seed
#                                                                   default 50, 2000000
#   EVAL_JOBS    checkpoint evaluations at once (one a core is right: an episode is single-threaded work)
#                                                                   default 1
# Arguments after the script name are extra overrides for auv-train (algo=vhm_sac_paper, env.camera.size=32,
# ...). Every auv-eval gets the composed env and current groups of the training runs (job_config below),
# so the evaluation env is the training env with only the intensity set.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ -z "${BIN:-}" ]]; then
  if [[ -x "$ROOT/.venv/bin/auv-train" ]]; then BIN="$ROOT/.venv/bin"; else BIN="$(dirname "$(command -v auv-train)")"; fi
fi
PY="$BIN/python"
export MUJOCO_GL="${MUJOCO_GL:-egl}" PYOPENGL_PLATFORM="${PYOPENGL_PLATFORM:-egl}"

INTENSITIES="${INTENSITIES:-0.25,0.5,0.75,1.0}"
SEEDS="${SEEDS:-0}"
FRAMES="${FRAMES:-}"
KEEP="${KEEP:-}"
EPISODES="${EPISODES:-150}"
LAUNCHER="${LAUNCHER:-basic}"
LOGGER="${LOGGER:-csv}"
BASELINES="${BASELINES:-1}"
REPORT="${REPORT:-1}"
VIDEO="${VIDEO:-0}"
TRAIN_EVAL_EPISODES="${TRAIN_EVAL_EPISODES:-}"
EVAL_EVERY="${EVAL_EVERY:-}"
EVAL_LABEL="${EVAL_LABEL:-}"
EVAL_ARGS="${EVAL_ARGS:-}"

TRAIN_ARGS=("$@")

case "${SELECT:-0}" in 0 | 1 | agent) ;; *) echo "launch: unknown SELECT=$SELECT (0 | 1 | agent)" >&2; exit 2 ;; esac
case "$LAUNCHER" in  # the hydra/launcher choice; basic is Hydra's sequential default
  basic) LAUNCH_ARG="hydra/launcher=basic" ;;
  local_parallel | joblib) LAUNCH_ARG="hydra/launcher=local_parallel" ;;
  slurm) LAUNCH_ARG="hydra/launcher=slurm" ;;
  *) echo "launch: unknown LAUNCHER=$LAUNCHER (basic | local_parallel | slurm)" >&2; exit 2 ;;
esac

# each_line N CMD...: CMD with each stdin line's words appended, N at once, none for no input. Trailing blanks
# are cut first: xargs -L joins a line that ends in one with the next.
each_line() { local n="$1"; shift; sed 's/[[:space:]]*$//' | xargs -r -P "$n" -L 1 "$@"; }

# parallel_train: stdin lines "SUBDIR OVERRIDE...": one plain auv-train per line, AUV_N_JOBS at once, in
# $SWEEP_DIR/train/SUBDIR (log beside it). LAUNCHER=local_parallel trains this way because torchrl's worker
# processes cannot start inside joblib's loky workers. Overrides are split on spaces (xargs quoting).
parallel_train() {
  mkdir -p "$SWEEP_DIR/train"
  export BIN SWEEP_DIR
  each_line "${AUV_N_JOBS:-2}" bash -c 'sub="$1"; shift
    "$BIN/auv-train" "$@" "hydra.run.dir=$SWEEP_DIR/train/$sub" > "$SWEEP_DIR/train/$sub.log" 2>&1 \
      || { echo "launch: training job $sub failed (see $SWEEP_DIR/train/$sub.log)" >&2; exit 1; }' _
}

train_common() {  # overrides every training job of a sweep gets
  local out=("logger=$LOGGER")
  [[ -n "$FRAMES" ]] && out+=("collector.total_frames=$FRAMES")
  [[ -n "$TRAIN_EVAL_EPISODES" ]] && out+=("eval.episodes=$TRAIN_EVAL_EPISODES")
  [[ -n "$EVAL_EVERY" ]] && out+=("eval.every_frames=$EVAL_EVERY")
  [[ "$LOGGER" == wandb ]] && out+=("logger.group=$GROUP")
  [[ -n "$KEEP" ]] && out+=("checkpoint.keep=$KEEP")
  printf '%s\n' "${out[@]}"
}

# a job's training config: its config.yaml (auv-train writes it at every start, a resume with overrides
# included), else Hydra's .hydra/config.yaml
job_config() { if [[ -f "$1/config.yaml" ]]; then echo "$1/config.yaml"; else echo "$1/.hydra/config.yaml"; fi; }

job_field() {  # job_field JOB_DIR KEY: a value of the job's composed training config
  "$PY" -c 'import sys, yaml
c = yaml.safe_load(open(sys.argv[1]))
for k in sys.argv[2].split("."):
    c = c[k]
print("null" if c is None else c)' "$(job_config "$1")" "$2"
}

job_env_overrides() {  # the job's composed env and current groups as auv-eval overrides (one a line)
  "$PY" - "$(job_config "$1")" <<'PYEOF'
import json, sys, yaml
c = yaml.safe_load(open(sys.argv[1]))
def emit(prefix, v):
    if isinstance(v, dict) and v:
        for k, x in v.items():
            emit(f"{prefix}.{k}", x)
    elif prefix not in ("current.intensity", "current.intensity_range"):
        print(f"{prefix}={'null' if v is None else json.dumps(v).replace(chr(34), chr(39))}")
for group in ("env", "current"):
    emit(group, c[group])
PYEOF
}

# eval_checkpoint JOB_DIR INTENSITY OUT_JSON: 150 held-out episodes of the job's policy.pt at INTENSITY, in
# the job's own env and current settings (camera size, offsets, ...) with only the intensity fixed
eval_checkpoint() {
  local job="$1" inten="$2" out="$3" seed jobenv
  seed="$(job_field "$job" seed)"
  mapfile -t jobenv < <(job_env_overrides "$job")
  "$BIN/auv-eval" policy=checkpoint "checkpoint=$job/policy.pt" "seed=$seed" "${jobenv[@]}" \
    ${EVAL_LABEL:+"label=$EVAL_LABEL"} "current.intensity=$inten" current.intensity_range=null \
    "eval.episodes=$EPISODES" "eval.output=$out" ${EVAL_ARGS:-} \
    "hydra.run.dir=$(dirname "$out")/.eval_$(basename "$out" .json)"
}

# eval_all: stdin lines "JOB_DIR INTENSITY OUT_JSON", EVAL_JOBS of them at once, each logged beside its
# OUT_JSON (OUT.log, whose table is printed when it ends); a failed one names its log and fails the sweep
eval_all() {
  local jobs="${EVAL_JOBS:-1}" cores
  cores="$(nproc)"
  export -f eval_checkpoint job_config job_field job_env_overrides
  export BIN PY EPISODES EVAL_LABEL EVAL_ARGS
  # torch's threads per evaluation: the cores shared out (two 2-thread evaluations side by side on 2 cores
  # spin on each other: 1803 s for 150 episodes against 202 s with one thread each, docs/PERFORMANCE.md)
  export OMP_NUM_THREADS="${OMP_NUM_THREADS:-$(( cores > jobs ? cores / jobs : 1 ))}"
  each_line "$jobs" bash -c 'set -euo pipefail; log="${3%.json}.log"
    mkdir -p "$(dirname "$3")"
    if eval_checkpoint "$@" > "$log" 2>&1; then tail -n 8 "$log"
    else echo "launch: evaluation of $1 at $2 m/s failed (see $log)" >&2; exit 1; fi' _
}

# checkpoint_of EXPORT_DIR: the checkpoint an exported candidate (JOB/select/<checkpoint>) came from
checkpoint_of() { echo "$(dirname "$(dirname "$1")")/checkpoints/$(basename "$1")"; }

# select_pool OUT INTENSITY JOB...: prints the dir of the policy to evaluate at INTENSITY, chosen among the kept
# checkpoints of the JOBs (SELECT=1 | agent). Each checkpoint is exported once (auv_torchrl.training.export) to
# JOB/select/<checkpoint>/ and evaluated on VAL_EPISODES validation episodes at INTENSITY (env seeds from
# VAL_OFFSET: disjoint from the Table 1 episodes and from training) into validation_i<INTENSITY>.json there; a
# result already there (a rerun, another pool) is kept. SELECT=1: the highest mean success wins (a tie: the later
# candidate); SELECT=agent: each AUV's actor from the candidate where that AUV did best, composed into
# OUT/agents/ (its chosen.json says which). The choice is recorded in OUT/chosen.txt (chosen_agents.txt).
select_pool() {
  local out="$1" inten="$2" job ck e best mark vals=() pairs=()
  shift 2
  mark="$out/chosen.txt"
  [[ "$SELECT" == agent ]] && mark="$out/chosen_agents.txt"
  if [[ ! -f "$mark" ]]; then
    for job in "$@"; do
      for ck in "$job"/checkpoints/checkpoint-*/; do
        [[ -d "$ck" ]] || { echo "launch: $job has no kept checkpoint to choose from" >&2; return 1; }
        e="$job/select/$(basename "$ck")"
        vals+=("$e/validation_i$inten.json")
      done
    done
    # the candidates not yet exported, all in one process
    for ck in "${vals[@]}"; do
      e="$(dirname "$ck")"
      [[ -f "$e/policy.pt" ]] || pairs+=("$(checkpoint_of "$e")" "$e")
    done
    if (( ${#pairs[@]} )); then "$PY" -m auv_torchrl.training.export "${pairs[@]}" > /dev/null || return 1; fi
    for ck in "${vals[@]}"; do
      [[ -f "$ck" ]] || echo "$(dirname "$ck") $inten $ck"
    done | EPISODES="${VAL_EPISODES:-50}" EVAL_ARGS="eval.seed_offset=${VAL_OFFSET:-2000000} ${EVAL_ARGS:-}" \
      eval_all >&2 || return 1  # (errexit does not reach into the caller's $(...))
    mkdir -p "$out"
    if [[ "$SELECT" == agent ]]; then
      "$PY" -m auv_torchrl.training.select "$out/agents" "${vals[@]}" >&2 || return 1
      best="$out/agents"
    else
      best="$("$PY" -m auv_torchrl.training.select --best "${vals[@]}")" || return 1
    fi
    echo "$best" > "$mark.tmp.$$" && mv -f "$mark.tmp.$$" "$mark"  # a killed write leaves no mark to trust
  fi
  cat "$mark"
}

# select_checkpoint JOB_DIR INTENSITY: the dir of JOB_DIR's policy to evaluate at INTENSITY: with SELECT=0
# (default) the job dir itself (its final policy.pt), else select_pool among its own kept checkpoints
# (recorded in JOB_DIR/select/).
select_checkpoint() {
  [[ "${SELECT:-0}" != 0 ]] || { echo "$1"; return 0; }
  select_pool "$1/select" "$2" "$1"
}

# los and random at every intensity, same episodes, held-out seeds (first seed) and env as the trained runs
eval_baselines() {
  [[ "$BASELINES" == 1 ]] || return 0
  local first jobenv=()
  first="$(find "$SWEEP_DIR/train" -mindepth 2 -maxdepth 3 -path '*/.hydra/config.yaml' | sort | head -1)"
  [[ -n "$first" ]] && mapfile -t jobenv < <(job_env_overrides "$(dirname "$(dirname "$first")")")
  "$BIN/auv-eval" -m policy=los,random "current.intensity=$INTENSITIES" "seed=${SEEDS%%,*}" \
    "eval.episodes=$EPISODES" "$LAUNCH_ARG" "hydra.sweep.dir=$SWEEP_DIR/baselines" \
    'hydra.sweep.subdir=${policy}_i${current.intensity}' ${jobenv[@]+"${jobenv[@]}"}
}

report() {
  [[ "$REPORT" == 1 ]] || return 0
  local args=("$SWEEP_DIR")
  [[ "$VIDEO" == 1 ]] && args+=(--video)
  "$BIN/auv-report" "${args[@]}"
}
