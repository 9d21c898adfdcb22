"""The boundary value problem (section 3.3)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from exo_envs.gait.bvp import BallisticBVP
from exo_envs.model.parameters import build_model


def test_bvp_reaches_the_final_configuration(gait):
    """Re-integrating x(0), xdot^a with an independent adaptive integrator reaches x(T)."""
    bvp = BallisticBVP(gait.model, gait.step_length, gait.step_period)
    s0 = np.concatenate([gait.motion.x[0, :5], gait.motion.initial_velocity[:5]])
    sol = solve_ivp(bvp.dynamics.rate, (0, gait.step_period), s0, method="DOP853", rtol=1e-12, atol=1e-12)
    assert gait.converged and gait.motion.residual < 1e-9
    assert np.abs(sol.y[:5, -1] - bvp.xT[:5]).max() < 1e-8
    if gait.model.has_exoskeleton:  # theta1_dot(0) = 0 (sec. 3.3)
        assert gait.motion.initial_velocity[0] == pytest.approx(gait.motion.initial_velocity[1], abs=1e-12)


def test_complex_step_jacobian_matches_finite_differences():
    bvp = BallisticBVP(build_model("passive"), 0.5, 0.45)
    u = np.array([-1.4, 3.0, -4.5, 0.6])
    F, J = bvp.residual(u)
    eps = 1e-6
    J_fd = np.stack(
        [
            (bvp.residual(u + eps * e, jacobian=False) - bvp.residual(u - eps * e, jacobian=False)) / (2 * eps)
            for e in np.eye(4)
        ],
        -1,
    )
    np.testing.assert_allclose(F, bvp.residual(u, jacobian=False), atol=1e-14)
    np.testing.assert_allclose(J, J_fd, rtol=1e-6, atol=1e-7)


def test_human_like_branch_checks(gait):
    """The a-posteriori checks of sec. 3.3: the kept branch has the swing knee bent well
    forward, upward reaction, small trunk oscillation; the sole dips by millimetres."""
    c = gait.motion.checks
    assert c["swing_knee_bends_forward"].ok and c["swing_knee_bends_forward"].value > 30
    assert c["reaction_upward"].ok
    assert c["trunk_one_small_oscillation"].ok
    assert -0.005 < c["swing_sole_above_ground"].value < 0.0  # DESIGN.md: dips by millimetres
    if gait.model.has_exoskeleton:
        assert c["stance_leg_nearly_straight"].ok and c["stance_leg_nearly_straight"].value == pytest.approx(
            0, abs=1e-9
        )


def test_warm_start_reproduces_cold_solution(gait):
    """Seeding logic, on the compiled flow (tested equal to the numpy reference below)."""
    bvp = BallisticBVP(gait.model, gait.step_length, gait.step_period + 0.02, shooting="compiled")
    cold, warm = bvp.solve(), bvp.solve(warm_start=gait.motion)
    assert warm.converged and cold.converged
    np.testing.assert_allclose(warm.initial_velocity, cold.initial_velocity, atol=1e-7)


@pytest.mark.parametrize("device", ["none", "passive"])
def test_compiled_shooting_equals_the_reference(device):
    """The compiled flow's complex-step residual and Jacobian equal the numpy reference's,
    and Newton finds the same initial rates from an off-nominal start (the expert's case)."""
    from tests.conftest import nominal_gait

    g = nominal_gait(device)
    start = g.motion.x[0, :5] + 1e-6 * np.array([1.0, 1.0, -0.5, 0.5, 0.2])
    bvps = [BallisticBVP(g.model, 0.5, 0.5, start=start, shooting=s) for s in ("complex_step", "compiled")]
    u0 = np.linalg.lstsq(bvps[0].S, g.motion.initial_velocity[:5], rcond=None)[0]
    (F0, J0), (F1, J1) = (b.residual(u0) for b in bvps)
    np.testing.assert_allclose(F1, F0, atol=1e-9)
    np.testing.assert_allclose(J1, J0, rtol=1e-7, atol=1e-7 * np.abs(J0).max())
    (u_ref, n_ref, _), (u_fast, n_fast, _) = (b.newton(u0) for b in bvps)
    assert n_ref < 1e-9 and n_fast < 1e-9
    np.testing.assert_allclose(u_fast, u_ref, atol=1e-9)


@pytest.mark.parametrize("device", ["none", "passive"])
def test_compiled_solve_equals_the_reference_along_a_sweep(device):
    """solve_gait's compiled flow (the sweep's) and the numpy reference find the same root
    from a warm start one sweep point away, and record the same motion (states, reactions,
    W_ss; the biped alone's free knee amplifies round-off, test_compiled)."""
    from tests.conftest import nominal_gait

    g = nominal_gait(device)
    ref, fast = (
        BallisticBVP(g.model, 0.5, 0.48, shooting=s).solve(warm_start=g.motion) for s in ("complex_step", "compiled")
    )
    assert ref.converged and fast.converged
    np.testing.assert_allclose(fast.initial_velocity, ref.initial_velocity, atol=1e-9)
    np.testing.assert_allclose(fast.x, ref.x, atol=1e-8)
    np.testing.assert_allclose(fast.xdot, ref.xdot, atol=1e-6)
    np.testing.assert_allclose(fast.reaction, ref.reaction, atol=1e-6 * np.abs(ref.reaction).max())
    assert fast.W_ss == pytest.approx(ref.W_ss, rel=1e-8)
    assert {k: c.ok for k, c in fast.checks.items()} == {k: c.ok for k, c in ref.checks.items()}
