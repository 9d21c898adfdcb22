"""Soliman et al.'s balanced walk: the plan's inverse dynamics against PyBullet, the state read back
in Pinocchio's terms, the step timing's signs, and the walk under noise that topples the open
loop."""

import numpy as np
import pytest

from exo_envs.gait.prioritised_ik import PrioritisedIK
from exo_envs.gait.zmp_plan import START, TABLE_I_HIP_WIDTH
from exo_envs.sim.exo3d_world import Exo3DWorld
from exo_envs.task.zmp_walk import CONTROLLERS, Perturbation, ZMPWalker, controller_plan

RATE = 1000.0


def _plan(walk: float, controller: str = "computed_torque"):
    plan = controller_plan(controller, TABLE_I_HIP_WIDTH, 0.042, START + walk + 3.0)
    return plan, PrioritisedIK(plan.params)


def test_the_plans_inverse_dynamics_carries_the_torque_servo():
    """Pinocchio's inverse dynamics of the plan against PyBullet's forward dynamics: along 3 s of
    walking through the torque servo, the PD's correction is under 10 % of the feedforward
    (rms) on the loaded knees and ankles and under 30 % on the hips (measured: 2-4 % and 7-27 %)."""
    plan, ik = _plan(3.0)
    world = Exo3DWorld(ik.params, ik.model, RATE, servo="torque")
    walker = ZMPWalker(plan, RATE, step_timing_gain=0.0)
    k0 = int(round(START / ik.T))
    world.reset(plan.q[k0], plan.v[k0])
    walker.reset(plan.t[k0])
    ff, pd = [], []
    try:
        for _ in range(3000):
            q_ref, v_ref, tau = walker.references()
            pd.append(world._pd(q_ref, v_ref, None))
            ff.append(tau)
            world.step(q_ref, v_ref, None, tau)
            walker.advance()
        assert not world.measure()["fell"]
    finally:
        world.close()
    share = np.sqrt(np.mean(np.square(pd), axis=0)) / np.sqrt(np.mean(np.square(ff), axis=0))
    loaded = [i for i, n in enumerate(world.joint_names) if "knee" in n or "ankle" in n]
    assert share[loaded].max() < 0.1, share
    assert share.max() < 0.3, share


def test_world_velocity_is_resets_conversion_inverted():
    """The state read back from PyBullet in Pinocchio's terms (base rates in the base frame)."""
    plan, ik = _plan(0.5)
    world = Exo3DWorld(ik.params, ik.model, RATE)
    try:
        world.reset(plan.q[100], plan.v[100])
        q, dq = world.configuration()
        np.testing.assert_allclose(q, plan.q[100], atol=1e-12)
        np.testing.assert_allclose(world.velocity(q, dq), plan.v[100], atol=1e-12)
    finally:
        world.close()


@pytest.mark.parametrize(
    "stance_time,shift,dead_band,rate",
    [
        (0.5, -0.01, 0.0, 1.3),
        (0.5, 0.01, 0.0, 0.7),
        (1.7, 0.01, 0.0, 1.3),
        (0.5, -0.015, 0.01, 1.15),
        (0.5, 0.008, 0.01, 1.0),
    ],
)
def test_step_timing_lands_sooner_when_the_body_falls_towards_the_swing_side(stance_time, shift, dead_band, rate):
    """A capture point ``shift`` m sideways off the plan's: on the left foot (t = 0.5 s) 10 mm
    towards the next foot (-y) speeds the clock up by gain x error, 10 mm outwards slows it
    down; on the right foot (t = 1.7 s) +y is towards the next foot. The dead band is taken off
    the error: 15 mm less 10 mm acts as 5 mm, 8 mm not at all."""
    plan, _ = _plan(2.0)
    walker = ZMPWalker(plan, RATE, step_timing_gain=30.0, step_timing_dead_band=dead_band)
    walker.reset(stance_time)
    g = plan.gait
    k, single, _ = g.phase(stance_time)
    ref, stance = g.com(stance_time)[1], g.stance_side(stance_time)
    assert single and stance == ("left" if stance_time < 1.0 else "right")
    m = {
        "com": np.r_[0.0, ref[0] + shift, 0.9],
        "com_velocity": np.r_[0.0, ref[1], 0.0],
        "soles": {stance: np.r_[0.0, g.foothold(k)[1], 0.0]},
    }
    assert walker.dcm_error(m) == pytest.approx(shift, abs=1e-12)
    walker.update(m)
    assert walker.rate == pytest.approx(rate)


def test_the_balanced_walk_survives_the_noise_that_topples_the_open_loop():
    """5 mrad of white noise on every joint target (fresh every 10 ms): the open loop falls (at
    2.7 s here; 2.4-8.6 s over 5 seeds), the balanced walk walks 10 s with the ZMP inside the
    polygon (docs/results.md, Soliman et al.). The walks are chaotic: a fall's time moves with the
    last bits, so only the outcome is tested."""
    from baselines.zmp.walk import simulate

    noise = Perturbation(target_noise=0.005, seed=0)
    plan, ik = _plan(10.0, "open_loop")
    assert simulate(plan, ik, perturbation=noise, until=10.0, controller="open_loop").fell
    plan, ik = _plan(10.0, "balanced")
    walk = simulate(plan, ik, perturbation=noise, until=10.0, controller="balanced")
    assert not walk.fell and walk.t[-1] == pytest.approx(START + 10.0)
    assert walk.min_margin() > -1e-3 and walk.energy_per_metre() < 1000.0


def test_controllers_are_the_envs_kwargs():
    """Each controller is a pair of ExoWalk3D-v0 kwargs, the balanced one its default."""
    from exo_envs.envs.exo_walk_3d_config import ExoWalk3DConfig

    default = ExoWalk3DConfig()
    assert {k: getattr(default, k) for k in CONTROLLERS["balanced"]} == CONTROLLERS["balanced"]
    for spec in CONTROLLERS.values():
        ExoWalk3DConfig(**spec)


def test_a_walk_refuses_another_controllers_plan():
    """The balanced walk on the generator's uncorrected plan is a different controller: an error
    that names the plan builder, not a silently different walk."""
    from baselines.zmp.walk import simulate

    plan, ik = _plan(0.1, "computed_torque")
    with pytest.raises(ValueError, match="controller_plan"):
        simulate(plan, ik, until=0.1, controller="balanced")
