"""Single support (eqs. 11-18): energy, constraints, and the integrator."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from exo_envs.gait.integrate import integrate
from exo_envs.gait.single_support import SingleSupport
from exo_envs.model.chain import PlanarChain
from exo_envs.model.coordinates import D
from exo_envs.model.parameters import FootGeometry, build_model
from exo_envs.model.pinocchio_model import PinocchioBiped


def test_free_flight_conserves_energy():
    chain = PlanarChain.from_model(build_model("passive"))

    def rate(t, s):
        x, v = s[:7], s[7:]
        return np.concatenate([v, np.linalg.solve(chain.mass_matrix(x), -chain.bias(x, v))])

    s0 = np.concatenate([np.random.default_rng(0).uniform(-0.5, 0.5, 7), np.random.default_rng(1).normal(0, 2, 7)])
    sT = integrate(rate, s0, 1.0, 200)
    E = [chain.kinetic_energy(s[:7], s[7:]) + chain.potential_energy(s[:7]) for s in (s0, sT)]
    assert abs(E[1] - E[0]) < 1e-7 * abs(E[0])


@pytest.mark.parametrize("device", ["none", "passive"])
def test_single_support_without_ankle_torque_conserves_energy(device):
    """With l_x = l_y = 0 the ankle torque (17) vanishes, the brake does no work."""
    model = build_model(device, foot=FootGeometry(heel=0.0, toe=0.0, ankle_height=0.0))
    ss = SingleSupport(PlanarChain.from_model(model), 0.5)
    q0 = np.array([0.2, 0.2, -0.2, -0.3, -0.05])
    w0 = np.array([-1.0, -1.0, 2.0, -1.0, 0.3])
    s0 = np.concatenate([q0, w0])
    _, states = integrate(ss.rate, s0, 0.5, 100, record=True)
    x, v = ss.full_state(states)
    E = ss.chain.kinetic_energy(x, v) + ss.chain.potential_energy(x)
    assert np.abs(E - E[0]).max() < 1e-8 * abs(E[0])


def test_constraints_hold_along_the_step(gait):
    """(12) J_r1 xddot + Jdot_r1 xdot = 0 and (14) theta1 = 0, checked with Pinocchio."""
    pin_model = PinocchioBiped(gait.model)
    ss = SingleSupport(PlanarChain.from_model(gait.model), gait.step_period)
    m = gait.motion
    for i in range(0, len(m.t), 100):
        s = np.concatenate([m.x[i, :5], m.xdot[i, :5]])
        xdd, r1, brake, gamma5 = ss.solve(m.t[i], s)
        J1 = pin_model.ankle_jacobians(m.x[i])[0]
        drift = pin_model.ankle_drifts(m.x[i], m.xdot[i])[0]
        assert np.abs(J1 @ xdd + drift).max() < 1e-8
        assert np.abs(J1 @ m.xdot[i]).max() < 1e-12  # foot at rest
        if gait.model.has_exoskeleton:
            assert abs(D[:, 0] @ m.x[i]) < 1e-9 and abs(D[:, 0] @ xdd) < 1e-9
        else:
            assert brake == 0.0


def test_equation_18_with_pinocchio_terms(gait):
    """A xddot + h = D1 Gamma1 + D5 Gamma5 + J_r1^T r1 (eq. 11 with eq. 17) using
    Pinocchio's A and h on the closed-form solution."""
    pin_model = PinocchioBiped(gait.model)
    ss = SingleSupport(PlanarChain.from_model(gait.model), gait.step_period)
    m = gait.motion
    for i in (0, 500, 1000, 1500, 2000):
        s = np.concatenate([m.x[i, :5], m.xdot[i, :5]])
        xdd, r1, brake, gamma5 = ss.solve(m.t[i], s)
        lhs = pin_model.mass_matrix(m.x[i]) @ xdd + pin_model.bias(m.x[i], m.xdot[i])
        rhs = D[:, 0] * brake + D[:, 4] * gamma5 + pin_model.ankle_jacobians(m.x[i])[0].T @ r1
        np.testing.assert_allclose(lhs, rhs, atol=1e-8)


def test_fixed_step_integrator_against_adaptive():
    model = build_model("none")
    ss = SingleSupport(PlanarChain.from_model(model), 0.45)
    s0 = np.array([0.25, 0.25, -0.25, -0.25, -0.05, -0.45, -2.6, 3.1, -4.7, 0.66])
    ref = solve_ivp(ss.rate, (0, 0.45), s0, method="DOP853", rtol=1e-13, atol=1e-13).y[:, -1]
    assert np.abs(integrate(ss.rate, s0, 0.45, 45) - ref).max() < 1e-9
