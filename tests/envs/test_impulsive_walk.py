"""ImpulsiveWalk-v0 on both engines: the Gymnasium contract, bad input, the double support
physics, admissibility (the expert: test_impulsive_walk_expert.py; domain randomisation:
test_impulsive_walk_randomisation.py)."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from baselines.expert import BallisticExpert
from exo_envs import IMPULSIVE_WALK as ID
from exo_envs.model.coordinates import relabel_legs
from exo_envs.model.geometry import stance_state
from exo_envs.model.impulses import KNEE_MARGIN_NAMES, MARGIN_NAMES
from tests.conftest import nominal_gait

MODEL_RANDOMISATION = dict(payload_spread=0.2, link_mass_spread=0.075, step_length_spread=0.075, model_grid=4)
KWARGS = [
    dict(device="none"),
    dict(device="passive"),
    dict(device="actuated", assisted_joints=("hip",)),
    dict(device="none", engine="pybullet"),
    dict(device="passive", engine="pybullet"),
    dict(device="passive", observe_model=True, **MODEL_RANDOMISATION),
]


@pytest.fixture(scope="module", params=KWARGS, ids=lambda k: "-".join(map(str, k.values())))
def env(request):
    e = gym.make(ID, max_steps=3, **request.param)
    yield e
    e.close()


def test_gymnasium_and_sb3_check_env(env):
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=False)


def test_spaces(env):
    n = 8 if env.unwrapped.config.device == "none" else 6
    assert env.action_space.shape == (n,)
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs) and np.all(np.isfinite(obs))


@pytest.mark.parametrize("engine", ["exact", "pybullet"])
def test_same_seed_same_trajectory(engine):
    trajs = []
    for _ in range(2):
        e = gym.make(ID, device="passive", reset_noise_scale=0.01, max_steps=2, engine=engine)
        obs, _ = e.reset(seed=3)
        out = [obs]
        for a in (np.full(6, 0.1, np.float32), np.full(6, -0.1, np.float32)):
            obs, r, term, trunc, info = e.step(a)
            out += [obs, np.array([r])]
            if term or trunc:
                break
        trajs.append(np.concatenate(out))
        e.close()
    np.testing.assert_array_equal(trajs[0], trajs[1])


def test_bad_actions(env):
    env.reset(seed=0)
    n = env.action_space.shape[0]
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.full(n, np.nan, np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(n + 1, np.float32))
    _, r, _, _, info = env.step(np.full(n, 3.0, np.float32))
    assert info["action_clipped"] and np.isfinite(r)


def test_violent_impulses_end_the_episode_cleanly(env):
    """Full-range impulses throw the biped: the episode ends (fall or blow-up, with its
    reason), never with a NaN."""
    env.reset(seed=0)
    n = env.action_space.shape[0]
    obs, r, term, trunc, info = env.step(np.tile([1.0, -1.0], n)[:n].astype(np.float32))
    assert term and info["event"] in ("fall", "blowup", "timeout") and np.isfinite(r)
    assert np.all(np.isfinite(obs)) and not info["admissible"]


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(device="robot"), "valid: none, passive, actuated"),
        (dict(device="actuated", assisted_joints=("elbow",)), "valid: knee, hip, ankle"),
        (dict(step_length=-1.0), r"step_length must be in \[0.3, 0.7\] m"),
        (dict(step_length=3.0), "step_length must be in"),
        (dict(not_a_kwarg=1), "not_a_kwarg.*valid: device, assisted_joints"),
        (dict(time_step="1e-4"), "time_step must be a finite number, got '1e-4'"),
        (dict(payload_mass=float("nan")), "payload_mass must be a finite number"),
        (dict(engine="mujoco"), "valid: exact, pybullet"),
        (dict(time_step=0.5), r"time_step must be in \[1e-5, step_period"),
        (dict(reset_noise_scale=-1), r"reset_noise_scale must be in \[0, 1\]"),
        (dict(max_steps=2.5), "whole number"),
        (dict(friction_coefficient=-0.1), "None or > 0"),
        (dict(max_step_time_factor=0.5), "max_step_time_factor"),
        (dict(step_length_spread=0.5), r"step_length x \(1 \+- it\) in \[0.3, 0.7\]"),
        (dict(payload_spread=0.6), r"payload_spread must be in \[0, 0.5\]"),
        (dict(model_grid=1), r"model_grid must be a whole number in \[2, 21\]"),
        (dict(engine="pybullet", payload_spread=0.1), "model randomisation .* needs engine='exact'"),
    ],
)
def test_bad_kwargs_fail_at_make(kwargs, match):
    with pytest.raises(TypeError if "not_a_kwarg" in kwargs else ValueError, match=match):
        gym.make(ID, **kwargs)


def test_config_is_frozen_and_documented():
    """One home for the arguments: the frozen config; the docstring's table lists every field."""
    import dataclasses

    from exo_envs.envs import impulsive_walk_v0

    env = gym.make(ID, step_period=0.52)
    config = env.unwrapped.config
    assert config.step_period == 0.52 and env.unwrapped.gait_step.step_period == 0.52
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.step_period = 0.6
    table = impulsive_walk_v0.__doc__
    for f in dataclasses.fields(config):
        assert f"\n    {f.name} " in table


