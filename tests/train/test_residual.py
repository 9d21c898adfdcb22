"""ResidualAction: PPO's zero action is the base controller's."""

import gymnasium as gym
import numpy as np
import pytest

from exo_envs import IMPULSIVE_WALK as ID
from tests.conftest import nominal_gait
from train.residual import ResidualAction


@pytest.fixture(scope="module")
def env():
    e = ResidualAction(gym.make(ID, device="passive", max_steps=3), residual_scale=4.0)
    yield e
    e.close()


def test_zero_residual_walks_the_nominal_step_at_the_solver_cost(env):
    env.reset(seed=0)
    _, _, terminated, _, info = env.step(np.zeros(env.action_space.shape, np.float32))
    assert not terminated and info["event"] == "touchdown"
    g = nominal_gait("passive")
    assert info["W_ds"] == pytest.approx(g.W_ds, rel=1e-6)  # same impulses, same state as the solver
    assert info["W"] == pytest.approx(g.W, rel=0.01)  # W_ss from PyBullet


def test_residual_range_is_residual_scale(env):
    u = env.unwrapped.gait_step
    full = env.action(np.ones(env.action_space.shape))
    np.testing.assert_allclose((full - env.base()) * u.impulse_scale, 4.0, rtol=1e-6)
    np.testing.assert_allclose(env.action(5 * np.ones(env.action_space.shape)), full)  # clipped to [-1, 1]


def test_bad_residual_input_fails_clearly(env):
    with pytest.raises(ValueError, match="NaN"):
        env.action(np.full(env.action_space.shape, np.nan))
    with pytest.raises(ValueError, match="residual_scale"):
        ResidualAction(env.env, residual_scale=0.0)


def test_linear_expert_base_walks_with_zero_residual():
    """The linearised expert as the base: zero residual keeps the gait (the expert's
    feedback is smooth near the periodic state)."""
    env = ResidualAction(gym.make(ID, device="passive", max_steps=4), 4.0, "linear_expert")
    env.reset(seed=0)
    for _ in range(4):
        _, _, terminated, truncated, info = env.step(np.zeros(env.action_space.shape, np.float32))
        assert not terminated and info["event"] == "touchdown"
    assert truncated
    env.close()


def test_assist_walk_s_nominal_base_is_the_open_loop_expert():
    """On AssistWalk-v0 the zero residual is the periodic step's optimal impulses: the first
    step costs the solver's W."""
    from baselines.assist.expert import AssistExpert
    from exo_envs import ASSIST_WALK

    e = ResidualAction(gym.make(ASSIST_WALK, criterion="total", max_steps=2), residual_scale=1.0)
    e.reset(seed=0)
    info = e.step(np.zeros(e.action_space.shape))[4]
    assert info["admissible"] and info["W"] == pytest.approx(AssistExpert(e, replan=False).solution.W, rel=1e-7)


@pytest.mark.parametrize("brakes", ["rule", "learned"])
def test_brake_walk_residuals_around_its_expert_in_the_wrapper_and_the_native_vector_env(brakes):
    """The zero residual is the expert's action, in the gym wrapper and in SB3's native vector
    env alike (the expert batched over the envs), and one unit moves a torque by residual_scale."""
    from baselines.brake_expert import BrakeExpert
    from exo_envs import BRAKE_WALK
    from train.vec_env import make_vector

    kwargs = {"brakes": brakes, "max_gait_steps": 2}
    env = ResidualAction(gym.make(BRAKE_WALK, **kwargs), 30.0, "expert")
    reference = gym.make(BRAKE_WALK, **kwargs)
    expert = BrakeExpert(reference)
    env.reset(seed=3)
    obs, _ = reference.reset(seed=3)
    vec = make_vector(BRAKE_WALK, 2, kwargs, 30.0, "expert")
    vec.seed(3)
    vec.reset()
    zero = np.zeros((2, env.action_space.shape[0]), np.float32)
    for _ in range(150):  # across the first touchdown
        a = expert.predict(obs)[0]
        np.testing.assert_allclose(env.action(zero[0]), a, atol=1e-6)  # the expert's action is float32
        obs, r, *_ = reference.step(a)
        _, r_wrapped, *_ = env.step(zero[0])
        vec_rewards = vec.step(zero)[1]
        assert r_wrapped == pytest.approx(r, rel=1e-6) and vec_rewards[0] == pytest.approx(r, rel=1e-6)
    base, limits = env.action(zero[0]), np.asarray(env.unwrapped.config.torque_limits)
    step = env.action(np.r_[np.ones(5), np.zeros(env.action_space.shape[0] - 5)]) - base
    inside = np.abs(base[:5]) < 0.5  # the torques not clipped at their limits
    np.testing.assert_allclose(step[:5][inside], (30.0 / limits)[inside], rtol=1e-9)
