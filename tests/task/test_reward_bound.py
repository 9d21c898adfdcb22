"""Falling early never pays under ``step_cost_cap`` (exo_envs.task.reward): property tests over
states, actions and kwargs."""

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from exo_envs import IMPULSIVE_WALK as ID
from exo_envs.task import TERMS, RewardWeights
from exo_envs.task.reward import compose_rewards

ENVS = {}


def _env(device, mode, cap, fall):
    key = (device, mode, cap, fall)
    if key not in ENVS:
        ENVS[key] = gym.make(ID, device=device, action_mode=mode, step_cost_cap=cap, fall_penalty=fall, max_steps=5)
    return ENVS[key]


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    device=st.sampled_from(["passive", "none"]),
    mode=st.sampled_from(["impulses", "velocity"]),
    fall=st.sampled_from([1000.0, 5000.0]),
    cap_share=st.floats(0.05, 0.95),
    seed=st.integers(0, 10_000),
    scale=st.floats(0.0, 1.0),
)
def test_a_capped_step_costs_at_most_the_cap_and_a_fall_more_than_walking_on(
    device, mode, fall, cap_share, seed, scale
):
    """Random actions from random starts: a step that does not fall costs at most the cap; one
    that falls at step k costs at least fall_penalty per step left, i.e. more than walking those
    steps at the cap; the terms sum to the reward."""
    cap = round(cap_share * fall, 3)
    env = _env(device, mode, cap, fall)
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    for k in range(1, 6):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-scale, scale, env.action_space.shape))
        assert np.isfinite(reward)
        assert sum(info[t] for t in TERMS) == pytest.approx(reward, rel=1e-9, abs=1e-6) or not np.isfinite(
            info["reward_energy"]
        )
        if terminated:
            steps_left = 5 - k + 1
            assert -reward >= fall * steps_left > cap * steps_left
            break
        assert -reward <= cap * (1 + 1e-12)
        if truncated:
            break


def test_the_cap_must_lie_below_the_fall_penalty():
    with pytest.raises(ValueError, match="step_cost_cap must lie in"):
        gym.make(ID, step_cost_cap=2000.0, fall_penalty=1000.0)
    with pytest.raises(ValueError, match="step_cost_cap"):
        gym.make(ID, step_cost_cap=-1.0)


def test_without_a_cap_the_reward_is_unchanged():
    weights, capped = RewardWeights(100.0, 1000.0, 20), RewardWeights(100.0, 1000.0, 20, 500.0)
    args = (np.array([300.0, 900.0]), np.array([[0.0], [2.0]]), np.zeros((2, 1)))
    r, terms, _ = compose_rewards(*args, weights, np.zeros(2, bool), 3)
    r_cap, terms_cap, _ = compose_rewards(*args, capped, np.zeros(2, bool), 3)
    np.testing.assert_array_equal(r, [-300.0, -1100.0])
    np.testing.assert_array_equal(r_cap, [-300.0, -500.0])
    assert terms["reward_cap"].tolist() == [0.0, 0.0] and terms_cap["reward_cap"].tolist() == [0.0, 600.0]


def test_a_blow_up_is_the_whole_episode_s_fall_and_the_terms_still_sum_to_it():
    """A non-finite cost (a blow-up) ends the episode at -fall_penalty (max_steps + 1), all of
    it in reward_fall; the finite row beside it keeps its own terms."""
    weights = RewardWeights(100.0, 1000.0, 20, 500.0)
    energy, penalties, target = np.array([np.nan, 300.0]), np.array([[1.0], [0.5]]), np.zeros((2, 1))
    reward, terms, ended = compose_rewards(energy, penalties, target, weights, np.zeros(2, bool), 4)
    assert reward[0] == -1000.0 * 21 and ended.tolist() == [True, False]
    total = sum(terms.values())
    np.testing.assert_array_equal(total, reward)
    assert terms["reward_fall"][0] == reward[0] and terms["reward_energy"][0] == 0.0
    assert terms["reward_energy"][1] == -300.0


