"""Per-AUV training-time eval success (10 episodes a point) of run dirs, and the mean over points in [lo, hi] k frames."""
import json, sys
from pathlib import Path
lo, hi = 100_000, 140_000
for d in sys.argv[1:]:
    pts = sorted((json.loads(p.read_text()) for p in Path(d, "eval").glob("step_*.json")), key=lambda r: r["frames"])
    print(d)
    for r in pts:
        if r["frames"] % 20000 == 0 or r["frames"] >= lo:
            print(f"  {r['frames']:>7}", " ".join(f"{a['success_rate']:.1f}" for a in r["per_agent"]),
                  " lat", " ".join(f"{a['mean_lateral_error']:+.2f}" for a in r["per_agent"]))
    win = [r for r in pts if lo <= r["frames"] <= hi]
    if win:
        n = len(win[0]["per_agent"])
        print("  mean over", len(win), "points in [100k,140k]:", [round(sum(r["per_agent"][i]["success_rate"] for r in win) / len(win), 2) for i in range(n)])
