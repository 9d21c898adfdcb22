"""GaitPotentialShaping: potential-based, so it telescopes over an episode."""

import gymnasium as gym
import numpy as np
import pytest

from exo_envs import IMPULSIVE_WALK as ID
from train.shaping import GaitPotentialShaping


def test_shaping_telescopes_to_minus_the_start_potential():
    env = GaitPotentialShaping(
        gym.make(ID, device="passive", max_steps=3, reset_noise_scale=0.05), weight=2.0, gamma=1.0
    )
    obs, _ = env.reset(seed=3)
    phi0 = env.potential()
    assert phi0 < 0  # the noisy start is off the gait
    total, done = 0.0, False
    rng = np.random.default_rng(0)
    while not done:
        obs, reward, term, trunc, info = env.step(rng.uniform(-0.2, 0.2, env.action_space.shape).astype(np.float32))
        total += info["reward_shaping"]
        done = term or trunc
    final = 0.0 if term else env.potential()
    assert total == pytest.approx(final - phi0, rel=1e-9, abs=1e-9)
    env.close()


@pytest.mark.parametrize("obs_mode", ["absolute", "relative"])
def test_nominal_state_has_zero_potential_whatever_the_observation(obs_mode):
    """The potential reads the env's state, not the observation's first entries (relative
    observations are offsets from the reference)."""
    env = GaitPotentialShaping(gym.make(ID, device="passive", obs_mode=obs_mode), weight=2.0, gamma=0.95)
    env.reset(seed=0)
    assert env.potential() == pytest.approx(0.0, abs=1e-9)
    env.unwrapped.place(env.nominal[:5] + 0.01, env.nominal[5:])  # 10 mrad off: one angle scale per link
    assert env.potential() == pytest.approx(-2.0 * np.sqrt(5), rel=1e-6)
    env.close()
