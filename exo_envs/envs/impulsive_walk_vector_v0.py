"""ImpulsiveWalk-v0 as a native vector env: N envs whose single supports run in one
parallel batch of the exact engine (:func:`exo_envs.sim.single_supports`; each env its own
model under model randomisation).

``gymnasium.make_vec("exo_envs/ImpulsiveWalk-v0", num_envs=N, vectorization_mode="vector_entry_point",
**kwargs)`` takes every kwarg of :class:`exo_envs.envs.impulsive_walk_v0.ImpulsiveWalkEnv`
(``engine`` must be ``"exact"``). Each sub-env is an ``ImpulsiveWalkEnv``: the double
support, the checks and the reward are its own code, only the integration is batched, so
the vector env equals N single envs (``tests/envs``). Autoreset (kwarg ``autoreset_mode``):
``AutoresetMode.NEXT_STEP`` (Gymnasium's default: the step after a sub-env's episode ends
resets it and ignores its action) or ``SAME_STEP`` (it is reset in the step that ends its
episode; ``info["final_obs"]``, ``info["final_info"]``, as ``SyncVectorEnv`` does; what
:class:`train.vec_env.SB3VecEnv` needs). ``reset(seed=s)`` seeds sub-env i with s + i.
``last_infos`` holds the sub-envs' own info dicts of the last step (the ending step's for
an episode that ended), without Gymnasium's batching.
"""

from __future__ import annotations

import numbers

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from exo_envs.sim import single_supports

from .impulsive_walk_v0 import ImpulsiveWalkEnv


class ImpulsiveWalkVectorEnv(VectorEnv):
    """See the module docstring."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP, **kwargs):
        mode = AutoresetMode(autoreset_mode)
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(f"autoreset_mode must be NEXT_STEP or SAME_STEP, got {mode}")
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        if not (isinstance(num_envs, (int, np.integer)) and num_envs >= 1):
            raise ValueError(f"num_envs must be a whole number >= 1, got {num_envs!r}")
        if kwargs.get("engine", "exact") != "exact":
            raise ValueError(
                "the vector env batches the exact engine: engine must be 'exact' "
                "(use gymnasium.make_vec(..., vectorization_mode='sync') for PyBullet)"
            )
        if kwargs.get("render_mode") is not None:
            raise ValueError("the vector env does not render; use a single env")
        kwargs.pop("max_episode_steps", None)  # the env truncates itself at max_steps
        self.envs = [ImpulsiveWalkEnv(**kwargs) for _ in range(num_envs)]
        self.num_envs = int(num_envs)
        first = self.envs[0]
        self.single_observation_space, self.single_action_space = first.observation_space, first.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._autoreset = np.zeros(self.num_envs, bool)
        self.last_infos: list[dict] = [{} for _ in range(self.num_envs)]

    def reset(self, *, seed=None, options=None):
        seeds = (
            [None] * self.num_envs
            if seed is None
            else ([int(seed) + i for i in range(self.num_envs)] if isinstance(seed, numbers.Integral) else list(seed))
        )
        if len(seeds) != self.num_envs:
            raise ValueError(f"expected {self.num_envs} seeds, got {len(seeds)}")
        super().reset(seed=seeds[0])  # the vector env's own generator (unused by the physics)
        obs, infos = [], {}
        for i, (env, s) in enumerate(zip(self.envs, seeds)):
            o, info = env.reset(seed=s, options=options)
            obs.append(o)
            infos = self._add_info(infos, info, i)
        self._autoreset[:] = False
        return np.stack(obs), infos

    def step(self, actions):
        actions = np.asarray(actions, dtype=np.float64)
        if actions.shape != self.action_space.shape:
            raise ValueError(f"actions must have shape {self.action_space.shape}, got {actions.shape}")
        if not np.all(np.isfinite(actions)):  # before any sub-env moves
            raise ValueError(
                f"actions contain NaN or inf in sub-env(s) {np.where(~np.isfinite(actions).all(1))[0].tolist()}"
            )
        n = self.num_envs
        obs = np.zeros((n,) + self.single_observation_space.shape, np.float32)
        rewards, terminated, truncated = np.zeros(n), np.zeros(n, bool), np.zeros(n, bool)
        infos, started = {}, {}
        for i, env in enumerate(self.envs):
            if self._autoreset[i]:
                obs[i], info = env.reset()
                infos = self._add_info(infos, info, i)
            else:
                started[i] = env.begin_step(actions[i])
        same_step = self.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
        if started:
            idx = list(started)
            runs = single_supports(
                [self.envs[i].engine for i in idx],
                np.stack([started[i][1] for i in idx]),
                np.stack([started[i][2] for i in idx]),
            )
            for i, run in zip(idx, runs):
                ds, _, _, clipped = started[i]
                obs[i], rewards[i], terminated[i], truncated[i], info = self.envs[i].end_step(ds, run, clipped)
                self.last_infos[i] = info
                if same_step and (terminated[i] or truncated[i]):
                    infos = self._add_info(infos, {"final_obs": obs[i].copy(), "final_info": info}, i)
                    obs[i], info = self.envs[i].reset()
                infos = self._add_info(infos, info, i)
        # next-step autoreset: reset at the next call what ended now (same-step: already reset)
        self._autoreset = (terminated | truncated) & (not same_step)
        return obs, rewards, terminated, truncated, infos

    def close_extras(self, **kwargs):
        for env in self.envs:
            env.close()
