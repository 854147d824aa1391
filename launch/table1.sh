#!/usr/bin/env bash
# Table 1 of the letter: one training run per (current intensity, seed), each evaluated at its own intensity
# on held-out routes and seeds (150 episodes), los/random baselines evaluated the same way, then auv-report.
#   bash launch/table1.sh                                   # the default recipe (make sweep), 2 jobs at once
#   RECIPE=plain bash launch/table1.sh                      # one run from scratch per intensity (140k frames)
#   LAUNCHER=basic bash launch/table1.sh                    # one job at a time (Hydra's basic launcher)
#   SEEDS=0,1,2 LAUNCHER=local_parallel AUV_N_JOBS=4 bash launch/table1.sh algo=vhm_sac_paper
#   RECIPE=plain INTENSITIES=0.25,1.0 FRAMES=400 EPISODES=3 bash launch/table1.sh   # a tiny sweep
#   RECIPE=plain SELECT=1 bash launch/table1.sh   # each run's kept checkpoint best on validation episodes
#   RECIPE=plain START_INTENSITY=0.5 START_FRAMES=240000 FRAMES=340000 bash launch/table1.sh   # a start stage
#   START_MODE=warm START_INTENSITY=0.5 START_FRAMES=240000 FRAMES=100000 SELECT=agent WARMUP_UPDATES=2000 \
#     KEEP=3 bash launch/table1.sh   # = the default: the per-AUV procedure per intensity, from a shared stage
# With START_INTENSITY and START_FRAMES every job collects its first START_FRAMES frames at START_INTENSITY
# (collector.start_intensity / start_frames), and FRAMES in all. That stage is the same computation for every
# intensity of a seed (tested bit for bit), so it is trained once per seed, in $SWEEP_DIR/start/s<seed>/, and
# each job resumes a copy of its last checkpoint at its own intensity: START_FRAMES + n x (FRAMES -
# START_FRAMES) frames per seed instead of n x FRAMES. The stage keeps its replay buffer in its checkpoint
# (checkpoint.save_buffer=true), which the jobs carry on. Not with LAUNCHER=slurm.
# START_MODE=warm (default resume, the above): the stage is trained the same way (without its buffer), then each
# job is a warm start from it (auv-train init_from=...) trained FRAMES frames at its intensity with a fresh
# buffer, the critics trained first for WARMUP_UPDATES updates (algo.critic_warmup_updates). With SELECT=1|agent
# the warm start is the stage's kept checkpoint best on validation at START_INTENSITY (mean success;
# $SWEEP_DIR/select/start_s<seed>/), and each job's policy is chosen among the stage's and the job's kept
# checkpoints on validation at the job's intensity (in JOB/select/): the per-AUV procedure of
# launch/curriculum.sh, one warm stage per intensity. KEEP sets checkpoint.keep of every run. With LAUNCHER=basic
# or slurm the warm starts of a seed are one Hydra multirun (slurm: the stage too is a job of its own).
# RECIPE=per-auv (default) gives the settings above that are not set their values of the per-AUV procedure per
# intensity: START_MODE=warm START_INTENSITY=0.5 START_FRAMES=240000 FRAMES=100000 SELECT=agent
# WARMUP_UPDATES=2000 KEEP=3 (docs/RESULTS.md). RECIPE=plain leaves every setting as given: without START_*, one
# run from scratch per intensity (the plain sweep of docs/RESULTS.md).
# Settings: see launch/common.sh. Layout: $SWEEP_DIR/train/i<intensity>_s<seed>/{policy.pt,eval.json,...},
# $SWEEP_DIR/baselines/<policy>_i<intensity>/eval.json, $SWEEP_DIR/report/ (docs/REPORTING.md).
# the jobs are independent: two side by side on 2 cores each train about as fast as one alone (a sync run leaves
# the workers idle while it updates, and the learner while they collect; docs/REPORTING.md)
LAUNCHER="${LAUNCHER:-local_parallel}"
RECIPE="${RECIPE:-per-auv}"
case "$RECIPE" in
  per-auv) : "${START_MODE:=warm}" "${START_INTENSITY:=0.5}" "${START_FRAMES:=240000}" "${FRAMES:=100000}" \
    "${SELECT:=agent}" "${WARMUP_UPDATES:=2000}" "${KEEP:=3}" ;;
  plain) ;;
  *) echo "table1: unknown RECIPE=$RECIPE (per-auv | plain)" >&2; exit 2 ;;
