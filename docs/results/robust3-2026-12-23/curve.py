"""robust3 learning curve: each 20k-frame checkpoint's validation success at 0.5 m/s (30 episodes) against the
run's wall time (checkpoint write times from its start), the first point at or above the letter marked."""
import json, sys
from pathlib import Path
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

run, out = Path(sys.argv[1]), Path(sys.argv[2])
t0 = (run / "job.yaml").stat().st_mtime
rows = []
for res in (run / "post" / "curve").glob("*/eval.json"):
    d = json.loads(res.read_text())
    frames = int(Path(d["config"]["checkpoint"]).parent.name[1:])
    ck = run / "checkpoints" / f"checkpoint-{frames:012d}" / "manifest.json"
    rows.append((frames, (ck.stat().st_mtime - t0) / 60, d["mean_success_rate"], [a["success_rate"] for a in d["per_agent"]]))
rows.sort()
first = next((r for r in rows if r[2] >= 0.9533), None)
fig, ax = plt.subplots(figsize=(7, 3.6))
ax.plot([r[1] for r in rows], [100 * r[2] for r in rows], "o-", label="mean of 3 AUVs, 30 validation episodes at 0.5 m/s")
ax.axhline(95.33, color="grey", ls="--", label="the letter at 0.5 m/s (95.33%)")
ax.axvline(rows[11][1] if len(rows) > 11 else 0, color="tab:orange", ls=":", label="240k frames: randomised currents from here")
if first:
    ax.plot(first[1], 100 * first[2], "r*", ms=14, label=f"first at or above: {first[0]//1000}k frames, {first[1]:.0f} min")
ax.set_xlabel("wall time (min, 2-core EPYC)"); ax.set_ylabel("success (%)"); ax.set_ylim(0, 102); ax.legend(fontsize=7, loc="lower right")
fig.tight_layout(); fig.savefig(out / "curve_walltime.png", dpi=110)
print("| frames (k) | wall (min) | mean | AUV1 / AUV2 / AUV3 |\n| --- | --- | --- | --- |")
for f, t, m, a in rows:
    print(f"| {f//1000} | {t:.1f} | {100*m:.1f}% | {' / '.join(f'{100*x:.0f}' for x in a)} |")
