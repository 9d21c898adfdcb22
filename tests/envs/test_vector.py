"""The native vector env (vector_entry_point) against N single envs."""

import gymnasium as gym
import numpy as np
import pytest

from baselines.expert import nominal_action
from exo_envs import IMPULSIVE_WALK as ID

NOISE_AND_DRIFT = dict(step_noise_scale=0.005, step_bias_angle=0.002, reset_noise_max=0.02)
RANDOMISED_MODELS = dict(payload_spread=0.2, link_mass_spread=0.075, step_length_spread=0.075, model_grid=4)


@pytest.mark.parametrize(
    "device,extra",
    [("none", {}), ("passive", {}), ("passive", RANDOMISED_MODELS), ("passive", NOISE_AND_DRIFT)],
    ids=["none", "passive", "models", "noise"],
)
def test_vector_env_equals_single_envs(device, extra):
    """Same seeds, same actions: observations, rewards, flags and energies bit for bit (one
    kernel steps both), across an autoreset (the biped alone falls within a few steps of
    constant impulses); under model randomisation each sub-env integrates its own model in the
    one batch; with per-step noise each draws from its own generator."""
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
            np.testing.assert_array_equal(obs_v[i], o)
            assert r_v[i] == r
            assert (term_v[i], trunc_v[i]) == (term, trunc)
            if W is not None:
                assert info_v["_W"][i] and info_v["W"][i] == W
                assert info_v["penalties"]["I_r2y >= 0"][i] == info["penalties"]["I_r2y >= 0"]
        done = term_v | trunc_v
    vec.close()


def test_vector_infos_are_arrays_with_gymnasium_masks():
    """Next-step autoreset: an env that ended is reset in the next call, its action ignored and
    its step's entries masked out; the reset's entries masked in."""
    vec = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", device="passive", max_steps=1)
    vec.reset(seed=0)
    actions = np.tile(nominal_action(vec.unwrapped.envs[0]), (2, 1))
    _, _, _, trunc, info = vec.step(actions)
    assert trunc.all() and info["W"].shape == (2,) and info["_W"].all() and info["admissible"].dtype == bool
    assert info["impulses_minus"].shape == (2, 6) and set(info["penalties"]) >= {"I_r2y >= 0", "_I_r2y >= 0"}
    _, rewards, _, _, info = vec.step(actions)  # the reset step
    assert not info.get("_W", np.zeros(2, bool)).any() and info["_obs_clipped"].all() and (rewards == 0).all()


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


def test_vector_env_lifecycle_errors_are_clear():
    vec = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point")
    actions = np.zeros((2,) + vec.single_action_space.shape)
    with pytest.raises(RuntimeError, match="before reset"):
        vec.step(actions)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="real numbers"):
        vec.step(np.full((2,) + vec.single_action_space.shape, "a"))
    vec.close()
    with pytest.raises(RuntimeError, match="after close"):
        vec.step(actions)


def test_assist_vector_env_equals_single_envs():
    """AssistWalk-v0's vector env: same seeds, same actions (the solver's, noisy), bit for bit
    against single envs through an autoreset, with the infos as masked arrays."""
    from exo_envs import ASSIST_WALK
    from tests.task.test_assist_batch import solver_action

    n, kwargs = 3, dict(reset_noise_scale=0.01, max_steps=2)
    vec = gym.make_vec(ASSIST_WALK, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)
    singles = [gym.make(ASSIST_WALK, **kwargs) for _ in range(n)]
    obs_v, _ = vec.reset(seed=4)
    np.testing.assert_array_equal(obs_v, np.stack([e.reset(seed=4 + i)[0] for i, e in enumerate(singles)]))
    base, rng = solver_action(singles[0].unwrapped), np.random.default_rng(1)
    done = np.zeros(n, bool)
    for _ in range(4):
        actions = np.clip(base + rng.normal(0, 1e-5, (n, base.size)), -1, 1)
        obs_v, r_v, term_v, trunc_v, info_v = vec.step(actions)
        assert info_v.get("impulses_minus", np.zeros((n, 12))).shape == (n, 12)
        for i, e in enumerate(singles):
            if done[i]:
                o, r, term, trunc = *e.reset()[:1], 0.0, False, False
            else:
                o, r, term, trunc, info = e.step(actions[i])
                assert info_v["_W"][i] and info_v["W_b"][i] == info["W_b"] and info_v["W"][i] == info["W"]
                assert info_v["checks"]["ZMP inside the stance sole"][i] == info["checks"]["ZMP inside the stance sole"]
            np.testing.assert_array_equal(obs_v[i], o)
            assert (r_v[i], term_v[i], trunc_v[i]) == (r, term, trunc)
        done = term_v | trunc_v
    vec.close()
    with pytest.raises(ValueError, match="engine must be 'exact'"):
        gym.make_vec(ASSIST_WALK, num_envs=2, vectorization_mode="vector_entry_point", engine="pybullet")
