"""Residual actions around a base controller (a learning aid, not part of the env).

The ballistic gait is a knife edge: the expert plus 0.1 N m s of action noise falls within a
step (benchmarks/impulse_precision.py), and a Gaussian policy that explores the env's full
range (+-50 N m s) falls at once. :class:`ResidualAction` makes the policy's zero action a
base controller's and its range ``residual_scale`` N m s around it, as residual RL does on
top of a hand-made controller. Bases:

- ``"nominal"``: the periodic gait's optimal impulses, a constant (feed-forward only: PPO
  must learn all the feedback); on AssistWalk-v0 the open-loop expert's;
- ``"linear_expert"``: :class:`baselines.linear_expert.LinearizedExpert`, the expert's
  feedback linearised at the simulated periodic state (walks on its own; PPO refines it);
- ``"expert"``: BrakeWalk-v0's :class:`baselines.brake_expert.BrakeExpert` (walks on its own).
  There ``residual_scale`` is in N m on each torque, and a learned brake's command moves by
  :data:`BRAKE_GAIN` per unit, so that the policy can flip the expert's rule.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

BASES = ("nominal", "linear_expert", "expert")
BRAKE_GAIN = 2.0
"""A learned brake's residual per action unit, around the expert's command +-1."""


def residual_gain(env, residual_scale: float) -> np.ndarray | float:
    """The env action per unit of residual: ``residual_scale`` over the env's own action unit
    (N m s of impulse, or N m of each torque limit on BrakeWalk-v0, its brakes :data:`BRAKE_GAIN`)."""
    config = env.unwrapped.config
    if config.ENV_NAME == "BrakeWalk-v0":
        gain = residual_scale / np.asarray(config.torque_limits)
        return np.r_[gain, [BRAKE_GAIN] * (config.action_size - len(gain))]
    return residual_scale / env.unwrapped.gait_step.impulse_scale


class ResidualAction(gym.ActionWrapper):
    """Action ``a`` in [-1, 1]^n -> env action ``base(s) + a * gain`` (:func:`residual_gain`)."""

    def __init__(self, env: gym.Env, residual_scale: float, base: str = "nominal"):
        super().__init__(env)
        if not residual_scale > 0:
            raise ValueError(f"residual_scale must be > 0 N m s, got {residual_scale}")
        if base not in BASES:
            raise ValueError(f"unknown residual base {base!r}; valid: {', '.join(BASES)}")
        self.residual_scale, self.base_name = float(residual_scale), base
        if base == "nominal":
            nominal = _nominal(env).astype(np.float64)
            self.base = lambda: nominal
        elif base == "expert":
            from baselines.brake_expert import BrakeExpert

            if env.unwrapped.config.ENV_NAME != "BrakeWalk-v0":
                raise ValueError("residual base 'expert' is BrakeWalk-v0's; the impulsive envs use 'linear_expert'")
            controller = BrakeExpert(env)
            self.base = lambda: controller.actions()[0]
        else:
            from baselines.linear_expert import LinearizedExpert

            controller = LinearizedExpert(env)
            self.base = lambda: controller.predict()[0].astype(np.float64)
        self.gain = residual_gain(env, self.residual_scale)
        self.action_space = gym.spaces.Box(-1.0, 1.0, env.action_space.shape, np.float32)

    def action(self, action):
        a = np.asarray(action, dtype=np.float64)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action contains NaN or inf: {a}")
        return np.clip(self.base() + self.gain * np.clip(a, -1.0, 1.0), -1.0, 1.0)


def _nominal(env) -> np.ndarray:
    """The periodic gait's optimal action of ImpulsiveWalk-v0 or AssistWalk-v0."""
    if env.unwrapped.config.ENV_NAME == "AssistWalk-v0":
        from baselines.assist.expert import AssistExpert

        return AssistExpert(env, replan=False).action
    from baselines.expert import nominal_action

    return nominal_action(env)