BRAKE_ENVS = {}


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    brakes=st.sampled_from(["rule", "learned", "none"]),
    cap=st.floats(1.0, 40.0),
    margin=st.floats(0.1, 20.0),
    seed=st.integers(0, 10_000),
    scale=st.floats(0.0, 1.0),
)
def test_every_control_step_walked_on_brake_walk_pays(brakes, cap, margin, seed, scale):
    """BrakeWalk-v0 (the torque-level env): random torques and brake commands from random
    phases of the gait; every control step that does not fall has a positive reward (the alive
    bonus above the capped cost, progress >= 0), so from any state walking on returns more than
    falling under any discount; the terms sum to the reward."""
    from exo_envs import BRAKE_WALK

    cap, bonus = round(cap, 3), round(cap + margin, 3)
    key = (brakes, cap, bonus)
    if key not in BRAKE_ENVS:
        BRAKE_ENVS[key] = gym.make(
            BRAKE_WALK, brakes=brakes, step_cost_cap=cap, alive_bonus=bonus, reset_phase_max=1.0, max_gait_steps=1
        )
    env = BRAKE_ENVS[key]
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    for _ in range(60):
        _, reward, terminated, truncated, info = env.step(rng.uniform(-scale, scale, env.action_space.shape))
        assert sum(info[t] for t in (*TERMS, "reward_progress", "reward_alive")) == pytest.approx(reward, abs=1e-9)
        if terminated:
            assert info["reward_alive"] == 0.0
            break
        assert reward >= bonus - cap - 1e-9 > 0
        if truncated:
            break


def test_every_graded_term_of_the_single_support_has_its_unit_in_one_table():
    """The reference steps and the compiled batches read their units from UNIT_SCALES: every
    single-support check and every target term of both papers' steps is in it."""
    from exo_envs.model.assist.double_support import CONSTRAINT_NAMES
    from exo_envs.task.assist_batch import CHECKS
    from exo_envs.task.assist_step import TARGET_TERMS as ASSIST_TARGETS
    from exo_envs.task.reward import UNIT_SCALES
    from exo_envs.task.step_outcome import TARGET_TERMS

    single_support = {"r1y > 0 (single support)", "swing sole over the ground"}
    named = single_support | set(CHECKS[len(CONSTRAINT_NAMES) :]) | set(TARGET_TERMS) | set(ASSIST_TARGETS)
    assert named == set(UNIT_SCALES)
    assert all(scale > 0 for scale in UNIT_SCALES.values())


def test_penalty_weights_scale_their_named_terms_only():
    """compose_rewards: a term's multiplier scales its column's weight; unnamed columns keep
    penalty_weight; without names or multipliers the reward is the plain one."""
    energy, penalties, target = np.array([10.0]), np.array([[1.0, 2.0]]), np.array([[0.5]])
    plain = RewardWeights(100.0, 1000.0, 20)
    weighted = RewardWeights(100.0, 1000.0, 20, term_weights=(("b", 3.0), ("t", 0.0)))
    names = (["a", "b"], ["t"])
    r0, terms0, _ = compose_rewards(energy, penalties, target, plain, np.zeros(1, bool), 1, names=names)
    r1, terms1, _ = compose_rewards(energy, penalties, target, weighted, np.zeros(1, bool), 1, names=names)
    assert terms0["reward_penalty"][0] == -300.0 and terms0["reward_target"][0] == -50.0
    assert terms1["reward_penalty"][0] == -700.0 and terms1["reward_target"][0] == 0.0
    assert r1[0] == pytest.approx(sum(v[0] for v in terms1.values()))


@pytest.mark.parametrize(
    "env_id,kwargs",
    [(ID, {}), (ID, {"project_impulses": True}), ("exo_envs/AssistWalk-v0", {})],
    ids=["compiled", "reference", "assist"],
)
def test_an_env_s_penalty_weights_move_its_reward_by_the_named_term_alone(env_id, kwargs):
    """The same violent step with its most violated check weighted 3x: reward_penalty moves by
    exactly twice that check's weighted violation, nothing else changes; a name the env does
    not have is refused, naming the env's terms."""
    action = np.full(gym.make(env_id).action_space.shape, 0.8)

    def step(**weights):
        env = gym.make(env_id, **kwargs, **weights)
        env.reset(seed=0)
        _, reward, *_, info = env.step(action)
        return env, reward, info

    plain, r0, i0 = step()
    name = max(plain.unwrapped.gait_step.term_names, key=lambda k: i0["penalties"].get(k, 0.0))
    violation = plain.unwrapped.config.penalty_weight * i0["penalties"][name]
    assert violation > 0  # the step violates a check
    _, r1, i1 = step(penalty_weights={name: 3})
    term = "reward_target" if name.endswith("_off") else "reward_penalty"
    assert i1[term] == pytest.approx(i0[term] - 2 * violation, rel=1e-12)
    assert r1 == pytest.approx(r0 - 2 * violation, rel=1e-12) and i1["W"] == i0["W"]
    with pytest.raises(ValueError, match="names no term of this env"):
        gym.make(env_id, penalty_weights={"elbow": 2.0})
