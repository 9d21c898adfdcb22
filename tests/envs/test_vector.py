"""The native vector env (vector_entry_point) against N single envs."""

import gymnasium as gym
import numpy as np
import pytest

from baselines.expert import nominal_action
from exo_envs import IMPULSIVE_WALK as ID

RANDOMISED_MODELS = dict(payload_spread=0.2, link_mass_spread=0.075, step_length_spread=0.075, model_grid=4)


@pytest.mark.parametrize(
    "device,extra", [("none", {}), ("passive", {}), ("passive", RANDOMISED_MODELS)], ids=["none", "passive", "models"]
)
def test_vector_env_equals_single_envs(device, extra):
    """Same seeds, same actions: observations, rewards, flags and energies equal to 1e-12,
    across an autoreset (the biped alone falls within a few steps of constant impulses);
    under model randomisation each sub-env integrates its own model in the one batch."""
    n, kwargs = 4, dict(device=device, reset_noise_scale=0.01, max_steps=3, **extra)
    vec = gym.make_vec(ID, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)
    singles = [gym.make(ID, **kwargs) for _ in range(n)]
    obs_v, _ = vec.reset(seed=10)
    obs_s = np.stack([e.reset(seed=10 + i)[0] for i, e in enumerate(singles)])
    np.testing.assert_array_equal(obs_v, obs_s)
    base = nominal_action(singles[0])
    rng = np.random.default_rng(0)
    done = np.zeros(n, bool)
    for _ in range(5):
        actions = base + rng.normal(0, 0.002, (n, base.size))
        obs_v, r_v, term_v, trunc_v, info_v = vec.step(actions)
        for i, e in enumerate(singles):
            if done[i]:
                o, _ = e.reset()
                r, term, trunc, W = 0.0, False, False, None
            else:
                o, r, term, trunc, info = e.step(actions[i])
                W = info["W"]
            np.testing.assert_allclose(obs_v[i], o, rtol=0, atol=1e-12)
            assert r_v[i] == pytest.approx(r, rel=1e-12, abs=1e-12)
            assert (term_v[i], trunc_v[i]) == (term, trunc)
            if W is not None:
                assert info_v["W"][i] == pytest.approx(W, rel=1e-12)
        done = term_v | trunc_v
    vec.close()


def test_vector_env_refuses_what_it_cannot_batch():
    with pytest.raises(ValueError, match="engine must be 'exact'"):
        gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", engine="pybullet")
    with pytest.raises(ValueError, match="num_envs"):
        gym.make_vec(ID, num_envs=0, vectorization_mode="vector_entry_point")
    vec = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point")
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros((3, 6)))
    with pytest.raises(ValueError, match="NaN"):
        vec.step(np.full((2, 6), np.nan))
