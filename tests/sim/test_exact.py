"""The exact engine: its compiled dynamics against the plain twin (exo_envs.gait), its flow
against the BVP, its events, physics (energy), batching."""

import numpy as np
import pytest

from exo_envs.gait import SingleSupport
from exo_envs.gait.integrate import MAX_STEP, integrate, n_steps
from exo_envs.model.chain import PlanarChain
from exo_envs.model.parameters import FootGeometry, build_model
from exo_envs.sim import ExactEngine
from exo_envs.sim.exact import flow, kernel_parameters, rate
from tests.conftest import nominal_gait


def _start(gait):
    return np.concatenate([gait.motion.x[0, :5], gait.motion.initial_velocity[:5]])


def test_compiled_rate_equals_the_plain_one(gait):
    """Same accelerations, reaction, brake and ankle torques (eqs. 12-18) as SingleSupport."""
    plain = SingleSupport(PlanarChain.from_model(gait.model), gait.step_period)
    P = kernel_parameters(gait.model, gait.step_period, 1e-2)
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
    amplifies round-off by about 1e4 over the step (README), so 1e-9 rad there."""
    plain = SingleSupport(PlanarChain.from_model(gait.model), gait.step_period)
    steps = n_steps(gait.step_period, MAX_STEP)
    s0 = _start(gait)
    fast = flow(np.append(s0, 0.0), kernel_parameters(gait.model, gait.step_period, 1e-2), gait.step_period / steps,
                steps)
    ref = integrate(plain.rate, s0, gait.step_period, steps)
    tol = 1e-12 if gait.model.has_exoskeleton else 1e-9
    assert np.abs(fast[:5] - ref[:5]).max() < tol
    assert np.abs(fast[5:10] - ref[5:10]).max() < 1e3 * tol


def test_single_support_ends_at_the_bvp_end_state(gait):
    """From x(0), xdot^a the engine's touchdown is at T, at x(T) and xdot^b (1e-9), and its
    W_ss is the solver's (eq. 31; 1e-4: integrated as a state here, trapezoid there)."""
    engine = ExactEngine(gait.model, gait.step_period, 2 * gait.step_period)
    run = engine.single_support(gait.motion.x[0], gait.motion.initial_velocity)
    assert run.event == "touchdown"
    assert run.duration == pytest.approx(gait.step_period, abs=1e-9)
    assert np.abs(run.x - gait.motion.x[-1]).max() < 1e-9
    assert np.abs(run.xdot - gait.motion.final_velocity).max() < 1e-7
    assert run.W_ss == pytest.approx(gait.W_ss, rel=1e-4)
    assert run.step_length == pytest.approx(gait.step_length, abs=1e-9)
    assert run.min_vertical_reaction == pytest.approx(gait.motion.checks["reaction_upward"].value, rel=1e-3)
    # the sole's dip before touchdown, at 2.5 ms resolution against the solver's 0.25 ms
    assert run.scuff_depth == pytest.approx(-gait.motion.checks["swing_sole_above_ground"].value, abs=1e-4)
    t = run.trace["t"]
    assert np.all(np.diff(t) > 0) and t[-1] == run.duration


@pytest.mark.parametrize("device", ["none", "passive"])
def test_energy_is_conserved_without_ankle_torque(device):
    """With l_x = l_y = 0 the ankle torque (17) vanishes and the brake does no work."""
    model = build_model(device, foot=FootGeometry(heel=0.0, toe=0.0, ankle_height=0.0))
    ss = SingleSupport(PlanarChain.from_model(model), 0.5)
    s0 = np.array([0.2, 0.2, -0.2, -0.3, -0.05, -1.0, -1.0, 2.0, -1.0, 0.3])
    if device == "none":
        s0[6] = -0.5
    P = kernel_parameters(model, 0.5, 1e-2)
    energies = []
    for steps in (0, 50, 100):
        s = flow(np.append(s0, 0.0), P, 0.005, steps)
        x, v = ss.full_state(s[:10])
        energies.append(ss.chain.kinetic_energy(x, v) + ss.chain.potential_energy(x))
    assert np.ptp(energies) < 1e-8 * abs(energies[0])


def test_batch_equals_single_runs(gait):
    engine = ExactEngine(gait.model, gait.step_period, 2 * gait.step_period)
    rng = np.random.default_rng(1)
    X = np.tile(gait.motion.x[0], (5, 1))
    XD = np.tile(gait.motion.initial_velocity, (5, 1))
    XD[:, :5] *= 1 + 0.01 * rng.standard_normal((5, 5))
    batch = engine.single_support_batch(X, XD)
    for e in range(5):
        one = engine.single_support(X[e], XD[e])
        assert one.event == batch[e].event and one.duration == batch[e].duration
        np.testing.assert_array_equal(one.x, batch[e].x)
        assert one.W_ss == batch[e].W_ss


def test_a_fall_is_an_event():
    """A strong backward push of the trunk: the engine reports a fall, finite states."""
    g = nominal_gait("passive")
    engine = ExactEngine(g.model, 0.5, 1.0)
    xd = g.motion.initial_velocity.copy()
    xd[4] -= 20.0
    run = engine.single_support(g.motion.x[0], xd)
    assert run.event in ("fall", "blowup") and run.reason
    assert np.all(np.isfinite(run.x)) and np.all(np.isfinite(run.xdot))
