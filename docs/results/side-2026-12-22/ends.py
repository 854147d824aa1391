"""How the weak AUV's episodes end: per AUV and episode, the end reason, step, lateral and vertical error at the end,
and the action counts, on the first N of seed 5's validation episodes (env seeds 2000005..) in the training run's
own env and current (its config.yaml). python ends.py RUN_DIR POLICY N"""

import sys
from collections import Counter

import numpy as np
from omegaconf import OmegaConf

from auv_torchrl.agents.policy_io import load_policy
from auv_torchrl.training.factories import build_env

run_dir, pol, n_ep = sys.argv[1], sys.argv[2], int(sys.argv[3])
cfg = OmegaConf.load(f"{run_dir}/config.yaml")
env = build_env(cfg)
policy = load_policy(pol, env)
seed0 = int(cfg.seed) + 2000000
names = ["up", "down", "left", "right", "front", "back"]
acts = [Counter() for _ in range(3)]
reasons = [Counter() for _ in range(3)]
for k in range(n_ep):
    env.set_seed(seed0 + k)
    # torchrl's rollout; it goes on past the episode's end (a reset), so the trajectory is cut at the first done
    traj = env.rollout(400, policy, break_when_any_done=False)
    done = traj.get(("next", "done")).reshape(len(traj), -1).any(-1).numpy()
    traj = traj[: int(np.argmax(done)) + 1 if done.any() else len(traj)]
    a = traj.get(("agents", "action")).argmax(-1).reshape(len(traj), 3).numpy()
    alive = traj.get(("agents", "alive")).reshape(len(traj), 3).numpy().astype(bool)
    info = {
        f: traj.get(("next", "agents", "info", f)).reshape(len(traj), 3).numpy()
        for f in ("success", "collision", "lost", "lateral_error", "vertical_error")
    }
    ended = []
    for i in range(3):
        acts[i].update(names[j] for j in a[alive[:, i], i])
        flags = ("success", "collision", "lost")
        hits = [
            (int(np.argmax(info[f][:, i].astype(bool))), n, f)
            for n, f in enumerate(flags)
            if info[f][:, i].any()
        ]
        if not hits:
            ended.append(None)
            continue
        t, _, f = min(hits)  # the first flag raised (at one step, in the order of flags)
        lat, ver = float(info["lateral_error"][t, i]), float(info["vertical_error"][t, i])
        ended.append(f"{f}@{t} lat{lat:+.1f} ver{ver:+.1f}")
        reasons[i][
            f
            if f != "lost"
            else (
                "lost-lat" + ("+" if lat > 0 else "-")
                if abs(lat) > 5.9
                else ("lost-low" if ver < 0 else "lost-high")
            )
        ] += 1
    print(k, " | ".join(str(e) for e in ended), flush=True)
for i in range(3):
    tot = sum(acts[i].values())
    print(f"AUV{i + 1}", dict(reasons[i]), {k: round(v / tot, 2) for k, v in sorted(acts[i].items())})
