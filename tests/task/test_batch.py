"""The compiled gait step (exo_envs.task.batch) against the reference path (BallisticStep and
ExactEngine in Python), for each device, action mode and ankle reading, with the domain
randomisation that acts inside a step."""

import gymnasium as gym
import numpy as np
import pytest

from baselines.expert import nominal_action
from exo_envs import IMPULSIVE_WALK as ID

CASES = {
    "alone": dict(device="none"),
    "passive": dict(device="passive"),
    "actuated-knees": dict(device="actuated", assisted_joints=("knee",)),
    "passive-velocity": dict(device="passive", action_mode="velocity", velocity_scale=0.05, obs_mode="relative"),
    "alone-velocity": dict(device="none", action_mode="velocity"),
    "sole": dict(device="passive", ankle_impulses="sole"),
    "free-velocity": dict(device="passive", ankle_impulses="free", action_mode="velocity"),
    "noise-drift-friction": dict(
        device="passive", step_noise_scale=0.01, step_bias_angle=0.01, step_bias_rate=0.1, friction_coefficient=0.6
    ),  # fmt: skip
}


def _reference_step(env, action):
    """One step by the reference path of the same env (the plain twin)."""
    ds, x_next, xdot_next, clipped = env.begin_step(action)
    return env.end_step(ds, env.engine.single_support(x_next, xdot_next, env.stance_leg), clipped)


@pytest.mark.parametrize("kwargs", CASES.values(), ids=CASES.keys())
def test_compiled_step_equals_the_reference_path(kwargs):
    """Three steps from the same state and generator: state, W, reward, event, checks,
    penalties, impulses and reactions agree to round-off (the biped alone's unstable step
    amplifies it)."""
    compiled, reference = gym.make(ID, **kwargs).unwrapped, gym.make(ID, **kwargs).unwrapped
    compiled.reset(seed=3)
    reference.reset(seed=3)
    rng = np.random.default_rng(0)
    base = nominal_action(compiled) if compiled.config.action_mode == "impulses" else 0 * compiled.action_space.low
    for _ in range(3):
        a = np.clip(base + rng.normal(0, 0.003, base.shape), -1, 1)
        _, r, term, _, info = compiled.step(a)
        _, r_ref, term_ref, _, ref = _reference_step(reference, a)
        assert (info["event"], term, info["admissible"]) == (ref["event"], term_ref, ref["admissible"])
        for key in ("W", "W_ss", "W_ds", "W_device", "step_duration", "step_length", "knee_hyperextension"):
            assert info[key] == pytest.approx(ref[key], rel=1e-8, abs=1e-8), key
        assert r == pytest.approx(r_ref, rel=1e-8, abs=1e-6)
        for group in ("checks", "penalties", "friction_required"):
            assert info[group].keys() == ref[group].keys()
            for key, value in ref[group].items():
                assert info[group][key] == pytest.approx(value, rel=1e-7, abs=1e-7), (group, key)
        for key in ("impulses_minus", "impulses_plus"):
            np.testing.assert_allclose(info[key], ref[key], rtol=0, atol=1e-9)
        np.testing.assert_allclose(compiled.x, reference.x, rtol=0, atol=1e-9)
        np.testing.assert_allclose(compiled.xdot, reference.xdot, rtol=0, atol=1e-8)
        for key, value in reference.last_trace.items():  # what rendering and logs read
            np.testing.assert_allclose(compiled.last_trace[key], value, rtol=1e-8, atol=1e-7, err_msg=key)
        if term:
            break
        reference.x, reference.xdot = compiled.pre_impact_state  # the next step from one state
