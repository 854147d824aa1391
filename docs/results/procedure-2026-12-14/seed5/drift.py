"""Stacked (grouped) vs per-agent loop over many updates, with a float-noise reference (the loop fed the same
batch in another row order). Run from the repo root: `python docs/results/procedure-2026-12-14/seed5/drift.py 200`.
Each column: the largest parameter difference to the loop, relative to the largest parameter."""

import sys
import time

import torch

from auv_torchrl.agents.sac import LoopSACAgents, NetSpec, SACAgents
from auv_torchrl.envs import make_env

torch.set_num_threads(2)
N = int(sys.argv[1]) if len(sys.argv) > 1 else 100
torch.manual_seed(0)  # the rollout's random moves
env = make_env(["env.camera.size=32", "env.max_steps=60"], seed=3)
td = env.rollout(400, break_when_any_done=False)
env.close()
HP = dict(lr=5e-4, gamma=0.98, tau=0.005, alpha_init=1.0, target_entropy=None)
torch.manual_seed(1)
spec = NetSpec(image_size=32)
st = SACAgents(spec, **HP)
lp = LoopSACAgents(spec, **HP).copy_from(st)
lq = LoopSACAgents(spec, **HP).copy_from(st)


def params(loop, i, name):
    tree = getattr(loop.losses_[i], name).flatten_keys()
    return torch.cat([v.flatten() for k, v in sorted(tree.items()) if "vec_scale" not in k])


g = torch.Generator().manual_seed(0)
t0 = time.time()
for u in range(1, N + 1):
    idx = torch.randint(0, td.shape[0], (64,), generator=g)
    b = td[idx]
    perm = torch.randperm(64, generator=g)
    st.update(b)
    lp.update(b)
    lq.update(b[perm])
    if u in (1, 5, 10, 25, 50, 100, 200, 400) or u == N:
        sv = LoopSACAgents(spec, **HP).copy_from(st)
        row = []
        for i in range(3):
            for key, name in (("actor_network_params", "actor"), ("qvalue_network_params", "critic")):
                ref = params(lp, i, key)
                scale = ref.abs().max()
                d_st = (params(sv, i, key) - ref).abs().max() / scale
                d_nz = (params(lq, i, key) - ref).abs().max() / scale
                row.append(f"{name}{i + 1} st {d_st:.1e} noise {d_nz:.1e}")
        al = st.loss.log_alpha.detach().flatten().tolist()
        aref = [float(loss.log_alpha.detach()) for loss in lp.losses_]
        print(
            f"update {u} ({time.time() - t0:.0f} s): "
            + "; ".join(row)
            + f"; log_alpha st {[round(x, 4) for x in al]} loop {[round(x, 4) for x in aref]}",
            flush=True,
        )
