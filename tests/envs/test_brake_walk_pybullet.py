"""BrakeWalk-v0 on PyBullet (``engine="pybullet"``) against the exact engine: the same motion
under the same torques and brakes, converging with the physics step; PyBullet's brakes holding
up to their torque, slipping beyond and never adding energy; the expert's walk and its energy;
the API checks."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import exo_envs  # noqa: F401
from exo_envs import BRAKE_WALK

from .test_brake_walk import expert_walk

pytest.importorskip("pybullet")


def motion(engine, brakes, substeps, actions):
    """The states s and the cumulative human energy of a walk under ``actions``."""
    env = gym.make(BRAKE_WALK, engine=engine, brakes=brakes, substeps=substeps, reset_phase_max=0.5)
    env.reset(seed=3)
    states, energy = [], []
    for a in actions:
        _, _, term, _, info = env.step(a[: env.action_space.shape[0]])
        states.append(env.unwrapped.state[0])
        energy.append(info["energy"])
        assert not term
    env.close()
    return np.array(states), np.cumsum(energy)


@pytest.mark.parametrize("brakes", ["rule", "learned", "none"])
def test_pybullet_follows_the_exact_engine_and_converges_with_the_physics_step(brakes):
    """0.2 s under random torques (and random brake commands): PyBullet's semi-implicit Euler
    against the exact engine's RK4, at 1 ms and at 0.25 ms physics steps."""
    actions = np.random.default_rng(0).uniform(-0.2, 0.2, (40, 7))
    error, energy_gap = {}, {}
    for substeps in (5, 20):
        exact, e_exact = motion("exact", brakes, substeps, actions)
        bullet, e_bullet = motion("pybullet", brakes, substeps, actions)
        error[substeps] = np.abs(exact[:, :5] - bullet[:, :5]).max()
        energy_gap[substeps] = abs(e_bullet[-1] / e_exact[-1] - 1)
    assert error[20] < 2e-3 and energy_gap[20] < 0.01  # rad; the human's energy
    assert error[20] < 0.6 * error[5]  # first order in the physics step
    assert energy_gap[20] < 0.6 * energy_gap[5] + 1e-3


def test_pybullet_brakes_hold_up_to_their_torque_then_slip_and_never_add_energy():
    env = gym.make(BRAKE_WALK, engine="pybullet", brake_torque=30.0)
    u = env.unwrapped
    for knee_torque, mode in ((15.0, 1), (-15.0, 1), (100.0, 2)):
        env.reset(seed=0)
        gamma = np.zeros(5)
        gamma[0] = knee_torque / u.config.torque_limits[0]
        _, _, _, _, info = env.step(gamma)
        assert u.brake_modes[0] == mode
        if mode == 2:
            assert abs(info["brake_torque"][0]) == pytest.approx(30.0, rel=1e-3)
            assert info["penalties"]["brake_slip"] > 0
        else:
            assert abs(u.state[0][6] - u.state[0][5]) < 1e-2  # the stance knee at rest
    weak = gym.make(BRAKE_WALK, engine="pybullet", brakes="learned", brake_torque=5.0)
    weak.reset(seed=0)
    u = weak.unwrapped
    energy = []
    for _ in range(60):
        x, xd = u.dynamics.full_state(u.state[0])
        energy.append(float(u.dynamics.chain.kinetic_energy(x, xd) + u.dynamics.chain.potential_energy(x)))
        _, _, term, _, _ = weak.step(np.r_[np.zeros(5), 1.0, 1.0])
        if term:
            break
    assert np.all(np.diff(energy) <= 0.05)  # J: semi-implicit Euler's round-off at 1 ms
    assert energy[-1] < energy[0] - 1.0


def test_the_expert_walks_on_pybullet_at_the_exact_engines_energy():
    exact, bullet = (expert_walk(engine=engine, reset_noise_scale=0.01) for engine in ("exact", "pybullet"))
    assert len(bullet) == len(exact) >= 4
    assert np.allclose(bullet[:, 1], 0.5, atol=0.01)
    assert bullet[1:, 0].mean() == pytest.approx(exact[1:, 0].mean(), rel=0.05)


def test_pybullet_env_passes_the_checks_and_the_same_seed_gives_the_same_walk():
    check_env(gym.make(BRAKE_WALK, engine="pybullet", brakes="learned").unwrapped, skip_render_check=True)
    actions = np.random.default_rng(1).uniform(-0.3, 0.3, (30, 5))
    walks = []
    for _ in range(2):
        env = gym.make(BRAKE_WALK, engine="pybullet", reset_noise_scale=0.02)
        obs, _ = env.reset(seed=4)
        walk = [obs]
        for a in actions:
            obs, r, term, _, _ = env.step(a)
            walk.append(np.r_[obs, r])
            if term:
                break
        walks.append(np.concatenate(walk))
        env.close()
    assert np.array_equal(*walks)
    with pytest.raises(ValueError, match="exact"):
        gym.make_vec(BRAKE_WALK, num_envs=2, vectorization_mode="vector_entry_point", engine="pybullet")
