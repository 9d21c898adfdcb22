"""The one rollout loop: seeds, episode ends and both policy conventions."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from exo_envs import IMPULSIVE_WALK
from exo_envs.rollout import rollout


class _Zero:
    def __init__(self, space):
        self.space = space

    def predict(self, obs, deterministic=True):
        return np.zeros(self.space.shape, dtype=self.space.dtype), None


def test_rollout_is_deterministic_and_accepts_both_policy_kinds():
    env = gym.make(IMPULSIVE_WALK, action_mode="velocity", max_steps=3, reset_noise_scale=0.01)
    zero = _Zero(env.action_space)
    seen = []
    first = rollout(env, zero, episodes=2, seed=5, on_step=lambda k, e, info: seen.append(k))
    again = rollout(env, lambda obs: zero.predict(obs)[0], episodes=2, seed=5)
    assert [ep.seed for ep in first] == [5, 6]
    assert seen == [k for k, ep in enumerate(first) for _ in range(ep.length)]
    for a, b in zip(first, again):
        assert a.rewards == b.rewards and a.terminated == b.terminated
    assert first[0].rewards != first[1].rewards  # another seed, another start
    for ep in first:  # velocity 0 walks the nominal gait: truncated at max_steps, all steps survived
        assert ep.length == 3 and not ep.terminated and ep.survived == 3
