"""PyBullet single support against the reference solver (the two engines agree)."""

import numpy as np
import pytest

from exo_envs.model.coordinates import joint_variables
from exo_envs.sim import BipedWorld
from tests.conftest import nominal_gait


@pytest.fixture(scope="module")
def passive_run():
    g = nominal_gait("passive", 0.5, 0.45)
    world = BipedWorld(g.model, 0.45, 0.45, time_step=5e-4)
    world.set_state(g.motion.x[0], g.motion.initial_velocity, stance_leg=1)
    run = world.simulate(record_every=1, detect_touchdown=False)
    world.close()
    return g, run


def test_passive_single_support_reaches_the_bvp_end_state(passive_run):
    """At 0.5 ms PyBullet reaches x(T) within 0.5 deg in every joint (0.36 deg measured;
    1 ms gives 0.72 deg)."""
    g, run = passive_run
    err = np.rad2deg(np.abs(joint_variables(run.x)[:5] - joint_variables(g.motion.x[-1])[:5]))
    assert err.max() < 0.5, err


def test_reaction_and_brake_match_the_solver(passive_run):
    g, run = passive_run
    tr = run.trace
    i = np.clip(np.searchsorted(g.motion.t, tr["t"] - 5e-4), 0, len(g.motion.t) - 1)
    late = tr["t"] > 0.01  # after the constraint solver's first-steps transient
    scale_r = np.abs(g.motion.reaction).max()
    r_err = np.abs(tr["reaction"][late] - g.motion.reaction[i][late]).max() / scale_r
    assert r_err < 0.02, r_err  # 1.0 % measured
    b_err = np.abs(tr["brake_torque"][late] - g.motion.brake_torque[i][late])
    rms = np.sqrt(np.mean(b_err**2)) / np.abs(g.motion.brake_torque).max()
    assert rms < 0.02, rms  # the max is 11 %: constraint-solver spikes near the end (docs/engines.md)
    assert run.W_ss == pytest.approx(g.W_ss, rel=0.02)


def test_same_state_same_trajectory():
    g = nominal_gait("passive", 0.5, 0.45)
    runs = []
    for _ in range(2):
        world = BipedWorld(g.model, 0.45, 0.9)
        world.set_state(g.motion.x[0], g.motion.initial_velocity, stance_leg=2)
        runs.append(world.simulate())
        world.close()
    np.testing.assert_array_equal(runs[0].x, runs[1].x)
    assert runs[0].event == "touchdown" and runs[0].duration == pytest.approx(0.45, abs=0.01)


def test_touchdown_is_the_instant_of_full_swing_knee_extension():
    """The event state is interpolated to theta4 = 0 within the last physics step, so the
    nominal step ends at x(T)'s full extension without a spurious hyperextension."""
    g = nominal_gait("passive", 0.5, 0.45)
    world = BipedWorld(g.model, 0.45, 0.9, time_step=5e-4)
    world.set_state(g.motion.x[0], g.motion.initial_velocity, stance_leg=1)
    run = world.simulate()
    world.close()
    assert run.event == "touchdown"
    assert abs(joint_variables(run.x)[3]) < 1e-9
    assert run.knee_hyperextension < 1e-9
    assert run.duration == pytest.approx(0.45, abs=2e-3)


def test_either_leg_as_stance_gives_the_same_step():
    """Symmetry: the same paper-coordinate state with physical leg 1 or leg 2 on the ground
    ends the step alike (1.7e-4 rad apart at 0.5 ms: PyBullet's constraint solver)."""
    g = nominal_gait("passive", 0.5, 0.45)
    runs = []
    for leg in (1, 2):
        world = BipedWorld(g.model, 0.45, 0.9, time_step=5e-4)
        world.set_state(g.motion.x[0], g.motion.initial_velocity, stance_leg=leg)
        runs.append(world.simulate())
        world.close()
    assert np.abs(runs[0].x[:5] - runs[1].x[:5]).max() < 1e-3
    assert runs[0].duration == pytest.approx(runs[1].duration, abs=1e-4)
    assert runs[0].W_ss == pytest.approx(runs[1].W_ss, rel=1e-3)


@pytest.mark.parametrize("leg", [1, 2])
def test_state_reads_back_what_set_state_placed(leg):
    g = nominal_gait("passive", 0.5, 0.45)
    world = BipedWorld(g.model, 0.45, 0.9)
    world.set_state(g.motion.x[0], g.motion.initial_velocity, stance_leg=leg)
    x, xdot = world.state()
    world.close()
    np.testing.assert_allclose(x[:6], g.motion.x[0][:6], atol=1e-12)  # y_hip: the sole is put on y = 0
    np.testing.assert_allclose(xdot, g.motion.initial_velocity, atol=1e-12)
