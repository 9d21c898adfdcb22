"""Shared helpers of the training layer: env construction and ``k=v`` parsing."""

from __future__ import annotations

import gymnasium as gym
import yaml

from exo_envs import IMPULSIVE_WALK as ENV_ID  # noqa: F401 (re-exported; importing exo_envs registers the ids)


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


def make_env(env_id: str, env_kwargs: dict, seed: int | None = None, residual_scale: float | None = None,
             shaping: dict | None = None, residual_base: str = "nominal"):
    """A monitored env (SB3's Monitor keeps episode returns and lengths); with
    ``residual_scale`` (N m s) its actions are residuals around ``residual_base``
    (:class:`train.residual.ResidualAction`); with ``shaping`` (kwargs of
    :class:`train.shaping.GaitPotentialShaping`) its reward is shaped towards the gait."""
    from stable_baselines3.common.monitor import Monitor

    env = gym.make(env_id, **env_kwargs)
    if residual_scale is not None:
        from .residual import ResidualAction

        env = ResidualAction(env, residual_scale, residual_base)
    if shaping:
        from .shaping import GaitPotentialShaping

        env = GaitPotentialShaping(env, **shaping)
    env = Monitor(env, info_keywords=("W", "admissible"))
    if seed is not None:
        env.reset(seed=seed)
        env.action_space.seed(seed)
    return env
