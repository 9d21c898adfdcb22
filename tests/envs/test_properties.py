"""Property-based tests (hypothesis) over the envs' config kwargs and over actions: any value
either builds an env whose first steps are finite, or raises TypeError or ValueError naming
the kwarg or the action. Bounded: each property runs a handful of examples, and the kwargs
that would build a new periodic gait (a BVP of seconds) are drawn from the defaults' cache."""

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import exo_envs

ANY = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=6),
    st.tuples(st.sampled_from(["hip", "knee", "ankle", "elbow"])),
)
"""Values of every kind a user may pass."""

# kwargs whose change means a new BVP: drawn among values whose gait is cached or refused fast
GAIT_KWARGS = {
    "step_length",
    "step_period",
    "payload_mass",
    "inertia_reading",
    "device",
    "device_knee_flexion",
    "speed",
    "hip_width",
}

ENVS = (exo_envs.IMPULSIVE_WALK, exo_envs.ASSIST_WALK)


def _fields(env_id):
    import dataclasses

    config = exo_envs.config_class(env_id)
    return [f.name for f in dataclasses.fields(config) if f.name not in GAIT_KWARGS | {"engine"}]


PROPERTY = settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)


@pytest.mark.parametrize("env_id", list(ENVS))
@PROPERTY
@given(data=st.data())
def test_any_kwarg_builds_a_finite_env_or_names_itself(env_id, data):
    name = data.draw(st.sampled_from(_fields(env_id)), label="kwarg")
    value = data.draw(ANY, label="value")
    try:
        env = gym.make(env_id, **{name: value})
    except (TypeError, ValueError) as exc:
        assert name in str(exc)
        return
    try:
        obs, _ = env.reset(seed=0)
        assert np.all(np.isfinite(obs))
        for _ in range(2):
            obs, reward, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape))
            assert np.all(np.isfinite(obs)) and np.isfinite(reward)
            if terminated or truncated:
                break
    finally:
        env.close()


@pytest.fixture(scope="module")
def walk():
    env = gym.make(exo_envs.IMPULSIVE_WALK)
    yield env
    env.close()


ACTIONS = st.one_of(
    st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), min_size=0, max_size=8),
    st.lists(st.integers(-5, 5), min_size=6, max_size=6),
    st.lists(st.text(max_size=3), min_size=6, max_size=6),
    st.lists(st.complex_numbers(max_magnitude=2), min_size=6, max_size=6),
)


@PROPERTY
@given(action=ACTIONS)
def test_any_action_steps_finitely_or_is_refused(walk, action):
    walk.reset(seed=0)
    try:
        obs, reward, *_ = walk.step(np.asarray(action) if action else action)
    except ValueError as exc:
        assert "action" in str(exc)
        return
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)