esac
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
SWEEP_DIR="${SWEEP_DIR:-multirun/table1/$(date -u +%Y-%m-%d_%H-%M-%S)}"
GROUP="${GROUP:-table1-$(basename "$SWEEP_DIR")}"
START_INTENSITY="${START_INTENSITY:-}" START_FRAMES="${START_FRAMES:-}" START_MODE="${START_MODE:-resume}"
WARMUP_UPDATES="${WARMUP_UPDATES:-}"
case "$START_MODE" in resume | warm) ;; *) echo "table1: unknown START_MODE=$START_MODE (resume | warm)" >&2; exit 2 ;; esac
if [[ -n "$START_INTENSITY$START_FRAMES" || "$START_MODE" == warm ]]; then  # checked before anything is written
  [[ -n "$START_INTENSITY" && -n "$START_FRAMES" ]] \
    || { echo "table1: START_INTENSITY and START_FRAMES go together (START_MODE=warm needs both)" >&2; exit 2; }
  if [[ "$START_MODE" == warm ]]; then
    [[ "$START_FRAMES" =~ ^[0-9]+$ && "$FRAMES" =~ ^[0-9]+$ ]] \
      || { echo "table1: START_MODE=warm needs START_FRAMES and FRAMES (each job's frames) as integers" >&2; exit 2; }
  else
    [[ "$START_FRAMES" =~ ^[0-9]+$ && "$FRAMES" =~ ^[0-9]+$ ]] && (( FRAMES > START_FRAMES )) \
      || { echo "table1: a start stage needs FRAMES (the total) above START_FRAMES=$START_FRAMES" >&2; exit 2; }
  fi
  [[ "$LAUNCHER" != slurm || "$START_MODE" == warm ]] \
    || { echo "table1: START_* is not supported with LAUNCHER=slurm (START_MODE=warm is)" >&2; exit 2; }
fi
[[ -n "$WARMUP_UPDATES" && "$START_MODE" != warm ]] \
  && { echo "table1: WARMUP_UPDATES is for START_MODE=warm (the warm starts)" >&2; exit 2; }
mkdir -p "$SWEEP_DIR"
START=$(date +%s)

