#!/usr/bin/env bash
# Seed 5's base 230k checkpoint (AUV1 36% on validation at 0.5 m/s) on the same 50 validation episodes, the ROMS
# current replaced by a uniform 0.5 m/s one towards north (90), east (0: along the route's start) and south (270).
# (current.direction_deg applies to uniform and tidal only; with kind=roms it is a config error since 8d119d6.)
set -euo pipefail
cd "$(dirname "$0")/../../../.."
source launch/common.sh
export EPISODES=50 OMP_NUM_THREADS=1 MUJOCO_GL=egl
JOB=${JOB:-/work/runs/proc_s5/train/i0.5_s5/select/checkpoint-000000230000}
OUT=${OUT:-/work/runs/dirtest}
for d in 90 0 270; do
  EVAL_ARGS="eval.seed_offset=2000000 current.kind=uniform current.direction_deg=$d" \
    eval_checkpoint "$JOB" 0.5 "$OUT/uni$d.json" > "$OUT/uni$d.log" 2>&1
  "$PY" -c "import json; d=json.load(open('$OUT/uni$d.json')); print('$d', [a['success_rate'] for a in d['per_agent']], d['end_reasons'])"
done
