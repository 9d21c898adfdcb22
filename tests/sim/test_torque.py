"""The torque-level dynamics of BrakeWalk-v0: the compiled kernel against its plain twin, and
both against physics (energy, the work of the torques, momentum across the impact)."""

from __future__ import annotations

import numpy as np
import pytest

from exo_envs.gait import periodic_gait
from exo_envs.gait.compiled import parameters
from exo_envs.model.chain import PlanarChain
from exo_envs.model.parameters import build_model
from exo_envs.sim.torque import TorqueDynamics
from exo_envs.sim.torque_compiled import AUX_SIZE, STATE_SIZE, WORKSPACE, rk4_into, solve_into, velocity_jump_into

MODEL = build_model("passive", payload_mass=40.0)
DYN = TorqueDynamics(PlanarChain.from_model(MODEL))
P = parameters(MODEL, 0.5)
GAIT = periodic_gait(MODEL, 0.5, 0.5)
BRAKES = [(0, 0), (1, 0), (0, 1), (1, 1)]


def random_state(rng):
    i = rng.integers(len(GAIT.t))
    return np.r_[GAIT.x[i, :5], GAIT.xdot[i, :5]] + rng.normal(0, [0.05] * 5 + [0.5] * 5)


def energy(s):
    x, xd = DYN.full_state(s)
    return float(DYN.chain.kinetic_energy(x, xd) + DYN.chain.potential_energy(x))


@pytest.mark.parametrize("held", BRAKES)
def test_compiled_dynamics_equal_the_plain_twin(held):
    rng = np.random.default_rng(sum(held) + 2 * held[0])
    ws, xdd, aux = np.zeros(WORKSPACE), np.zeros(7), np.zeros(AUX_SIZE)
    for _ in range(10):
        s, gamma = random_state(rng), rng.normal(0, 50, 5)
        xdd_ref, r1, lam, ankle = DYN.solve(s, gamma, held)
        assert solve_into(s, gamma, held[0], held[1], P, ws, xdd, aux)
        np.testing.assert_allclose(xdd, xdd_ref, rtol=1e-10, atol=1e-9)
        np.testing.assert_allclose(aux, np.r_[r1, lam, ankle], rtol=1e-10, atol=1e-8)
        # the sole transmits the ankle torque with its centre of pressure under it (eq. 17)
        if r1[1] > 0:
            cop = (ankle - MODEL.foot.ankle_height * r1[0]) / r1[1]
            assert -MODEL.foot.heel - 1e-12 <= cop <= MODEL.foot.toe + 1e-12
            assert (
                ankle == pytest.approx(gamma[4])
                or cop == pytest.approx(-MODEL.foot.heel)
                or cop == pytest.approx(MODEL.foot.toe)
            )
        # a held knee does not accelerate, and the stance ankle stays at rest (eqs. 12, 14)
        theta = [xdd_ref[1] - xdd_ref[0], xdd_ref[2] - xdd_ref[3]]
        for k in range(2):
            if held[k]:
                assert abs(theta[k]) < 1e-9


@pytest.mark.parametrize("foot", [1, 2])
@pytest.mark.parametrize("held", BRAKES)
def test_compiled_velocity_jump_equals_the_plain_twin(foot, held):
    rng = np.random.default_rng(foot + 3 * sum(held))
    ws, xd, imp = np.zeros(WORKSPACE), np.zeros(7), np.zeros(4)
    s = random_state(rng)
    x, xdot = DYN.full_state(s)
    ref, ref_imp = DYN.velocity_jump(x, xdot, foot, held)
    assert velocity_jump_into(s, foot, held[0], held[1], P, ws, xd, imp)
    np.testing.assert_allclose(xd, ref, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(imp, ref_imp, rtol=1e-10, atol=1e-8)


def test_impact_conserves_angular_momentum_about_the_landing_foot_and_loses_energy():
    """Eqs. (25)-(26): the only external impulse acts at the new stance ankle, and the knees'
    brake impulses are internal, so the momentum about that ankle is kept; the impact is
    inelastic, so kinetic energy is lost."""
    x, xd = GAIT.x[-1], GAIT.final_velocity
    after, _ = DYN.velocity_jump(x, xd, 2, (1, 1))
    ankle = DYN.chain.ankle_positions(x)[1]
    chain = DYN.chain

    def momentum(v):
        # the angular momentum about a fixed point = sum over links (m r x v + I w): from the
        # kinetic energy's gradient, p = A v, and the virtual rotation of the whole body about the point
        rotation = np.r_[np.ones(5), -(x[6] - ankle[1]), x[5] - ankle[0]]
        return rotation @ chain.mass_matrix(x) @ v

    assert momentum(after) == pytest.approx(momentum(xd), rel=1e-10)
    assert chain.kinetic_energy(x, after) < chain.kinetic_energy(x, xd)
    assert np.abs(chain.ankle_jacobians(x)[1] @ after).max() < 1e-10


@pytest.mark.parametrize("held", [(0, 0), (1, 0)])
def test_free_motion_conserves_energy_and_torques_do_their_work(held):
    """Zero torques: the energy is conserved (a held brake does no work); with torques, the
    energy gained is their work, sum Gamma_i dtheta_i/dt integrated (eq. 5)."""
    ws, k, tmp = np.zeros(WORKSPACE), np.zeros((4, STATE_SIZE)), np.zeros(STATE_SIZE)
    xdd, aux, out = np.zeros(7), np.zeros(AUX_SIZE), np.zeros(STATE_SIZE)
    s = np.r_[GAIT.x[0, :5], GAIT.xdot[0, :5], 0.0]
    theta = lambda dq: np.array([dq[1] - dq[0], dq[4] - dq[1], dq[4] - dq[2], dq[2] - dq[3], dq[0]])  # noqa: E731
    for gamma in (np.zeros(5), np.array([0.0, 20.0, -10.0, 5.0, 30.0])):
        state, work, dt = s.copy(), 0.0, 1e-3
        for _ in range(100):
            applied = [DYN.solve(state[:10], gamma, held)[3]]  # the ankle torque the sole transmits
            assert rk4_into(state, dt, gamma, np.zeros(2), held[0], held[1], P, ws, k, tmp, xdd, aux, out)
            applied.append(DYN.solve(out[:10], gamma, held)[3])
            torques = [np.r_[gamma[:4], a] for a in applied]
            work += 0.5 * dt * (torques[0] @ theta(state[5:10]) + torques[1] @ theta(out[5:10]))
            state = out.copy()
        gained = energy(state[:10]) - energy(s[:10])
        assert gained == pytest.approx(work, abs=1e-3 * (1 + abs(work)))
        assert state[10] >= abs(work) - 1e-6  # the human's energy |Gamma dtheta| bounds the net work
