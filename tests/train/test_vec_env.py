"""The SB3 adapter of the native vector env against N single envs."""

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import VecNormalize

from baselines.expert import nominal_action
from exo_envs import IMPULSIVE_WALK as ID
from train.vec_env import make_vector


def test_adapter_equals_single_envs_step_by_step():
    """SB3 semantics (same-step reset, terminal_observation) on top of the same physics."""
    n, kwargs = 3, dict(device="passive", reset_noise_scale=0.01, max_steps=2)
    vec = make_vector(ID, n, kwargs)
    singles = [gym.make(ID, **kwargs) for _ in range(n)]
    vec.seed(5)
    obs = vec.reset()
    ref = np.stack([e.reset(seed=5 + i)[0] for i, e in enumerate(singles)])
    np.testing.assert_array_equal(obs, ref)
    base = nominal_action(singles[0])
    rng = np.random.default_rng(0)
    for _ in range(5):
        actions = base + rng.normal(0, 0.002, (n, base.size))
        obs, rewards, dones, infos = vec.step(actions)
        for i, e in enumerate(singles):
            o, r, term, trunc, info = e.step(actions[i])
            assert rewards[i] == pytest.approx(r, rel=1e-6) and dones[i] == (term or trunc)
            assert infos[i]["W"] == pytest.approx(info["W"], rel=1e-12)
            if term or trunc:
                np.testing.assert_allclose(infos[i]["terminal_observation"], o, atol=1e-12)
                assert infos[i]["TimeLimit.truncated"] == (trunc and not term)
                o, _ = e.reset()
            np.testing.assert_allclose(obs[i], o, atol=1e-12)
    vec.close()


def test_adapter_carries_vecnormalize_and_attributes():
    vec = VecNormalize(make_vector(ID, 2, dict(device="none")))
    obs = vec.reset()
    assert obs.shape == (2, 14)
    assert [c.device for c in vec.get_attr("config")] == ["none", "none"]
    obs, r, d, infos = vec.step(np.zeros((2, 8)))
    assert np.all(np.isfinite(obs)) and len(infos) == 2
