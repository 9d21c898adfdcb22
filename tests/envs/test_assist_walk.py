"""AssistWalk-v0 (Aoustin 2015): the Gymnasium contract, bad input, the solver's expert
against the solver."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from baselines.assist.expert import AssistExpert
from exo_envs import ASSIST_WALK as ID


@pytest.fixture(scope="module", params=["exact", "pybullet"])
def env(request):
    e = gym.make(ID, max_steps=2, engine=request.param)
    yield e
    e.close()


def test_gymnasium_and_sb3_check_env(env):
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=False)


@pytest.mark.parametrize("distribution,criterion", [("knees", "total"), ("none", "human"), ("knees", "human")])
def test_the_expert_s_first_step_is_the_solver_s_and_returns_to_the_periodic_state(distribution, criterion):
    """The open-loop expert's first step costs the solver's W^b, W^ad and ends in the periodic
    state; ("knees", "human") is the env's default, whose optimal impulses the default
    impulse_scale must hold."""
    e = gym.make(ID, assisted_joints=distribution, criterion=criterion, max_steps=3)
    expert = AssistExpert(e, replan=False)
    obs, _ = e.reset(seed=0)
    obs, r, term, trunc, info = e.step(expert.predict(obs)[0])
    assert not term and info["admissible"]
    assert info["W_b"] == pytest.approx(
        expert.solution.W_b, rel=1e-7, abs=1e-9
    )  # the forward map against the SVD of the affine set
    assert info["W_ad"] == pytest.approx(
        expert.solution.W_ad, rel=1e-7, abs=1e-9
    )  # the forward map against the SVD of the affine set
    assert r == pytest.approx(-(info["W_b"] + (info["W_ad"] if criterion == "total" else 0.0)), abs=1e-3)
    u = e.unwrapped
    assert np.abs(u.x - u.gait_step.nominal_x)[:13].max() < 1e-7  # periodic: back at x(T), one step ahead
    assert np.abs(u.xdot - u.gait_step.nominal_xdot).max() < 1e-6


def test_same_seed_same_trajectory():
    runs = []
    for _ in range(2):
        e = gym.make(ID, reset_noise_scale=0.01, max_steps=2)
        obs, _ = e.reset(seed=3)
        a = np.full(e.action_space.shape, 0.1)
        runs.append(np.concatenate([obs, e.step(a)[0]]))
    assert np.array_equal(runs[0], runs[1])


def test_bad_actions(env):
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.full(env.action_space.shape, np.nan))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3))


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(assisted_joints="elbows"), "assisted_joints"),
        (dict(criterion="fun"), "criterion"),
        (dict(max_steps=0), "max_steps"),
        (dict(impulse_scale=-1.0), "impulse_scale"),
        (dict(stride=1), "stride"),
        (dict(engine="mujoco"), "engine"),
        (dict(time_step=0.1), "time_step"),
    ],
)
def test_bad_kwargs_fail_at_make(kwargs, match):
    with pytest.raises(TypeError if "stride" in kwargs else ValueError, match=match):
        gym.make(ID, **kwargs)


def test_violent_impulses_end_the_episode_cleanly(env):
    env.reset(seed=0)
    obs, r, term, trunc, info = env.step(np.ones(env.action_space.shape))
    assert np.all(np.isfinite(obs)) and np.isfinite(r)
    assert not info["admissible"]


def test_render_rgb_array():
    e = gym.make(ID, render_mode="rgb_array")
    e.reset(seed=0)
    frame = e.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.std() > 0


def test_pybullet_engine_converges_to_the_exact_one_at_first_order():
    """The solver's first step on both engines: the same double support, then PyBullet's
    first-order integration of the welded tree ends 5.4 deg off x(T) at 0.5 ms and half
    that at 0.25 ms (benchmarks/assist_agreement.py), the loops closed to 1e-4 m."""
    ends = {}
    for engine, time_step in (("exact", 5e-4), ("pybullet", 5e-4), ("pybullet", 2.5e-4)):
        e = gym.make(ID, engine=engine, time_step=time_step, assisted_joints="knees", criterion="total")
        obs, _ = e.reset(seed=0)
        obs, r, term, trunc, info = e.step(AssistExpert(e, replan=False).predict(obs)[0])
        ends[engine, time_step] = (e.unwrapped.x.copy(), info["W"])
        if engine == "pybullet":
            assert np.abs(e.unwrapped.gait_step.tree.loop_residuals(e.unwrapped.x)).max() < 1e-4
        e.close()
    exact_x, exact_W = ends["exact", 5e-4]
    off = {h: np.rad2deg(np.abs(ends["pybullet", h][0][:13] - exact_x[:13]).max()) for h in (5e-4, 2.5e-4)}
    assert all(ends["pybullet", h][1] == pytest.approx(exact_W, rel=1e-12) for h in off)  # same double support
    assert off[5e-4] < 8.0 and 1.6 < off[5e-4] / off[2.5e-4] < 2.4


def test_the_replanning_expert_walks_off_the_nominal_start():
    """Under reset noise the expert replans each step from the measured state (the BVP from
    it, warm-started, then the least-cost impulses): admissible steps near the solver's
    cost. 20/20 steps: docs/results.md."""
    e = gym.make(ID, assisted_joints="knees", criterion="total", reset_noise_scale=0.01, max_steps=3)
    expert = AssistExpert(e)
    obs, _ = e.reset(seed=1)
    for _ in range(3):
        obs, r, term, trunc, info = e.step(expert.predict(obs)[0])
        assert not term and info["admissible"] and expert.last_replan[0]
        assert info["W"] < 1.2 * expert.solution.W
    assert trunc


def test_the_chord_replanning_finds_the_full_newton_root():
    """The replanned BVP by the chord method (the periodic step's Jacobian, real flows) and by
    full Newton (complex-step Jacobians) from the same measured start: the same root."""
    from exo_envs.gait.assist import AssistBVP
    from exo_envs.model.assist import relabel_legs

    e = gym.make(ID, assisted_joints="knees", criterion="total", reset_noise_scale=0.03, max_steps=3)
    expert = AssistExpert(e)
    obs, _ = e.reset(seed=2)
    e.step(expert.predict(obs)[0])
    step, (x, _) = e.unwrapped.gait_step, e.unwrapped.pre_impact_state
    bvp = AssistBVP(step.params, step.step_length, step.step_period, start=relabel_legs(x))
    chord = bvp.solve(warm_start=step.motion, branch=step.branch, rate_jacobian=expert.rate_jacobian)
    full = bvp.solve(warm_start=step.motion, branch=step.branch)
    assert chord.converged and full.converged
    np.testing.assert_allclose(chord.initial_velocity, full.initial_velocity, atol=1e-8)


def test_pybullet_places_each_step_on_the_ground_so_the_expert_walks_at_0_1_ms():
    """PyBullet's steps end the swing sole a fraction of a millimetre under the ground (0.19 mm
    at 0.1 ms); the world places each step's stance sole back on it, so the offsets do not add up
    from step to step (they did: the replanned BVP failed at step 7 and the walk fell at step 8,
    benchmarks/assist_engine_gap.py). The angles are the state's own."""
    from exo_envs.model.assist.parameters import Y_HIP

    e = gym.make(ID, engine="pybullet", time_step=1e-4, assisted_joints="knees", criterion="total", max_steps=10)
    u = e.unwrapped
    tree = u.gait_step.tree
    world = u.engine
    x = u.gait_step.motion.x[0].copy()
    x[Y_HIP] -= 1e-3  # the stance sole 1 mm under the ground
    placed = world.set_state(x, u.gait_step.motion.xdot[0])
    assert tree.point(placed, "stance_sole")[1] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_array_equal(placed[:13], x[:13])
    expert = AssistExpert(e)
    obs, _ = e.reset(seed=0)
    for _ in range(10):
        obs, _, term, trunc, info = e.step(expert.predict(obs)[0])
        assert not term and expert.last_replan[0]
        assert abs(tree.point(u.x, "swing_sole")[1]) < 5e-4  # each step ends near the ground, no drift
    assert trunc
    e.close()
