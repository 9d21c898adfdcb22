"""Shared helpers of the training layer: env construction and ``k=v`` parsing."""

from __future__ import annotations

from functools import partial

import gymnasium as gym
import yaml

from exo_envs import IMPULSIVE_WALK as ENV_ID  # noqa: F401 (re-exported; importing exo_envs registers the ids)
from exo_envs import config_class


def parse_kv(pairs: list[str] | None) -> dict:
    """``["device=passive", "max_steps=10"]`` -> ``{"device": "passive", "max_steps": 10}``."""
    out = {}
    for pair in pairs or []:
        if "=" not in pair:
            raise ValueError(f"expected key=value, got {pair!r}")
        key, value = pair.split("=", 1)
        parsed = yaml.safe_load(value)
        if isinstance(parsed, str):  # YAML 1.1 reads '1e-4' as a string
            try:
                parsed = float(parsed)
            except ValueError:
                pass
        out[key] = parsed
    return out


MONITOR_KEYWORDS = ("W", "admissible")
"""Info entries that SB3's Monitor keeps at each episode's end (the last step's W and admissibility)."""


def build_env(
    env_id: str,
    env_kwargs: dict,
    residual_scale: float | None = None,
    shaping: dict | None = None,
    residual_base: str = "nominal",
) -> gym.Env:
    """The env with the training layer's wrappers: with ``residual_scale`` (N m s) its actions
    are residuals around ``residual_base`` (:class:`train.residual.ResidualAction`); with
    ``shaping`` (kwargs of :class:`train.shaping.GaitPotentialShaping`) its reward is shaped
    towards the gait."""
    env = gym.make(env_id, **env_kwargs)
    if residual_scale is not None:
        from .residual import ResidualAction

        env = ResidualAction(env, residual_scale, residual_base)
    if shaping:
        from .shaping import GaitPotentialShaping

        env = GaitPotentialShaping(env, **shaping)
    return env


def make_vec(
    env_id: str,
    env_kwargs: dict,
    n_envs: int = 1,
    seed: int | None = None,
    subproc: bool = False,
    residual_scale: float | None = None,
    shaping: dict | None = None,
    residual_base: str = "nominal",
):
    """``n_envs`` monitored copies of :func:`build_env` in an SB3 VecEnv (SB3's ``make_vec_env``:
    env i is seeded ``seed + i``)."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    return make_vec_env(
        partial(build_env, env_id, env_kwargs, residual_scale, shaping, residual_base),
        n_envs=n_envs,
        seed=seed,
        vec_env_cls=SubprocVecEnv if subproc and n_envs > 1 else DummyVecEnv,
        monitor_kwargs={"info_keywords": MONITOR_KEYWORDS},
    )


EPISODE_STEPS = int(config_class(ENV_ID)().max_steps)
"""The gait steps of an ImpulsiveWalk-v0 episode by default (its ``max_steps``): what the
studies' "steps survived (of N)" count against."""
