"""ImpulsiveWalk-v0's domain randomisation: seeded draws, an engine's drift after every single
support, each episode's model, and that model in the observation."""

import gymnasium as gym
import numpy as np
import pytest

from baselines.expert import BallisticExpert
from exo_envs import IMPULSIVE_WALK as ID
from exo_envs.model.geometry import joint_positions

from .test_impulsive_walk import MODEL_RANDOMISATION


def test_domain_randomisation_is_seeded_and_keeps_the_stance_foot_at_rest():
    """reset_noise_max draws each episode's noise level, step_noise_scale perturbs the rates
    after each single support; both are reproducible from the seed, and the perturbed start
    keeps the stance foot at rest (its ankle's velocity is zero)."""
    kwargs = dict(reset_noise_max=0.03, step_noise_scale=0.005, max_steps=3)
    runs = []
    for _ in range(2):
        e = gym.make(ID, **kwargs)
        obs, _ = e.reset(seed=4)
        obs2 = e.step(np.zeros(e.action_space.shape))[0]
        runs.append((obs, obs2, e.unwrapped.pre_impact_state))
        e.close()
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])
    plain = gym.make(ID, max_steps=3)
    assert not np.array_equal(plain.reset(seed=4)[0], runs[0][0])  # the noise moved the start
    step = plain.unwrapped.gait_step
    x, xdot = runs[0][2]
    J1, _ = step.pin.ankle_jacobians(x)
    np.testing.assert_allclose(J1 @ xdot, 0.0, atol=1e-9)


def test_an_identified_drift_is_added_scaled_per_episode_and_checked():
    """step_offset: the given drift (angles, then rates) after every single support, times
    U(1 - s, 1 + s) per episode from its seed, on top of step_bias's own; a list of the wrong
    length, a NaN or a value out of range is refused."""
    offset = np.array([3e-3, 3e-3, 3e-3, 3e-3, -7e-3, 0.02, 0.02, 0.02, 0.02, -0.05])
    exact = gym.make(ID, step_offset=offset.tolist(), max_steps=3)
    exact.reset(seed=0)
    np.testing.assert_array_equal(exact.unwrapped.drift, offset)
    spread = gym.make(ID, step_offset=offset.tolist(), step_offset_spread=0.5, max_steps=3)
    scales = []
    for seed in (1, 1, 2):
        spread.reset(seed=seed)
        u = spread.unwrapped.drift / offset
        np.testing.assert_allclose(u, u[0], rtol=1e-12)  # one scale for every entry
        scales.append(u[0])
    assert scales[0] == scales[1] != scales[2] and all(0.5 <= s <= 1.5 for s in scales)
    both = gym.make(ID, step_offset=offset.tolist(), step_bias_angle=0.005)
    biased = gym.make(ID, step_bias_angle=0.005)
    both.reset(seed=3), biased.reset(seed=3)
    np.testing.assert_allclose(both.unwrapped.drift[:5] - biased.unwrapped.drift[:5], offset[:5], atol=1e-15)
    for bad, match in (([0.0] * 9, "list of 10"), ([np.nan] * 10, "finite"), ([1.0] * 10, r"\[-0.5, 0.5\]")):
        with pytest.raises(ValueError, match=match):
            gym.make(ID, step_offset=bad)


def test_systematic_drift_moves_the_links_and_keeps_the_stance_ankle_in_place_and_at_rest():
    """BallisticStep.drifted adds the angle and rate offsets exactly; the stance ankle stays
    where it was and at rest (eq. 12); the env draws one drift per episode from its seed."""
    e = gym.make(ID, step_bias_angle=0.005, step_bias_rate=0.03, max_steps=3)
    step = e.unwrapped.gait_step
    x, xdot = step.nominal.x, step.nominal.xdot_a
    dq, dv = np.array([3e-3, 3e-3, 3e-3, 3e-3, -7e-3]), np.array([0.02, 0.02, 0.02, 0.02, -0.05])
    xn, xdn = step.drifted(x, xdot, dq, dv)
    np.testing.assert_allclose(xn[:5] - x[:5], dq, atol=1e-15)
    np.testing.assert_allclose(xdn[:5] - xdot[:5], dv, atol=1e-15)
    ankle = joint_positions(step.model, x)["ankle_1"]
    np.testing.assert_allclose(joint_positions(step.model, xn)["ankle_1"], ankle, atol=1e-12)
    J1, _ = step.pin.ankle_jacobians(xn)
    np.testing.assert_allclose(J1 @ xdn, 0.0, atol=1e-9)
    drifts = []
    for seed in (1, 1, 2):
        e.reset(seed=seed)
        drifts.append(e.unwrapped.drift.copy())
    np.testing.assert_array_equal(drifts[0], drifts[1])
    assert not np.array_equal(drifts[0], drifts[2])
    assert np.all(np.abs(drifts[0][:5]) < 0.05) and np.any(drifts[0] != 0)
    e.reset(seed=1)
    e.step(np.zeros(e.action_space.shape))
    plain = gym.make(ID, max_steps=3)
    plain.reset(seed=1)
    plain.step(np.zeros(plain.action_space.shape))
    np.testing.assert_allclose(e.unwrapped.x[:5] - plain.unwrapped.x[:5], drifts[0][:5], atol=1e-12)
    e.close(), plain.close()


