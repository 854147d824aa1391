"""A fingerprint of env rollouts: one SHA-256 over every step's physics state and everything the agents see.

`python -m auv_torchrl.envs.fingerprint [--steps N] [--seed S] [override ...]` runs the composer env of the
config (reset on episode end) under a seeded action sequence (mostly "front", some random moves) and hashes,
every step, qpos, qvel, xfrc_applied, each observation, the reward and each status key. Two commits that print
the same line simulate the same episodes bit for bit, so runs documented at one reproduce at the other (on the
same machine: BLAS and libm builds enter the bits). docs/SIM.md lists the configs checked for a speed change.
"""

from __future__ import annotations

import argparse
import hashlib
import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")


def fingerprint(overrides=(), steps: int = 1500, seed: int = 3) -> tuple[int, str]:
    """(episodes run, hex digest) of `steps` composer steps of the env that `overrides` configure."""
    import numpy as np

    from auv_torchrl.envs import make_env

    env = make_env(list(overrides), seed=seed)
    try:
        raw = env.composer_env
        rng = np.random.default_rng(seed)
        acts = np.where(rng.random((steps, env.n_agents)) < 0.8, 4, rng.integers(0, 6, (steps, env.n_agents)))
        digest, episodes = hashlib.sha256(), 1
        raw.reset()
        for a in acts:
            ts = raw.step(a)
            data = raw.physics.data
            for arr in (data.qpos, data.qvel, data.xfrc_applied, ts.reward):
                digest.update(np.ascontiguousarray(arr).tobytes())
            status = raw.task.status()
            for key in sorted(ts.observation):
                digest.update(np.ascontiguousarray(ts.observation[key]).tobytes())
            for key in sorted(status):
                digest.update(np.ascontiguousarray(status[key]).tobytes())
            if ts.last():
                raw.reset()
                episodes += 1
        return episodes, digest.hexdigest()
    finally:
        env.close()


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=1500)
    p.add_argument("--seed", type=int, default=3)
    p.add_argument(
        "overrides", nargs="*", help="Hydra overrides of the env config, e.g. current.intensity=1.0"
    )
    a = p.parse_args(argv)
    episodes, digest = fingerprint(a.overrides, a.steps, a.seed)
    print(f"{digest[:16]}  {a.steps} steps, {episodes} episodes, seed {a.seed}: {' '.join(a.overrides)}")


if __name__ == "__main__":
    main()