mapfile -t COMMON < <(train_common)
if [[ -n "$START_INTENSITY$START_FRAMES" ]]; then
  buffer=checkpoint.save_buffer=true  # the resumed jobs carry the stage's buffer on; warm starts begin afresh
  [[ "$START_MODE" == warm ]] && buffer=checkpoint.save_buffer=false
  for s in ${SEEDS//,/ }; do  # the start stage, once per seed (a rerun keeps a finished one)
    start="$SWEEP_DIR/start/s$s"
    [[ -f "$start/policy.pt" ]] && continue
    mkdir -p "$SWEEP_DIR/start"
    echo "table1: start stage of seed $s at $START_INTENSITY m/s ($START_FRAMES frames)"
    mapfile -t stage < <(FRAMES="" train_common)  # the stage's frames are START_FRAMES, given once below
    stage=("seed=$s" "${stage[@]}" ${TRAIN_ARGS[@]+"${TRAIN_ARGS[@]}"} "current.intensity=$START_INTENSITY"
      "collector.total_frames=$START_FRAMES" "$buffer")
    if [[ "$LAUNCHER" == slurm ]]; then  # one job of its own on the cluster (START_MODE=warm only)
      "$BIN/auv-train" -m "${stage[@]}" "$LAUNCH_ARG" "hydra.sweep.dir=$SWEEP_DIR/start" "hydra.sweep.subdir=s$s" \
        > "$start.log" 2>&1 || { echo "table1: start stage $start failed (see $start.log)" >&2; exit 1; }
    else
      "$BIN/auv-train" "${stage[@]}" "hydra.run.dir=$start" \
        > "$start.log" 2>&1 || { echo "table1: start stage $start failed (see $start.log)" >&2; exit 1; }
    fi
  done
fi
if [[ "$START_MODE" == warm ]]; then
  declare -A FROM=()  # per seed: the checkpoint (or run) every job of that seed starts from
  for s in ${SEEDS//,/ }; do
    start="$(cd "$SWEEP_DIR/start/s$s" && pwd)"
    FROM[$s]="$start"
    if [[ "${SELECT:-0}" != 0 ]]; then
      best="$(SELECT=1 select_pool "$SWEEP_DIR/select/start_s$s" "$START_INTENSITY" "$start")" \
        || { echo "table1: no warm start for seed $s (validation at $START_INTENSITY m/s failed)" >&2; exit 1; }
      FROM[$s]="$(checkpoint_of "$best")"
    fi
  done
  WARM_ARGS=(${WARMUP_UPDATES:+"algo.critic_warmup_updates=$WARMUP_UPDATES"})
  if [[ "$LAUNCHER" == local_parallel ]]; then
    for i in ${INTENSITIES//,/ }; do for s in ${SEEDS//,/ }; do  # one warm start per job, at its intensity
      [[ -f "$SWEEP_DIR/train/i${i}_s$s/policy.pt" ]] && continue
      echo "i${i}_s$s current.intensity=$i seed=$s ${COMMON[*]} ${TRAIN_ARGS[*]} init_from=${FROM[$s]}" \
        "${WARM_ARGS[*]}"
    done; done | parallel_train
  else  # a Hydra multirun per seed over its unfinished intensities (basic: one at a time; slurm: an array)
    for s in ${SEEDS//,/ }; do
      todo=()
      for i in ${INTENSITIES//,/ }; do [[ -f "$SWEEP_DIR/train/i${i}_s$s/policy.pt" ]] || todo+=("$i"); done
      (( ${#todo[@]} )) || continue
      "$BIN/auv-train" -m "current.intensity=$(IFS=,; echo "${todo[*]}")" "seed=$s" "${COMMON[@]}" \
        "$LAUNCH_ARG" hydra/output=table1 "hydra.sweep.dir=$SWEEP_DIR/train" ${TRAIN_ARGS[@]+"${TRAIN_ARGS[@]}"} \
        "init_from=${FROM[$s]}" ${WARM_ARGS[@]+"${WARM_ARGS[@]}"}
    done
  fi
elif [[ -n "$START_INTENSITY$START_FRAMES" ]]; then
  STAGE=("collector.start_intensity=$START_INTENSITY" "collector.start_frames=$START_FRAMES"
    "collector.total_frames=$FRAMES")
  ckpt_name="checkpoint-$(printf '%012d' "$START_FRAMES")"
  for i in ${INTENSITIES//,/ }; do for s in ${SEEDS//,/ }; do  # each job resumes a copy at its intensity
    job="$SWEEP_DIR/train/i${i}_s$s"
    [[ -f "$job/policy.pt" ]] && continue
    if [[ ! -d "$job/checkpoints" ]]; then
      rm -rf "$job.tmp" && mkdir -p "$job.tmp/checkpoints"
      cp -r "$SWEEP_DIR/start/s$s/checkpoints/$ckpt_name" "$job.tmp/checkpoints/" \
        || { echo "table1: the start stage of seed $s has no $ckpt_name" >&2; exit 1; }
      mv "$job.tmp" "$job"  # a killed copy leaves no job dir to resume
    fi
    echo "i${i}_s$s resume=$job current.intensity=$i ${STAGE[*]}"
  done; done | { [[ "$LAUNCHER" == local_parallel ]] || AUV_N_JOBS=1; parallel_train; }
elif [[ "$LAUNCHER" == local_parallel ]]; then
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
  if [[ "$START_MODE" == warm && "${SELECT:-0}" != 0 ]]; then  # among the stage's and the job's checkpoints
    policy="$(select_pool "$job/select" "$inten" "$SWEEP_DIR/start/s$(job_field "$job" seed)" "$job")"
  else
    policy="$(select_checkpoint "$job" "$inten")"
  fi
  EVALS+=("$policy $inten $job/eval.json")
done
if (( ${#EVALS[@]} )); then printf '%s\n' "${EVALS[@]}" | eval_all; fi
eval_baselines
echo "table1: sweep took $(( $(date +%s) - START )) s on $(hostname) ($(nproc) cores) -> $SWEEP_DIR"
report