def test_model_randomisation_draws_seeded_models_on_the_grid():
    """Each episode draws the payload, link masses and step length on model_grid points of
    value x (1 +- spread), from the seed; the spreads off, the env draws nothing."""
    e = gym.make(ID, max_steps=2, **MODEL_RANDOMISATION)
    u = np.linspace(-1, 1, 4)
    drawn = [e.reset(seed=s)[1]["model"] for s in (3, 3, 4, 5, 6, 7)]
    assert drawn[0] == drawn[1] and len({tuple(d.values()) for d in drawn}) > 2
    for d in drawn:
        assert np.isclose(d["payload_mass"], 40 * (1 + 0.2 * u)).any()
        assert np.isclose(d["link_mass_scale"], 1 + 0.075 * u).any()
        assert np.isclose(d["step_length"], 0.5 * (1 + 0.075 * u)).any()
    plain = gym.make(ID, max_steps=2)
    assert "model" not in plain.reset(seed=3)[1] and not plain.unwrapped.randomised_model
    e.close(), plain.close()


def test_a_randomised_episode_is_the_plain_env_of_its_model():
    """An episode under model randomisation is, step for step, the plain env built with the
    drawn kwargs: the same start (on that model's periodic gait: a zero relative observation),
    the same rewards, and the replanning expert (which follows the swapped gait step) walks
    it at that env's cost."""
    kwargs = dict(device="passive", action_mode="velocity", obs_mode="relative", max_steps=4)
    e = gym.make(ID, **kwargs, **MODEL_RANDOMISATION)
    expert = BallisticExpert(e)
    for seed in (1, 2):
        obs, info = e.reset(seed=seed)
        plain = gym.make(ID, **kwargs, **info["model"])
        obs_p, _ = plain.reset(seed=seed)
        np.testing.assert_array_equal(obs, obs_p)
        assert np.abs(obs).max() < 1e-3
        for _ in range(4):
            a = expert.predict(obs)[0]
            obs, r, term, trunc, step = e.step(a)
            obs_p, r_p, term_p, trunc_p, step_p = plain.step(a)
            np.testing.assert_array_equal(obs, obs_p)
            assert (r, term, trunc) == (r_p, term_p, trunc_p) and step["admissible"]
        plain.close()
    e.close()


def test_observe_model_appends_the_drawn_model():
    """``observe_model``: the observation is the plain one and then the episode's model
    relative to the defaults (the drawn one under model randomisation), which the relative
    observation alone cannot tell apart: each model starts on its own gait."""
    kwargs = dict(device="passive", action_mode="velocity", obs_mode="relative", max_steps=2)
    e = gym.make(ID, observe_model=True, **kwargs, **MODEL_RANDOMISATION)
    blind = gym.make(ID, **kwargs, **MODEL_RANDOMISATION)
    assert e.observation_space.shape == (16,)
    seen = set()
    for seed in (1, 2, 3):
        obs, info = e.reset(seed=seed)
        obs_b, _ = blind.reset(seed=seed)
        m = info["model"]
        relative = [m["payload_mass"] / 40 - 1, m["link_mass_scale"] - 1, m["step_length"] / 0.5 - 1]
        np.testing.assert_array_equal(obs[:13], obs_b)
        np.testing.assert_allclose(obs[13:], relative, rtol=1e-6)
        assert e.observation_space.contains(obs)
        seen.add(tuple(obs[13:]))
        plain = gym.make(ID, observe_model=True, **kwargs, **m)  # the drawn model, fixed
        np.testing.assert_array_equal(plain.reset(seed=seed)[0], obs)
        plain.close()
    assert len(seen) > 1
    nominal = gym.make(ID, observe_model=True, obs_mode="absolute", step_length=0.525)
    np.testing.assert_allclose(nominal.reset(seed=0)[0][14:], [0.0, 0.0, 0.05], atol=1e-7)
    e.close(), blind.close(), nominal.close()
