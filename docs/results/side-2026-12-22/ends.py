"""How the weak AUV's episodes end: per AUV and episode, the end reason, step, lateral and vertical error at the end,
and the action counts, on the first N of seed 5's validation episodes (env seeds 2000005..) in the training run's
own env and current (its config.yaml). python ends.py RUN_DIR POLICY N"""
import sys, numpy as np, torch
from collections import Counter
from omegaconf import OmegaConf
from torchrl.envs.utils import step_mdp
from auv_torchrl.training.factories import build_env
from auv_torchrl.agents.policy_io import load_policy
run_dir, pol, n_ep = sys.argv[1], sys.argv[2], int(sys.argv[3])
cfg = OmegaConf.load(f"{run_dir}/config.yaml")
env = build_env(cfg)
policy = load_policy(pol, env)
seed0 = int(cfg.seed) + 2000000
acts = [Counter() for _ in range(3)]
reasons = [Counter() for _ in range(3)]
names = ["up", "down", "left", "right", "front", "back"]
for k in range(n_ep):
    env.set_seed(seed0 + k)
    td = env.reset()
    ended = [None] * 3
    with torch.no_grad():
        for t in range(400):
            td = policy(td)
            a = td.get(("agents", "action")).argmax(-1).reshape(-1).tolist()
            alive0 = td.get(("agents", "alive")).reshape(-1).tolist()
            td = env.step(td)
            nxt = td.get("next"); info = nxt.get(("agents", "info"))
            for i in range(3):
                if alive0[i]:
                    acts[i][names[a[i]]] += 1
                if ended[i] is None:
                    for f in ("success", "collision", "lost"):
                        if bool(info.get(f).reshape(-1)[i]):
                            lat = float(info.get("lateral_error").reshape(-1)[i]); ver = float(info.get("vertical_error").reshape(-1)[i])
                            ended[i] = f"{f}@{t} lat{lat:+.1f} ver{ver:+.1f}"
                            reasons[i][f if f != "lost" else ("lost-lat" + ("+" if lat > 0 else "-") if abs(lat) > 5.9 else ("lost-low" if ver < 0 else "lost-high"))] += 1
            if bool(nxt.get("done").any()):
                break
            td = step_mdp(td)
    print(k, " | ".join(str(e) for e in ended), flush=True)
for i in range(3):
    tot = sum(acts[i].values())
    print(f"AUV{i+1}", dict(reasons[i]), {k: round(v / tot, 2) for k, v in sorted(acts[i].items())})
