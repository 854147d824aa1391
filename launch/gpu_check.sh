#!/usr/bin/env bash
# The prepared GPU check (at most ~5 minutes): a short training with the learner on the GPU (device=cuda,
# collector.num_workers=2 worker processes on the CPU) and the SAC update on cpu and cuda. Prints one JSON line.
#   bash launch/gpu_check.sh                 # uses .venv (make install), or PY=/path/to/python with CUDA torch
# Put its figures in docs/SCALING.md.
set -euo pipefail
cd "$(dirname "$0")/.."
export MUJOCO_GL=egl PYOPENGL_PLATFORM=egl TQDM_DISABLE=1 AUV_NO_PROGRESS=1
PY=${PY:-.venv/bin/python}
OUT=${OUT:-$(mktemp -d)}
"$PY" -c 'import sys, torch; sys.exit(0 if torch.cuda.is_available() else "gpu_check: torch sees no CUDA device")'
start=$(date +%s)
timeout 240 "$PY" -m auv_torchrl.train device=cuda collector.num_workers=2 collector.total_frames=3000 \
  env.camera.size=32 env.camera.backend=raycast eval.every_frames=0 checkpoint.every_frames=3000 \
  "hydra.run.dir=$OUT/run" > "$OUT/train.log" 2>&1 || { tail -20 "$OUT/train.log" >&2; exit 1; }
train_s=$(( $(date +%s) - start ))
"$PY" - "$OUT/run" "$train_s" <<'PYEOF'
import json, sys
from pathlib import Path

import torch

from auv_torchrl.bench.scaling import _update_ms

run, train_s = Path(sys.argv[1]), int(sys.argv[2])
progress = json.loads((run / "progress.json").read_text())
line = {
    "gpu": torch.cuda.get_device_name(0),
    "torch": torch.__version__,
    "train_device": progress.get("device"),
    "train_frames": progress["frames"],
    "train_updates": progress["updates"],
    "train_frames_per_s": progress["frames_per_s"],
    "train_wall_s": train_s,
    "seconds": progress["seconds"],
}
for device in ("cpu", "cuda"):
    for batch in (64, 256):
        line[f"update_{device}_batch{batch}_ms"] = _update_ms(device, batch, 32, reps=5)
print(json.dumps(line))
PYEOF
