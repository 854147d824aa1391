"""Per-AUV training-time eval success (10 episodes a point) of run dirs, and the mean over points in [lo, hi] k frames.

The points are read with auv-report's parser (report.results.collect: eval/step_<frames>.json, schema checked)."""

import sys
from pathlib import Path

from auv_torchrl.report.results import collect

lo, hi = 100_000, 140_000
for d in sys.argv[1:]:
    pts = collect([d]).curves.get(Path(d).resolve(), [])
    print(d)
    for r in pts:
        if r.frames % 20000 == 0 or r.frames >= lo:
            agents = r.raw["per_agent"]
            print(f"  {r.frames:>7}", " ".join(f"{s / r.episodes:.1f}" for s in r.successes),
                  " lat", " ".join(f"{a['mean_lateral_error']:+.2f}" for a in agents))
    win = [r for r in pts if lo <= r.frames <= hi]
    if win:
        n = win[0].n_agents
        print("  mean over", len(win), "points in [100k,140k]:",
              [round(sum(r.successes[i] / r.episodes for r in win) / len(win), 2) for i in range(n)])
