"""ExoWalk3D-v0: the Gymnasium and SB3 checks, determinism, bad input, and its expert against
the baseline's own PyBullet walk."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from baselines.zmp.expert import ZMPTracker
from exo_envs import EXO_WALK_3D as ID
from exo_envs.rollout import rollout
from exo_envs.task.reward import TERMS
from exo_envs.task.zmp_walk import CONTROLLERS


def test_check_env_gymnasium_and_sb3():
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(ID, duration=0.2)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(gym.make(ID, duration=0.2), warn=True)


def test_same_seed_same_trajectory():
    def run():
        env = gym.make(ID, duration=0.3, reset_noise_scale=0.01)
        env.reset(seed=3)
        rng = np.random.default_rng(0)
        return [env.step(rng.uniform(-0.2, 0.2, 8).astype(np.float32))[0] for _ in range(10)]

    np.testing.assert_array_equal(np.array(run()), np.array(run()))


@pytest.mark.parametrize("controller", list(CONTROLLERS))
def test_expert_is_the_baselines_walk(controller):
    """Action 0 commands exactly what baselines.zmp.walk.simulate does with each controller: the
    same COM, to round-off."""
    from baselines.zmp.walk import simulate

    env = gym.make(ID, duration=1.0, **CONTROLLERS[controller])
    (episode,) = rollout(env, ZMPTracker(env))
    assert episode.length == 100 and not episode.terminated
    e = env.unwrapped
    walk = simulate(e.plan, e.ik, controller=controller, until=1.0)
    i = int(round(1.0 * e.config.physics_rate)) - 1  # the walk's sample after 1.0 s of physics
    np.testing.assert_allclose(e.last["com"], walk.com[i], atol=1e-9)
    info = episode.infos[-1]
    assert info["energy"] > 0 and np.isfinite(info["zmp_margin"]) and abs(info["torso_roll"]) < 14.1
    assert not any(i["obs_clipped"] for i in episode.infos)  # the walk is far within the bounds
    own = {"reward_progress", "reward_zmp", "reward_roll"}  # the env's gains beside the composition's TERMS
    assert set(k for k in info if k.startswith("reward_")) == set(TERMS) | own
    assert all(info[k] == 0.0 for k in ("reward_penalty", "reward_target", "reward_cap"))
    for i, r in zip(episode.infos, episode.rewards):  # one composition: the terms sum to the reward
        assert sum(i[k] for k in i if k.startswith("reward_")) == pytest.approx(r, abs=1e-12)


def test_the_expert_survives_training_pushes_and_they_are_seeded():
    """8 N s pelvis pushes in random directions every ~1 s (more than twice the open loop's
    3.0 N s sideways, under the balanced walk's 12.0 at its weakest phase): the balanced expert
    walks on; the pushes appear in ``info`` and repeat with the seed."""

    def run():
        env = gym.make(ID, duration=3.0, push_min=8.0, push_max=8.0, push_interval=1.0)
        (episode,) = rollout(env, ZMPTracker(env))
        return episode, [i["push"] for i in episode.infos if np.any(i["push"])]

    (episode, pushes), (_, again) = run(), run()
    assert not episode.terminated and episode.length == 300
    assert len(pushes) >= 2 and all(np.linalg.norm(p) == pytest.approx(8.0) for p in pushes)
    np.testing.assert_array_equal(pushes, again)


def test_absolute_mode_nominal_action_walks_like_the_residual_one():
    env = gym.make(ID, action_mode="absolute", duration=0.5)
    (episode,) = rollout(env, ZMPTracker(env))
    assert not episode.terminated and episode.length == 50


@pytest.mark.parametrize(
    "kwargs,error,match",
    [
        (dict(action_mode="torque"), ValueError, "action_mode"),
        (dict(speed=-0.1), ValueError, "speed"),
        (dict(physics_rate=250.0), ValueError, "multiple of 100"),
        (dict(duration=float("nan")), ValueError, "finite"),
        (dict(bogus=1), TypeError, "bogus"),
        (dict(servo="motor"), ValueError, "servo"),
        (dict(push_min=5.0, push_max=2.0), ValueError, "push_max"),
        (dict(target_noise=-0.1), ValueError, "target_noise"),
    ],
)
def test_bad_kwargs_fail_at_make(kwargs, error, match):
    with pytest.raises(error, match=match):
        gym.make(ID, **kwargs)


def test_bad_actions_fail_clearly_and_large_ones_are_clipped():
    env = gym.make(ID, duration=0.1)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.full(8, np.nan, np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3, np.float32))
    assert env.step(np.full(8, 5.0, np.float32))[4]["action_clipped"]


def test_a_large_residual_falls_and_pays():
    env = gym.make(ID, duration=3.0)
    env.reset(seed=0)
    for _ in range(300):
        obs, r, term, trunc, info = env.step(np.tile([1.0, 1.0, -1.0, 1.0], 2).astype(np.float32))
        if term:
            break
    assert term and info["fell"] and info["reward_fall"] < 0 and np.all(np.isfinite(obs))
    assert env.observation_space.contains(obs)  # clipped to the bounds if the fall flung it past them


def test_render_rgb_array():
    env = gym.make(ID, render_mode="rgb_array", duration=0.1)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.std() > 5
