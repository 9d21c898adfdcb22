"""Residual actions around the periodic gait's impulses (a learning aid, not part of the env).

The ballistic gait is a knife edge: from the nominal pre-impact state, the nominal impulses
plus 0.05 N m s of noise keep the biped walking for only 1-2 steps (the free trunk and swing
leg amplify any error in single support), and a Gaussian policy that explores with the
env's full range (+-50 N m s) falls at once. :class:`NominalResidual` makes the policy's
zero action the impulses of the periodic gait (``baselines.expert.nominal_action``) and its
range ``residual_scale`` N m s around them, so PPO learns the feedback that keeps the gait,
as residual RL does on top of a feed-forward controller.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np


class NominalResidual(gym.ActionWrapper):
    """Action ``a`` in [-1, 1]^n -> env action ``a_nominal + a * residual_scale / impulse_scale``."""

    def __init__(self, env: gym.Env, residual_scale: float):
        from baselines.expert import nominal_action

        super().__init__(env)
        if not residual_scale > 0:
            raise ValueError(f"residual_scale must be > 0 N m s, got {residual_scale}")
        self.residual_scale = float(residual_scale)
        self.nominal = nominal_action(env).astype(np.float64)
        self.gain = self.residual_scale / env.unwrapped.impulse_scale
        self.action_space = gym.spaces.Box(-1.0, 1.0, env.action_space.shape, np.float32)

    def action(self, action):
        a = np.asarray(action, dtype=np.float64)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action contains NaN or inf: {a}")
        return (self.nominal + self.gain * np.clip(a, -1.0, 1.0)).astype(np.float32)
