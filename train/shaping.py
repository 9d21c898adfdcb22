"""Potential-based reward shaping towards the periodic gait (a learning aid, not the task).

The fall penalty is all-or-nothing, and a policy must hit the corrective impulses within
about 0.05 N m s to survive a step: random exploration almost never does, so PPO gets no
gradient. Shaping with a potential of the pre-impact state (Ng, Harada & Russell 1999),

    r' = r + gamma * Phi(s') - Phi(s),   Phi(s) = -weight * min(|(s - s*) / scale|, cap),

(Phi = 0 at a terminal state) rewards every step that ends nearer the nominal pre-impact
state s* and leaves the optimal policy unchanged. ``s`` is the env's pre-impact q1..q5 (rad)
and dq1..dq5 (rad/s) (``pre_impact_state``, whatever the observation's layout), scaled by
``angle_scale`` and ``rate_scale``; a state that is not finite is at the cap.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np


class GaitPotentialShaping(gym.Wrapper):
    def __init__(
        self,
        env: gym.Env,
        weight: float,
        gamma: float,
        angle_scale: float = 0.01,
        rate_scale: float = 0.1,
        cap: float = 100.0,
    ):
        super().__init__(env)
        if env.unwrapped.randomised_model:
            raise ValueError("the potential is the nominal gait's: shaping needs the *_spread kwargs at 0")
        nominal = env.unwrapped.gait_step.nominal
        self.nominal = np.concatenate([nominal.x[:5], nominal.xdot_b[:5]])
        self.scale = np.array([angle_scale] * 5 + [rate_scale] * 5)
        self.weight, self.gamma, self.cap = float(weight), float(gamma), float(cap)
        self._phi = 0.0

    def potential(self) -> float:
        """Phi of the env's pre-impact state."""
        x, xdot = self.env.unwrapped.pre_impact_state
        d = np.linalg.norm((np.r_[x[:5], xdot[:5]] - self.nominal) / self.scale)
        return -self.weight * (min(d, self.cap) if np.isfinite(d) else self.cap)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._phi = self.potential()
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        phi = 0.0 if terminated else self.potential()
        shaping = self.gamma * phi - self._phi
        self._phi = phi
        info = {**info, "reward_shaping": shaping}
        return obs, reward + shaping, terminated, truncated, info
