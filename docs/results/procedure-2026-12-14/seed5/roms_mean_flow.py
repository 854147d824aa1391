"""The default ROMS current's mean flow per episode at 0.5 m/s over the operating box and window (routes head east)."""
import numpy as np
from auv_torchrl.envs import make_env, unwrap_env
from auv_torchrl.ocean.field import strength_points, strength_times
env = make_env(["current.intensity=0.5"], seed=0)
e = unwrap_env(env)
f = e.field
print(type(f).__name__, "box", f.box)
pts = strength_points(f.box)
res = []
for ep in range(30):
    env.reset()
    v = np.stack([f.velocity(float(t), pts) for t in strength_times(f.duration_s)])
    res.append(v[..., :2].mean(axis=(0, 1)))
res = np.array(res)
print("per-episode mean (u east, v north) m/s:\n", np.round(res, 3))
print("mean over episodes", res.mean(0), "frac v<0", (res[:, 1] < 0).mean())
