"""Hostile input: every reproducer of the hardening issue gives a clear error or a correct
result (kwargs, actions, the env lifecycle, copies of PyBullet envs, friction, CLIs, MCAP)."""

import copy
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import exo_envs

ID, ASSIST, EXO3D = exo_envs.IMPULSIVE_WALK, exo_envs.ASSIST_WALK, exo_envs.EXO_WALK_3D


def test_assist_walk_on_pybullet_takes_reset_noise():
    env = gym.make(ASSIST, engine="pybullet", reset_noise_scale=0.05)
    obs, _ = env.reset(seed=0)
    assert np.all(np.isfinite(obs))
    env.close()


@pytest.mark.parametrize(
    "env_id,kwargs,match",
    [
        (ID, dict(step_period=50.0), "step_period must be in"),
        (ID, dict(payload_mass=1e7), "payload_mass must be in"),
        (ID, dict(link_mass_scale=0.0), "link_mass_scale must be in"),
        (ASSIST, dict(step_period=50.0), "step_period must be in"),
        (ID, dict(fall_penalty=1e308), "fall_penalty must be in"),
        (ID, dict(engine="pybullet", time_step=1e-9), "time_step must be in"),
        (EXO3D, dict(physics_rate=1e9), "physics_rate must be"),
        (ID, dict(max_steps=10**30), "max_steps must be"),
        (ID, dict(impulse_scale=1e300), "impulse_scale must be in"),
        (ID, dict(velocity_scale=1e300), "velocity_scale must be in"),
        (ID, dict(penalty_weight=1e308), "penalty_weight must be in"),
        (ID, dict(device="actuated", assisted_joints=("hip", "hip")), "repeats"),
        (ID, dict(project_impulses=1), "True or False"),
    ],
)
def test_meaningless_kwargs_are_refused_at_make(env_id, kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(env_id, **kwargs)


def test_one_joint_name_is_that_joint():
    env = gym.make(ID, device="actuated", assisted_joints="hip")
    assert env.unwrapped.config.assisted_joints == ("hip",)


@pytest.fixture(scope="module")
def walk():
    env = gym.make(ID, max_steps=3)
    yield env
    env.close()


@pytest.mark.parametrize(
    "action,match",
    [
        (["0.1"] * 6, "dtype"),
        (np.full(6, 0.1 + 0.1j), "dtype"),
        (np.zeros((2, 3)), r"shape \(2, 3\)"),
        (np.zeros((2, 6)), r"shape \(2, 6\)"),
        (np.zeros(7), r"shape \(7,\)"),
    ],
)
def test_actions_of_another_kind_or_rank_are_refused(walk, action, match):
    walk.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        walk.step(action)


def test_stepping_past_the_end_of_an_episode_is_an_error(walk):
    walk.reset(seed=0)
    for _ in range(3):
        _, reward, terminated, truncated, _ = walk.step(np.ones(6))
        if terminated or truncated:
            break
    assert terminated or truncated
    with pytest.raises(RuntimeError, match="episode has ended"):
        walk.step(np.ones(6))


def test_a_closed_env_says_so():
    env = gym.make(ID, engine="pybullet")
    env.reset(seed=0)
    env.close()
    for call in (lambda: env.step(np.zeros(6)), lambda: env.reset(seed=0)):
        with pytest.raises(RuntimeError, match="after close"):
            call()


def test_render_before_reset_is_an_error():
    env = gym.make(ID, render_mode="rgb_array")
    with pytest.raises(RuntimeError, match="reset"):
        env.unwrapped.render()


def test_vector_env_takes_numpy_integer_seeds():
    vec = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point")
    a, _ = vec.reset(seed=np.int64(3))
    b, _ = vec.reset(seed=3)
    np.testing.assert_array_equal(a, b)
    vec.close()


@pytest.mark.parametrize("env_id,action_size", [(ID, 6), (ASSIST, 16)])
def test_a_copied_pybullet_env_has_its_own_client(env_id, action_size):
    """The copy steps without disturbing the original, and collecting it leaves the
    original connected: the two walk the same step alike."""
    env = gym.make(env_id, engine="pybullet").unwrapped
    env.reset(seed=0)
    twin = copy.deepcopy(env)
    a = np.zeros(env.action_space.shape)
    first = twin.step(a)[0]
    del twin
    np.testing.assert_array_equal(env.step(a)[0], first)
    env.close()


def test_the_3d_env_refuses_a_copy():
    env = gym.make(EXO3D, duration=0.1)
    with pytest.raises(TypeError, match="cannot be copied"):
        copy.deepcopy(env.unwrapped)
    env.close()


def test_friction_cone_penalty_is_graded_for_pulling_impulses():
    """With a friction coefficient, random touchdowns whose impulses pull on the ground pay a
    finite penalty (N s), not an infinite one that ends the episode."""
    env = gym.make(ID, friction_coefficient=0.5, max_steps=2)
    rng = np.random.default_rng(0)
    pulled = 0
    for seed in range(12):
        env.reset(seed=seed)
        info = env.step(rng.uniform(-1, 1, 6))[4]
        pulled += any(np.isinf(v) for v in info["friction_required"].values())
        assert np.isfinite(info["penalties"]["friction_cone"]) and np.isfinite(info["reward_penalty"])
    assert pulled >= 1


def _cli(*args):
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize(
    "args",
    [
        ("baselines.ballistic", "sweep", "--out", "/dev/null/x"),
        ("baselines.ballistic", "solve", "--payload-mass", "nan"),
        ("baselines.zmp", "walk", "--out", "/dev/null/x", "--duration", "0.1"),
        ("baselines.zmp", "planar", "--step-length", "-1"),
        ("train.ppo", "--config", "/nonexistent.yaml"),
        ("train.ppo", "--timesteps", "-5"),
        ("train.evaluate", "--policy", "zero", "--env", "nope", "--out", "/tmp/exo_gym_nope"),
        ("train.evaluate", "--policy", "zero", "--episodes", "0", "--out", "/tmp/exo_gym_nope"),
        ("train.video", "--policy", "zero", "--steps", "-1"),
    ],
)
def test_clis_exit_2_with_one_line(args):
    r = _cli(*args)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_log_summary_refuses_a_file_that_is_not_mcap(tmp_path):
    path = tmp_path / "notes.mcap"
    path.write_text("not a log\n")
    r = _cli("exo_envs.logs.summary", str(path))
    assert r.returncode == 2 and "not an MCAP file" in r.stderr and "Traceback" not in r.stderr


def test_recorder_errors_name_the_path():
    from exo_envs.wrappers import McapRecorder

    with pytest.raises(OSError, match="/dev/null/x.mcap"):
        McapRecorder(gym.make(ID), "/dev/null/x.mcap")


@pytest.mark.parametrize("fraction", [0.5, 0.99])
def test_log_summary_recovers_a_cut_file_and_says_where_it_stops(tmp_path, fraction):
    from exo_envs.logs.summary import summarize
    from exo_envs.wrappers import McapRecorder

    path = tmp_path / "walk.mcap"
    from baselines.expert import nominal_action

    env = McapRecorder(gym.make(ID, max_steps=3), path)
    env.reset(seed=0)
    for _ in range(3):
        env.step(nominal_action(env))
    env.close()
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(fraction * len(data))])
    text = summarize(str(cut))
    assert "recovered from a truncated file" in text and "it stops" in text
    assert int(text.split(": ")[1].split()[0]) > 0  # messages recovered
