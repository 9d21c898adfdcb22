"""BrakeWalk-v0: the API (Gymnasium's and SB3's checks, bad input, determinism, the vector env
equal to single envs), the brakes' physics and the expert's walk."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import exo_envs  # noqa: F401
from baselines.brake_expert import BrakeExpert
from exo_envs import BRAKE_WALK
from exo_envs.task import TERMS


def rollout(env, actions, seed=0):
    obs, _ = env.reset(seed=seed)
    out = [obs.astype(float)]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append(np.r_[obs.astype(float), float(r)])
        if term or trunc:
            break
    return np.concatenate(out)


@pytest.mark.parametrize("kwargs", [{}, {"brakes": "learned"}, {"device": "none", "brakes": "none"}])
def test_gymnasium_and_sb3_checks(kwargs):
    from stable_baselines3.common.env_checker import check_env as sb3_check

    env = gym.make(BRAKE_WALK, **kwargs)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check(gym.make(BRAKE_WALK, **kwargs).unwrapped)
    assert env.action_space.shape == ((7,) if kwargs.get("brakes") == "learned" else (5,))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"device": "none"}, "no brakes"),
        ({"control_hz": 40}, "control_hz"),
        ({"control_hz": 50, "substeps": 5}, "physics step"),
        ({"torque_limits": (1.0, 2.0)}, "torque_limits"),
        ({"alive_bonus": 10.0}, "falling must never pay"),
        ({"step_cost_cap": None}, "falling must never pay"),
        ({"brakes": "sometimes"}, "brakes"),
        ({"speed": 1.0}, "unknown kwarg"),
    ],
)
def test_bad_kwargs_are_refused_with_the_reason(kwargs, message):
    with pytest.raises((ValueError, TypeError), match=message):
        gym.make(BRAKE_WALK, **kwargs)


def test_bad_actions_are_refused():
    env = gym.make(BRAKE_WALK)
    env.reset(seed=0)
    for bad in (np.full(5, np.nan), np.zeros(4), np.array(["a"] * 5)):
        with pytest.raises(ValueError):
            env.step(bad)


def test_same_seed_same_trajectory_and_the_vector_env_equals_single_envs():
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.3, 0.3, (60, 3, 7))
    kwargs = dict(brakes="learned", reset_noise_scale=0.02)
    singles = [rollout(gym.make(BRAKE_WALK, **kwargs), actions[:, i], seed=5 + i) for i in range(3)]
    assert np.array_equal(singles[0], rollout(gym.make(BRAKE_WALK, **kwargs), actions[:, 0], seed=5))
    vec = gym.make_vec(BRAKE_WALK, num_envs=3, vectorization_mode="vector_entry_point", **kwargs)
    obs, _ = vec.reset(seed=5)
    rows = [[o.astype(float)] for o in obs]
    done = np.zeros(3, bool)
    for a in actions:
        obs, r, term, trunc, _ = vec.step(a)
        for i in range(3):
            if not done[i]:
                rows[i].append(np.r_[obs[i], r[i]])
        done |= term | trunc
        if done.all():
            break
    for i in range(3):
        n = len(singles[i])
        assert np.array_equal(np.concatenate(rows[i])[:n], singles[i])


def test_the_terms_sum_to_the_reward_and_every_step_walked_pays():
    env = gym.make(BRAKE_WALK)
    env.reset(seed=0)
    c = env.unwrapped.config
    for _ in range(400):
        _, r, term, _, info = env.step(np.zeros(5))  # no torques: the biped falls
        assert sum(info[t] for t in (*TERMS, "reward_progress", "reward_alive")) == pytest.approx(r, abs=1e-9)
        assert info["reward_energy"] + info["reward_penalty"] + info["reward_cap"] >= -c.step_cost_cap - 1e-9
        if not term:  # every step walked pays: walking on returns more than falling
            assert r > 0
        else:
            break
    assert term and info["event"] == "fall" and info["reward_alive"] == 0


def test_a_slipping_brake_only_takes_energy_out():
    """With a weak brake on both knees and no torques, the mechanical energy never rises, and
    it falls by what the brakes' friction takes."""
    env = gym.make(BRAKE_WALK, brakes="learned", brake_torque=5.0)
    env.reset(seed=0)
    u = env.unwrapped
    energy = []
    slipped = False
    for _ in range(60):
        s, _ = u.state
        x, xd = u.dynamics.full_state(s)
        energy.append(float(u.dynamics.chain.kinetic_energy(x, xd) + u.dynamics.chain.potential_energy(x)))
        _, _, term, _, info = u.step(np.r_[np.zeros(5), 1.0, 1.0])
        slipped |= bool((u.brake_modes == 2).any())
        assert info["touchdown"] is False or info["touchdown"] == 0
        if term:
            break
    assert slipped
    assert np.all(np.diff(energy) <= 1e-6)


def expert_walk(**kwargs) -> np.ndarray:
    """The expert's walk of 6 step periods from seed 1: (J, length) of each walked gait step;
    it must not fall."""
    env = gym.make(BRAKE_WALK, max_gait_steps=6, **kwargs)
    expert = BrakeExpert(env)
    obs, _ = env.reset(seed=1)
    steps = []
    while True:
        obs, _, term, trunc, info = env.step(expert.predict(obs)[0])
        if info["touchdown"]:
            steps.append((info["step_energy"], info["step_length"]))
        if term or trunc:
            break
    assert trunc and not term
    env.close()
    return np.array(steps)


def test_the_expert_walks_the_episode_on_the_nominal_path_and_under_noise():
    for kwargs in ({}, {"reset_noise_scale": 0.01}):
        steps = expert_walk(**kwargs)
        assert len(steps) >= 4 and np.allclose(steps[:, 1], 0.5, atol=0.01) and np.all(steps[:, 0] > 0)


def test_render_shows_the_biped():
    env = gym.make(BRAKE_WALK, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape[2] == 3 and frame.std() > 0


def test_the_mcap_log_of_a_walk_reads_back(tmp_path):
    pytest.importorskip("foxglove")
    from exo_envs.logs.summary import read_log
    from exo_envs.wrappers import BrakeMcapRecorder

    path = tmp_path / "walk.mcap"
    env = BrakeMcapRecorder(gym.make(BRAKE_WALK, max_gait_steps=2), path)
    expert = BrakeExpert(env)
    obs, _ = env.reset(seed=0)
    while True:
        obs, _, term, trunc, _ = env.step(expert.predict(obs)[0])
        if term or trunc:
            break
    env.close()
    log = read_log(str(path))
    topics = [m[0] for m in log["messages"]]
    assert not log["truncated"]
    assert topics.count("/exo/control") == 100 and topics.count("/exo/gait_steps") >= 1 and "/exo/scene" in topics
    steps = [m[2] for m in log["messages"] if m[0] == "/exo/gait_steps"]
    assert steps[0]["step_length"] == pytest.approx(0.5, abs=0.01) and steps[0]["W"] > 0