def test_touchdown_off_the_ground_pays_by_its_height():
    """The swing sole's height at touchdown is zero at the paper's x(T); a stance leg
    1 deg more upright raises the hip, and the straight swing leg with it, by
    L_leg (cos q1' - cos q1)."""
    e = gym.make(ID, device="passive").unwrapped.gait_step
    q = e.nominal.x[:5].copy()
    assert e.touchdown_height(stance_state(e.model, q, np.zeros(5))[0]) == pytest.approx(0.0, abs=1e-12)
    raised = q.copy()
    raised[:2] += np.deg2rad(1.0)
    leg = e.model.shin.length + e.model.thigh.length
    assert e.touchdown_height(stance_state(e.model, raised, np.zeros(5))[0]) == pytest.approx(
        leg * (np.cos(raised[0]) - np.cos(q[0])), rel=1e-9
    )


def test_random_steps_are_mostly_inadmissible():
    """The flag tells policies apart: random impulses are rarely admissible."""
    e = gym.make(ID, device="passive", max_steps=20)
    rng = np.random.default_rng(0)
    flags = []
    for episode in range(4):
        e.reset(seed=episode)
        for _ in range(5):
            _, _, term, trunc, info = e.step(rng.uniform(-0.3, 0.3, 6))
            flags.append(info["admissible"])
            if term or trunc:
                break
    assert np.mean(flags) < 0.5
    e.close()


def test_render_rgb_array_list_gives_the_single_support_at_render_fps():
    e = gym.make(ID, device="passive", render_mode="rgb_array_list")
    e.reset(seed=0)
    assert e.render() == []  # nothing simulated yet
    from baselines.expert import nominal_action

    e.step(nominal_action(e))  # a full 0.5 s step
    frames = e.render()
    fps = e.metadata["render_fps"]
    assert fps >= 30 and len(frames) >= int(0.5 * fps) - 1 and frames[0].shape == (320, 320, 3)
    e.close()


def test_render_rgb_array():
    e = gym.make(ID, device="passive", render_mode="rgb_array")
    e.reset(seed=0)
    img = e.render()
    assert img.ndim == 3 and img.shape[2] == 3 and img.std() > 0
    e.close()


def test_actuated_device_splits_the_same_energy():
    """Same impulses, same physics: the actuated device's hip share plus the human's share
    equals the passive exoskeleton's human energy."""
    action = np.array([0.0, -0.4, 0.0, 0.0, 0.1, 0.6], np.float32)
    infos = {}
    for name, kwargs in (
        ("passive", dict(device="passive")),
        ("hip", dict(device="actuated", assisted_joints=("hip",))),
    ):
        e = gym.make(ID, **kwargs)
        e.reset(seed=0)
        infos[name] = e.step(action)[4]
        e.close()
    assert infos["hip"]["W_device"] > 0 and infos["passive"]["W_device"] == 0
    assert infos["hip"]["W_ds"] + infos["hip"]["W_device"] == pytest.approx(infos["passive"]["W_ds"], rel=1e-9)


def test_action_layout_round_trip():
    e = gym.make(ID, device="none", ankle_impulses="free").unwrapped.gait_step
    a = np.linspace(-0.9, 0.9, e.action_size)
    Im, Ip, ankle = e.impulses_from_action(a)
    full_m, full_p = np.r_[Im, ankle[0], 0.0], np.r_[Ip, 0.0, ankle[1]]
    np.testing.assert_allclose(e.action_from_impulses(full_m, full_p), a)
    assert len(e.action_labels) == 10


