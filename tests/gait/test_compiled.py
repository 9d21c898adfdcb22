"""The compiled single-support dynamics and flow against their plain twins (exo_envs.gait),
and physics: energy."""

import numpy as np
import pytest

from exo_envs.gait import SingleSupport
from exo_envs.gait.compiled import flow, parameters, rate
from exo_envs.gait.integrate import MAX_STEP, integrate, n_steps
from exo_envs.model.chain import PlanarChain
from exo_envs.model.parameters import FootGeometry, build_model


def _start(gait):
    return np.concatenate([gait.motion.x[0, :5], gait.motion.initial_velocity[:5]])


def test_compiled_rate_equals_the_plain_one(gait):
    """Same accelerations, reaction, brake and ankle torques (eqs. 12-18) as SingleSupport."""
    plain = SingleSupport(PlanarChain.from_model(gait.model), gait.step_period)
    P = parameters(gait.model, gait.step_period)
    rng = np.random.default_rng(0)
    for i in range(0, len(gait.motion.t), 250):
        s = np.concatenate([gait.motion.x[i, :5], gait.motion.xdot[i, :5]]) + rng.normal(0, 0.05, 10)
        t = gait.motion.t[i]
        ds, aux = rate(t, np.append(s, 0.0), P)
        xdd, r1, brake, gamma5 = plain.solve(t, s)
        scale = max(1.0, np.abs(xdd).max())
        assert np.abs(ds[5:10] - xdd[:5]).max() < 1e-12 * scale
        np.testing.assert_allclose(aux, [r1[0], r1[1], brake, gamma5], rtol=1e-12, atol=1e-9)
        assert ds[10] == pytest.approx(abs(gamma5 * s[5]), rel=1e-12)


def test_compiled_flow_equals_the_plain_one(gait):
    """The same Dormand-Prince steps: braked knee to 1e-12; the biped alone's free stance knee
    amplifies round-off by about 1e4 over the step (docs/engines.md), so 1e-9 rad there."""
    plain = SingleSupport(PlanarChain.from_model(gait.model), gait.step_period)
    steps = n_steps(gait.step_period, MAX_STEP)
    s0 = _start(gait)
    fast = flow(np.append(s0, 0.0), parameters(gait.model, gait.step_period), gait.step_period / steps, steps)
    ref = integrate(plain.rate, s0, gait.step_period, steps)
    tol = 1e-12 if gait.model.has_exoskeleton else 1e-9
    assert np.abs(fast[:5] - ref[:5]).max() < tol
    assert np.abs(fast[5:10] - ref[5:10]).max() < 1e3 * tol


@pytest.mark.parametrize("device", ["none", "passive"])
def test_energy_is_conserved_without_ankle_torque(device):
    """With l_x = l_y = 0 the ankle torque (17) vanishes and the brake does no work."""
    model = build_model(device, foot=FootGeometry(heel=0.0, toe=0.0, ankle_height=0.0))
    ss = SingleSupport(PlanarChain.from_model(model), 0.5)
    s0 = np.array([0.2, 0.2, -0.2, -0.3, -0.05, -1.0, -1.0, 2.0, -1.0, 0.3])
    if device == "none":
        s0[6] = -0.5
    P = parameters(model, 0.5)
    energies = []
    for steps in (0, 50, 100):
        s = flow(np.append(s0, 0.0), P, 0.005, steps)
        x, v = ss.full_state(s[:10])
        energies.append(ss.chain.kinetic_energy(x, v) + ss.chain.potential_energy(x))
    assert np.ptp(energies) < 1e-8 * abs(energies[0])
