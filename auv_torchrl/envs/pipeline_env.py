"""AUVPipelineEnv: the composer PipelineTask as a TorchRL multi-agent EnvBase (keys: docs/ARCHITECTURE.md)."""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict
from torchrl.data import Bounded, Categorical, Composite, OneHot, Unbounded
from torchrl.envs import EnvBase
from torchrl.envs.common import _cache_value

from auv_torchrl.envs.step_mdp import FastStepMDP
from auv_torchrl.sim import episode_duration, make_composer_env, operating_box, validate_env_config

INFO_FLOAT = ("vertical_error", "lateral_error", "progress", "path_heading", "distance_to_target")
INFO_BOOL = ("success", "collision", "lost", "pipe_in_view")
INFO_KEYS = INFO_BOOL + INFO_FLOAT

# The wrapper builds 4 TensorDicts per step from tensors it made itself with the right shapes and device: skip
# the per-leaf validation of the public constructor (tensordict is pinned, so the private fast path is there).
_new_td = TensorDict._new_unsafe


class AUVPipelineEnv(EnvBase):
    """N AUVs, one group "agents" with batch [N]; the env's own batch size is [].

    Per-agent done/terminated/truncated live under "agents" (observation entries: the episode goes on until
    every AUV is done; only the root done/terminated/truncated end it). A done AUV stays put; its rows have
    ("agents", "alive") False from the next observation on and reward 0.

    Public attributes: `env_cfg` (the validated sim.config.EnvConfig), `field` (the current field),
    `composer_env` (the dm_control composer Environment it wraps) and `task` (its sim.task.PipelineTask)."""

    batch_locked = True

    def __init__(self, env_cfg, current_cfg, seed: int | None = None, device="cpu"):
        from auv_torchrl.ocean import make_current_field
        from auv_torchrl.sim.config import as_env_config

        env_cfg = as_env_config(env_cfg)
        validate_env_config(env_cfg, current_cfg)

        super().__init__(device=device, batch_size=torch.Size([]))
        self.env_cfg = env_cfg
        self.n_agents = n = int(env_cfg.n_agents)
        field = make_current_field(
            current_cfg, box=operating_box(env_cfg), duration_s=episode_duration(env_cfg)
        )
        self.field = field
        self.composer_env = make_composer_env(env_cfg, field, seed=seed)
        self.task = self.composer_env.task
        size = int(env_cfg.camera.size)
        obs = Composite(
            pixels=Bounded(0, 255, shape=(n, 3, size, size), dtype=torch.uint8, device=device),
            current=Unbounded(shape=(n, 3), dtype=torch.float32, device=device),
            position=Unbounded(shape=(n, 3), dtype=torch.float32, device=device),
            pose=Unbounded(shape=(n, 3), dtype=torch.float32, device=device),
            shape=(n,),
        )
        info = Composite(
            {k: Categorical(2, shape=(n, 1), dtype=torch.bool, device=device) for k in INFO_BOOL}
            | {k: Unbounded(shape=(n, 1), dtype=torch.float32, device=device) for k in INFO_FLOAT},
            shape=(n,),
        )
        flag = Categorical(2, shape=(n, 1), dtype=torch.bool, device=device)
        self.observation_spec = Composite(
            agents=Composite(
                observation=obs,
                info=info,
                alive=flag.clone(),
                done=flag.clone(),
                terminated=flag.clone(),
                truncated=flag.clone(),
                shape=(n,),
            ),
        )
        self.action_spec = Composite(
            agents=Composite(action=OneHot(6, shape=(n, 6), dtype=torch.int64, device=device), shape=(n,))
        )
        self.reward_spec = Composite(
            agents=Composite(reward=Unbounded(shape=(n, 1), dtype=torch.float32, device=device), shape=(n,))
        )
        root_flag = Categorical(2, shape=(1,), dtype=torch.bool, device=device)
        self.done_spec = Composite(
            done=root_flag.clone(), terminated=root_flag.clone(), truncated=root_flag.clone()
        )
        self._ts = None
        self._bs_agents, self._bs_root = torch.Size([n]), torch.Size([])
        self._all_alive, self._zeros = np.ones(n, bool), np.zeros(n)

    # ---- EnvBase ---------------------------------------------------------------------------------
    def _set_seed(self, seed: int | None):
        self.composer_env.random_state.seed(seed)  # in place: what np.random.RandomState(seed) draws
        return seed

    def _reset(self, tensordict=None, **kwargs):
        self._ts = self.composer_env.reset()
        return self._pack(self._ts, reset=True)

    def _step(self, tensordict):
        act = tensordict.get(("agents", "action")).detach().cpu().numpy()
        action = act.argmax(-1) if act.ndim == 2 and act.shape[-1] == 6 else act.reshape(-1)
        self._ts = self.composer_env.step(action)
        return self._pack(self._ts, reset=False)

    @property
    @_cache_value
    def _step_mdp(self):
        """EnvBase's step_mdp, built in one pass (auv_torchrl.envs.step_mdp)."""
        return FastStepMDP(self, exclude_action=False)

    def _step_proc_data(self, next_tensordict):
        """EnvBase's version reshapes the rewards and fills in missing done keys: `_pack` already writes every
        done key and the reward in their spec shapes (tested equal), so it is skipped."""
        return next_tensordict

    def _pack(self, ts, reset: bool) -> TensorDict:
        """One numpy block per dtype, then zero-copy tensor views: each numpy or tensordict call here costs
        about a microsecond hot and several cold (after a render), so the wrapper makes as few as it can
        (np.array of a tuple of rows, not np.stack: the same block, less overhead)."""
        dev = self.device
        st = self.task.status_view()
        o = ts.observation
        term, trunc = st["terminated"], st["truncated"]
        done = term | trunc
        alive, done_t, term_t, trunc_t, *info_bool = torch.from_numpy(
            np.array((self._all_alive if reset else ~done, done, term, trunc, *map(st.get, INFO_BOOL)))[
                ..., None
            ]
        ).unbind(0)
        # info floats and the reward in one float32 block (a zero reward row at reset, left unused)
        floats = np.array((*map(st.get, INFO_FLOAT), self._zeros if reset else ts.reward), dtype=np.float32)
        *info_float, reward = torch.from_numpy(floats[..., None]).unbind(0)
        current, position, pose = torch.from_numpy(
            np.array((o["current"], o["position"], o["pose"]), dtype=np.float32)
        ).unbind(0)
        pixels = torch.from_numpy(np.ascontiguousarray(o["pixels"].transpose(0, 3, 1, 2)))
        bs = self._bs_agents
        obs = {"pixels": pixels, "current": current, "position": position, "pose": pose}
        info = dict(zip(INFO_BOOL, info_bool, strict=True)) | dict(zip(INFO_FLOAT, info_float, strict=True))
        agents = {
            "observation": _new_td(obs, batch_size=bs, device=dev, nested=False),
            "info": _new_td(info, batch_size=bs, device=dev, nested=False),
            "alive": alive,
            "done": done_t,
            "terminated": term_t,
            "truncated": trunc_t,
        }
        if not reset:
            agents["reward"] = reward
        all_done = bool(done.all())
        any_trunc = all_done and bool(trunc.any())
        root_done, root_term, root_trunc = torch.from_numpy(
            np.array(((all_done,), (all_done and not any_trunc,), (any_trunc,)))
        ).unbind(0)
        return _new_td(
            {
                "agents": _new_td(agents, batch_size=bs, device=dev, nested=False),
                "done": root_done,
                "terminated": root_term,
                "truncated": root_trunc,
            },
            batch_size=self._bs_root,
            device=dev,
            nested=False,
        )

    # ---- extras ----------------------------------------------------------------------------------
    def status(self) -> dict[str, np.ndarray]:
        return self.task.status()

    @property
    def route(self):
        """The current episode's pipeline route (auv_torchrl.sim.route.Route): privileged information."""
        return self.task.route

    def route_points(self) -> np.ndarray:
        """The current episode's pipeline centre line as [M, 3] points on the pipe's top (privileged)."""
        pts = self.task.route.points
        return np.column_stack([pts, np.full(len(pts), float(self.task.pipe_top))])

    def render_overview(self, height: int = 240, width: int = 320) -> np.ndarray:
        """A chase view of the formation (fog off), uint8 [H, W, 3], for report videos."""
        return self.task.render_overview(self.composer_env.physics, height, width)

    def close(self, *, raise_if_closed: bool = True):
        if getattr(self, "composer_env", None) is not None:
            self.task.close()
        return super().close(raise_if_closed=raise_if_closed)
