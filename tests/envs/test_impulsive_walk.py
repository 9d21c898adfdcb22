"""ImpulsiveWalk-v0 on both engines: the Gymnasium contract, bad input, the double support
physics, the expert against the solver, admissibility."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from baselines.expert import FOOT_PLACEMENT, BallisticExpert
from exo_envs import IMPULSIVE_WALK as ID
from exo_envs.model.coordinates import relabel_legs
from exo_envs.model.geometry import joint_positions, stance_state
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


@pytest.mark.parametrize("device", ["none", "passive"])
def test_expert_first_step_reproduces_the_solver(device):
    """The expert's impulses at the nominal pre-impact state are the solver's optimum: the
    env's forward double support (eqs. 21-29) gives the solver's W_ds and xdot^a, and the
    exact engine's step costs the solver's W."""
    gait = nominal_gait(device, 0.5, 0.5)
    e = gym.make(ID, device=device, step_length=0.5, step_period=0.5)
    obs, _ = e.reset(seed=0)
    expert = BallisticExpert(e)
    action, _ = expert.predict(obs, deterministic=True)
    step, (x, xdot) = e.unwrapped.gait_step, e.unwrapped.pre_impact_state
    ds = step.double_support(x, xdot, step.impulses_from_action(action))
    assert step.energy(xdot, ds)[0] == pytest.approx(gait.W_ds, rel=1e-6)
    np.testing.assert_allclose(relabel_legs(ds.xdot_a), gait.motion.initial_velocity, atol=1e-5)
    obs, r, term, trunc, info = e.step(action)
    assert info["event"] == "touchdown" and info["admissible"]
    assert info["W"] == pytest.approx(gait.W, rel=1e-4)
    assert info["step_duration"] == pytest.approx(0.5, abs=1e-9)
    np.testing.assert_allclose(e.unwrapped.x, gait.motion.x[-1] + [0, 0, 0, 0, 0, 0.5, 0], atol=1e-8)
    e.close()


def test_the_expert_in_the_velocity_action_mode_takes_the_same_steps():
    """In velocity mode the expert's action (its replanned start rates as offsets, its optimal
    impulses as the target) gives the step of the impulses mode, under reset noise."""
    runs = []
    for kwargs in ({}, dict(action_mode="velocity", velocity_scale=0.05, obs_mode="relative")):
        e = gym.make(ID, device="passive", reset_noise_scale=0.01, max_steps=3, **kwargs)
        obs, _ = e.reset(seed=0)
        expert = BallisticExpert(e)
        W = []
        for _ in range(3):
            obs, r, term, trunc, info = e.step(expert.predict(obs)[0])
            assert not term and info["admissible"]
            W.append(info["W"])
        runs.append((W, e.unwrapped.x.copy()))
        e.close()
    np.testing.assert_allclose(runs[1][0], runs[0][0], rtol=1e-8)
    np.testing.assert_allclose(runs[1][1], runs[0][1], atol=1e-9)


def test_foot_placement_takes_a_shorter_step_where_the_nominal_one_is_out_of_range():
    """From a pushed start (reset noise 0.03, seed 5) the step back to the nominal x(T) needs
    impulses beyond the action range: the plain expert's clipped action lands 0.31 m ahead
    and the biped falls in the next step. With foot placement the expert aims at the first
    step length in FOOT_PLACEMENT within range, lands there on time and walks on admissibly."""
    walks = {}
    for name, lengths in (("plain", (1.0,)), ("placement", FOOT_PLACEMENT)):
        e = gym.make(ID, device="passive", reset_noise_scale=0.03, max_steps=4)
        obs, _ = e.reset(seed=5)
        expert = BallisticExpert(e, step_lengths=lengths)
        walks[name] = []
        for _ in range(4):
            action, _ = expert.predict(obs)
            obs, r, term, trunc, info = e.step(action)
            walks[name].append((np.abs(action).max(), expert.last_step_length, info))
            if term:
                break
        e.close()
    (saturated, aim, first), (_, _, second) = walks["plain"]
    assert saturated == 1.0 and aim == 0.5 and first["step_length"] < 0.35 and second["event"] == "fall"
    assert len(walks["placement"]) == 4
    (peak, aim, first) = walks["placement"][0]
    assert peak < 1.0 and aim == pytest.approx(0.5 * FOOT_PLACEMENT[1])
    assert first["step_length"] == pytest.approx(aim, abs=1e-3) and first["step_duration"] == pytest.approx(
        0.5, abs=1e-3
    )
    assert all(info["admissible"] and info["event"] == "touchdown" for _, _, info in walks["placement"])


def test_foot_placement_rejects_nonsensical_step_lengths():
    e = gym.make(ID, device="passive")
    for bad in ((), (0.0,), (1.0, 2.0)):
        with pytest.raises(ValueError, match="step_lengths"):
            BallisticExpert(e, step_lengths=bad)
    e.close()


@pytest.mark.parametrize("device", ["none", "passive"])
def test_expert_walks_at_the_solvers_cost(device):
    """On the exact engine the expert walks every step at the solver's W (0.1 %), each
    step admissible by the paper's checks; the biped alone too, despite its unstable knee."""
    gait = nominal_gait(device, 0.5, 0.5)
    e = gym.make(ID, device=device, max_steps=6)
    obs, _ = e.reset(seed=0)
    expert = BallisticExpert(e)
    for _ in range(6):
        obs, r, term, trunc, info = e.step(expert.predict(obs)[0])
        assert not term, info["reason"] or info["event"]
        assert info["W"] == pytest.approx(gait.W, rel=1e-3) and info["admissible"]
        assert info["reward_penalty"] == pytest.approx(0.0, abs=1e-6)
        assert info["reward_target"] == pytest.approx(0.0, abs=1e-3)  # lands at x(T), on the ground
    assert trunc
    e.close()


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


