"""SB3 on the native vector env: :class:`SB3VecEnv` adapts a Gymnasium ``VectorEnv`` with
``AutoresetMode.SAME_STEP`` (``exo_envs/ImpulsiveWalk-v0``'s vector entry point) to
Stable-Baselines3's ``VecEnv``, which does not consume Gymnasium's vector API.

SB3's conventions: ``reset()`` returns observations only; ``step_wait`` returns the reset
observation of a sub-env whose episode ended, with the last one in
``info["terminal_observation"]`` and ``info["TimeLimit.truncated"]``; infos are a list of
dicts, built from the vector env's arrays with what SB3 reads: W and admissible (the
episode's last step's, which ``VecMonitor(info_keywords=...)`` keeps) and, at an episode's
end, the terminal observation. ``VecNormalize`` and ``VecMonitor`` stack
on top as on any ``VecEnv``. ``residual_scale``: the policy's actions are residuals of at
most that many N m s around the periodic gait's optimal impulses, as
:class:`train.residual.ResidualAction` (base ``"nominal"``) makes them for a single env.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env import VecEnv

import exo_envs  # noqa: F401  (registers the ids)

from .common import MONITOR_KEYWORDS


def make_vector(
    env_id: str, num_envs: int, env_kwargs: dict, residual_scale: float | None = None, residual_base: str = "nominal"
) -> "SB3VecEnv":
    """``num_envs`` envs of ``env_id`` in one native vector env, as an SB3 ``VecEnv``."""
    vec = gym.make_vec(
        env_id,
        num_envs=num_envs,
        vectorization_mode="vector_entry_point",
        autoreset_mode=AutoresetMode.SAME_STEP,
        **env_kwargs,
    )
    return SB3VecEnv(vec, residual_scale, residual_base)


class SB3VecEnv(VecEnv):
    """See the module docstring."""

    def __init__(self, vec, residual_scale: float | None = None, residual_base: str = "nominal"):
        if vec.metadata.get("autoreset_mode") != AutoresetMode.SAME_STEP:
            raise ValueError("SB3VecEnv needs a vector env with autoreset_mode=SAME_STEP")
        self.vec = vec.unwrapped
        super().__init__(self.vec.num_envs, self.vec.single_observation_space, self.vec.single_action_space)
        self._seeds: list[int | None] = [None] * self.num_envs
        self._actions = None
        self.residual = None  # (base actions of the envs now, gain) of residual actions
        if residual_scale is not None and residual_base == "expert":  # BrakeWalk-v0's, of every env at once
            from baselines.brake_expert import BrakeExpert

            from .residual import residual_gain

            expert = BrakeExpert(self.vec)
            self.residual = (expert.actions, residual_gain(self.vec.envs[0], residual_scale))
        elif residual_scale is not None:
            from .residual import ResidualAction

            first = ResidualAction(self.vec.envs[0], residual_scale, residual_base)
            base = first.base()
            self.residual = (lambda: base, first.gain)

    def reset(self):
        seeds = None if self._seeds[0] is None else [int(s) for s in self._seeds]
        obs, _ = self.vec.reset(seed=seeds)
        self._seeds = [None] * self.num_envs
        return obs

    def step_async(self, actions):
        self._actions = np.asarray(actions)
        if self.residual is not None:
            base, gain = self.residual
            self._actions = np.clip(base() + gain * np.clip(self._actions.astype(np.float64), -1.0, 1.0), -1.0, 1.0)

    def step_wait(self):
        obs, rewards, terminated, truncated, infos = self.vec.step(self._actions)
        dones = terminated | truncated
        kept = {k: infos[k].tolist() for k in MONITOR_KEYWORDS if k in infos}  # what VecMonitor keeps
        out = [{k: v[i] for k, v in kept.items()} for i in range(self.num_envs)]
        for i in np.where(dones)[0]:
            out[i]["terminal_observation"] = infos["final_obs"][i]
            out[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return obs, rewards.astype(np.float32), dones, out

    def seed(self, seed: int | None = None):
        self._seeds = [None if seed is None else seed + i for i in range(self.num_envs)]
        return self._seeds

    def close(self):
        self.vec.close()

    def _targets(self, indices):
        return [self.vec.envs[i] for i in self._get_indices(indices)]

    def get_attr(self, attr_name, indices=None):
        return [getattr(e, attr_name) for e in self._targets(indices)]

    def set_attr(self, attr_name, value, indices=None):
        for e in self._targets(indices):
            setattr(e, attr_name, value)

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        return [getattr(e, method_name)(*method_args, **method_kwargs) for e in self._targets(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._targets(indices)]
