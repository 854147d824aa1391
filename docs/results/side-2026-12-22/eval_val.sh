#!/usr/bin/env bash
# eval_val.sh POLICY OUT.json [override ...]: POLICY on seed 5's 50 validation episodes (0.5 m/s, env seeds
# 2000005..), with the overrides of seed 5's own validation eval; DROP=key=,key= leaves those out (to replace them).
set -euo pipefail
pol=$1; out=$2; shift 2
O=${OVERRIDES:-/work/runs/s5_dea1163/train/i0.5_s5/select/checkpoint-000000230000/.eval_validation_i0.5/.hydra/overrides.yaml}
cd "$(dirname "$0")/../../.."
mapfile -t args < <(.venv/bin/python -c "
import yaml
for a in yaml.safe_load(open('$O')):
    if not a.startswith(('eval.output=', '+_checkpoint=', *'${DROP:-@@}'.split(','))):
        print(a)")
MUJOCO_GL=egl .venv/bin/python -m auv_torchrl.evaluate "${args[@]}" "eval.output=$out" "+_checkpoint=$pol" \
  "hydra.run.dir=$(dirname "$out")/.eval_$(basename "$out" .json)" "$@"