@pytest.mark.parametrize("device", ["none", "passive"])
def test_expert_walks_under_reset_noise(device):
    e = gym.make(ID, device=device, reset_noise_scale=0.01, max_steps=8)
    obs, _ = e.reset(seed=0)
    expert = BallisticExpert(e)
    for k in range(8):
        obs, r, term, trunc, info = e.step(expert.predict(obs)[0])
        assert not term, info["reason"] or info["event"]
        assert np.isfinite(r) and info["event"] == "touchdown"
    assert trunc
    e.close()


@pytest.mark.parametrize("device,L,T", [("passive", 0.45, 0.45), ("passive", 0.55, 0.55), ("none", 0.4, 0.5)])
def test_expert_walks_off_nominal_gaits(device, L, T):
    """Other (L, T) of the sweeps: the expert's steps cost the solver's W there too."""
    from baselines.ballistic.solver import solve_gait

    W = solve_gait(L, T, device).W
    e = gym.make(ID, device=device, step_length=L, step_period=T, max_steps=3)
    obs, _ = e.reset(seed=0)
    expert = BallisticExpert(e)
    for _ in range(3):
        obs, r, term, trunc, info = e.step(expert.predict(obs)[0])
        assert not term and info["W"] == pytest.approx(W, rel=1e-3)
        assert info["step_length"] == pytest.approx(L, abs=1e-6) and info["step_duration"] == pytest.approx(T, abs=1e-6)
    e.close()


@pytest.mark.parametrize("device", ["none", "passive"])
def test_expert_under_relaxed_ankle_readings(device):
    """With ``ankle_impulses="sole"`` the ankle impulses are actions; the expert's steps cost
    the solver's "sole" optimum, their centres of pressure under the soles."""
    from baselines.ballistic.solver import with_double_support

    sole = with_double_support(nominal_gait(device), ankle_impulses="sole")
    e = gym.make(ID, device=device, ankle_impulses="sole", max_steps=2)
    assert (
        e.action_space.shape == ((10,) if device == "none" else (8,))
        and e.unwrapped.action_labels[-1] == "I6+ (ankle 2)"
    )
    obs, _ = e.reset(seed=0)
    expert = BallisticExpert(e)
    for _ in range(2):
        obs, r, term, trunc, info = e.step(expert.predict(obs)[0])
        assert not term and info["admissible"]
        assert info["W"] == pytest.approx(sole.W, rel=1e-3)
        assert "COP of I_r1^- <= L_f" in info["checks"]
    e.close()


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
