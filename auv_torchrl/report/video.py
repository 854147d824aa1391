"""`auv-report --video`: one held-out episode of a run's policy.pt, filmed by the env's overview camera (GIF)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auv_torchrl.errors import ReportError
from auv_torchrl.report.results import Inputs, load_train_config
from auv_torchrl.report.table import Table


@dataclass
class VideoSource:
    run_dir: Path
    cfg: dict[str, Any]


def pick_run(inputs: Inputs, main: Table, run_dir: Path | None) -> VideoSource:
    """The run to film: --video-run, else the main policy's run at its highest intensity (lowest seed)."""
    if run_dir is None:
        cands = [r for r in main.results if r.run_dir is not None and (r.run_dir / "policy.pt").is_file()]
        if not cands:
            raise ReportError(
                f"--video: no run dir with policy.pt and .hydra/config.yaml behind the {main.label} results; "
                "pass --video-run RUN_DIR"
            )
        best = max(cands, key=lambda r: (r.intensity, -(r.seed or 0)))
        run_dir = best.run_dir
    run_dir = Path(run_dir)
    if not (run_dir / "policy.pt").is_file():
        raise ReportError(f"--video: {run_dir} has no policy.pt")
    cfg = load_train_config(run_dir)
    if cfg is None:
        raise ReportError(f"--video: {run_dir} has no training config .hydra/config.yaml")
    return VideoSource(run_dir=run_dir, cfg=cfg)


def render_episode(src: VideoSource, out_dir: Path, size: tuple[int, int] = (240, 320)) -> str:
    """Play one episode on the held-out seed `seed + eval.seed_offset`; write out_dir/episode.gif."""
    import imageio.v3 as iio
    import numpy as np
    from omegaconf import OmegaConf

    from auv_torchrl.agents import load_policy
    from auv_torchrl.envs import make_env

    cfg = OmegaConf.create(src.cfg)
    h, w = size
    env = make_env(cfg)
    try:
        policy = load_policy(src.run_dir / "policy.pt", env)
        seed = int(cfg.seed) + int(cfg.get("eval", {}).get("seed_offset", 1_000_000))
        env.set_seed(seed)
        td = env.reset()
        frames = [np.asarray(env.render_overview(h, w))]
        env.rollout(
            int(cfg.env.max_steps),
            policy,
            tensordict=td,
            auto_reset=False,
            callback=lambda e, _td: frames.append(np.asarray(e.render_overview(h, w))),
            break_when_any_done=True,
        )
    finally:
        env.close()
    path = out_dir / "episode.gif"
    dt_ms = int(1000 * float(cfg.env.control_dt))
    iio.imwrite(path, np.stack(frames), extension=".gif", duration=dt_ms, loop=0)
    return path.name