@pytest.mark.parametrize("device", ["none", "passive"])
def test_velocity_actions_round_trip(device):
    """action_mode='velocity': a zero start offset gives the periodic gait's xdot^a, and an
    impulse target equal to the solver's optimal impulses gives exactly those impulses (they
    lie in the solution set), so the step costs the solver's W."""
    gait = nominal_gait(device)
    e = gym.make(ID, device=device, action_mode="velocity", max_steps=2)
    e.reset(seed=0)
    u, (x, xdot) = e.unwrapped.gait_step, e.unwrapped.pre_impact_state
    rates = u.start_rate_basis.shape[1]
    target = np.r_[gait.impulses.impulses_minus[:4], gait.impulses.impulses_plus[:4]][u.action_joints]
    action = np.r_[np.zeros(rates), target / u.impulse_scale]
    impulses, _ = u.impulses(x, xdot, action)
    ds = u.double_support(x, xdot, impulses)
    np.testing.assert_allclose(relabel_legs(ds.xdot_a), gait.motion.initial_velocity, atol=1e-9)
    np.testing.assert_allclose(ds.impulses_minus[:4], gait.impulses.impulses_minus[:4], atol=1e-6)
    obs, r, term, trunc, info = e.step(action)
    assert info["W"] == pytest.approx(gait.W, rel=1e-5) and info["admissible"]  # W_ss: 1e-4 of 18 J
    e.close()


def test_relative_observations_vanish_on_the_gait():
    e = gym.make(ID, device="passive", obs_mode="relative", action_mode="velocity")
    obs, _ = e.reset(seed=0)
    assert obs.shape == (13,) and np.abs(obs).max() < 1e-9
    check_env(e.unwrapped, skip_render_check=True)
    e.close()


@pytest.mark.parametrize("action_mode", ["impulses", "velocity"])
@pytest.mark.parametrize("device", ["none", "passive"])
def test_projected_impulses_meet_the_double_support_checks(device, action_mode):
    """project_impulses=True: whatever impulses are asked, every check of (43) (and (44)
    alone) holds after the projection when it can, and the impulses moved no further than
    to the nearest point that meets them (the asked ones when they already do). These 8
    draws all have a feasible projection (SLSQP, which the QP solver replaced, missed one)."""
    names = MARGIN_NAMES + (KNEE_MARGIN_NAMES if device == "none" else ())
    e = gym.make(ID, device=device, action_mode=action_mode, project_impulses=True, max_steps=2)
    rng, feasible, moved = np.random.default_rng(0), 0, 0
    for seed in range(8):
        e.reset(seed=seed)
        obs, r, term, trunc, info = e.step(np.clip(0.1 * rng.standard_normal(e.action_space.shape), -1, 1))
        if info["projection_feasible"]:
            feasible += 1
            moved += info["projection_distance"] > 1e-6
            assert min(info["checks"][n] for n in names) >= -1e-9
    assert feasible == 8 and moved >= 1
    e.close()


def test_projection_leaves_the_experts_impulses():
    """The optimal impulses meet the checks (on their boundary): projected, they move by
    round-off and cost the solver's W."""
    gait = nominal_gait("passive")
    e = gym.make(ID, device="passive", project_impulses=True, max_steps=2)
    obs, _ = e.reset(seed=0)
    obs, r, term, trunc, info = e.step(BallisticExpert(e).predict(obs)[0])
    assert info["projection_feasible"] and info["projection_distance"] < 1e-6
    assert info["admissible"] and info["W"] == pytest.approx(gait.W, rel=1e-5)
    e.close()


@pytest.mark.parametrize("device", ["none", "passive"])
def test_double_support_work_starts_from_the_pre_impact_velocity(device):
    """W_ds's sub-phase-1 works (eqs. 34-38) run from the pre-impact velocity xdot^b to xdot^-.
    On the periodic gait the velocity at the next touchdown equals xdot^b, so a mix-up only
    shows off the gait: with reset noise the info's W_ds is the one of the step's own xdot^b."""
    e = gym.make(ID, device=device, reset_noise_scale=0.05, max_steps=3)
    e.reset(seed=1)
    step, (x, xdot) = e.unwrapped.gait_step, e.unwrapped.pre_impact_state
    a = np.full(e.action_space.shape, 0.1)
    W_ds, _ = step.energy(xdot, step.double_support(x, xdot, step.impulses_from_action(a)))
    info = e.step(a)[4]
    assert info["W_ds"] == pytest.approx(W_ds, rel=1e-12)
    e.close()
