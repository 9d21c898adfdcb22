"""ImpulsiveWalk-v0's expert (the solver replanning from the measured state) against the
solver: the first step, the walk at the solver's cost, off the nominal gait, under reset noise,
relaxed ankle readings, the velocity action mode, foot placement."""

import gymnasium as gym
import numpy as np
import pytest

from baselines.expert import FOOT_PLACEMENT, BallisticExpert
from exo_envs import IMPULSIVE_WALK as ID
from exo_envs.model.coordinates import relabel_legs
from tests.conftest import nominal_gait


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
