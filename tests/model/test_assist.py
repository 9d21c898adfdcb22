"""Aoustin 2015's model and ballistic step, tested by physics: Pinocchio against our closed
forms, Jacobians and drifts against finite differences, the loops closed and the energy
conserved along the ballistic step, D by virtual work."""

import numpy as np
import pytest

from exo_envs.gait.assist import BRANCHES, AssistBVP, boundary_configuration, periodic_assist_step
from exo_envs.gait.assist_single_support import AssistSingleSupport
from exo_envs.gait.checks import assist_checks
from exo_envs.model.assist import AssistParameters, AssistTree, D, close_device_leg, joint_variables, relabel_legs
from tests.model.pinocchio_assist import PinocchioAssist

PARAMS = AssistParameters()
TREE = AssistTree.from_parameters(PARAMS)
RNG = np.random.default_rng(7)


def constrained_state(rng=RNG):
    """A configuration off the boundary one, loops closed, stance foot flat, and rates that
    satisfy the nine constraints."""
    x = boundary_configuration(TREE, 0.45)
    x[[0, 1, 2, 3, 4, 6]] += rng.normal(scale=0.05, size=6)
    x[13:15] = 0.0
    x[13:15] = -TREE.point(x, "stance_sole")  # stance sole back at the origin
    x = close_device_leg(TREE, close_device_leg(TREE, x, 1), 2)
    C, _ = AssistSingleSupport(TREE).constraints(x, np.zeros(15))
    _, _, Vt = np.linalg.svd(C)
    return x, Vt[9:].T @ rng.normal(size=6)


def test_table_1_and_the_device_leg_reading():
    assert PARAMS.total_mass == pytest.approx(2 * (0.678 + 4.6 + 8.6 + 3.0 + 2.0) + 17.5 + 2.0)
    upper, lower = PARAMS.device_legs()
    # a straight leg, the seat joint on its line: the device knee bends by the chosen 15 deg
    reach = PARAMS.leg_length - PARAMS.seat.length
    cos_knee = (upper.length**2 + lower.length**2 - reach**2) / (2 * upper.length * lower.length)
    assert np.rad2deg(np.pi - np.arccos(cos_knee)) == pytest.approx(15.0, abs=1e-9)
    assert upper.com / upper.length == pytest.approx(PARAMS.upper_leg.com / PARAMS.upper_leg.length)


def test_pinocchio_mass_matrix_bias_and_frames_agree_with_the_closed_forms():
    pa = PinocchioAssist(PARAMS)
    for _ in range(3):
        x, xdot = constrained_state()
        A, h = TREE.terms(x, xdot)
        assert np.allclose(A, pa.mass_matrix(x), atol=1e-10)
        assert np.allclose(h, pa.bias(x, xdot), atol=1e-10)
        for ours, theirs in (
            ("stance_sole", "sole_1"),
            ("swing_sole", "sole_2"),
            ("head", "head"),
            ("stance_cut", "cut_up_1"),
            ("swing_cut", "cut_up_2"),
        ):
            assert np.allclose(TREE.point(x, ours), pa.frame_position(x, theirs), atol=1e-12)
        assert np.allclose(pa.frame_position(x, "cut_low_1"), pa.frame_position(x, "cut_up_1"), atol=1e-12)


def test_kkt_of_eqs_7_8_against_pinocchio_constraint_dynamics():
    pa = PinocchioAssist(PARAMS)
    dyn = AssistSingleSupport(TREE)
    for _ in range(3):
        x, xdot = constrained_state()
        xddot, _ = dyn.solve(x, xdot)
        assert np.allclose(xddot, pa.constrained_acceleration(x, xdot), atol=1e-8 * max(1.0, np.abs(xddot).max()))


def test_jacobians_and_drifts_against_finite_differences():
    x, xdot = constrained_state()
    eps = 1e-6
    for name in ("stance_sole", "swing_toe", "head", "swing_device_knee"):
        i = TREE.landmarks[name]
        J = TREE.marks.jacobian(x)[i]
        fd = np.stack(
            [(TREE.point(x + eps * e, name) - TREE.point(x - eps * e, name)) / (2 * eps) for e in np.eye(15)], -1
        )
        assert np.allclose(J, fd, atol=1e-8)
        # drift = d/dt (J xdot) at zero xddot: central difference along the motion x + t xdot
        dJ = (TREE.marks.jacobian(x + eps * xdot)[i] - TREE.marks.jacobian(x - eps * xdot)[i]) / (2 * eps)
        assert np.allclose(TREE.marks.drift(x, xdot)[i], dJ @ xdot, atol=1e-6)
    Jl, drift = TREE.loop_constraints(x, xdot)
    fd = np.stack(
        [(TREE.loop_residuals(x + eps * e) - TREE.loop_residuals(x - eps * e)) / (2 * eps) for e in np.eye(15)], -1
    )
    assert np.allclose(Jl, fd, atol=1e-8)


def test_D_by_virtual_work_against_finite_differences():
    """delta W = Gamma^T delta theta = (D Gamma)^T delta x (eqs. 5-6): the joint variables'
    finite differences along any delta x are D^T delta x."""
    x, _ = constrained_state()
    dx = RNG.normal(size=15)
    eps = 1e-6
    fd = (joint_variables(x + eps * dx) - joint_variables(x - eps * dx)) / (2 * eps)
    assert np.allclose(fd, D.T @ dx, atol=1e-9)
    gamma = RNG.normal(size=12)
    assert gamma @ fd == pytest.approx((D @ gamma) @ dx, rel=1e-9)


def test_relabelling_is_an_involution_and_x_T_is_x_0_with_legs_swapped():
    x, xdot = constrained_state()
    assert np.array_equal(relabel_legs(relabel_legs(x)), x)
    bvp = AssistBVP()
    assert np.allclose(TREE.loop_residuals(bvp.xT), 0, atol=1e-12)
    assert TREE.point(bvp.xT, "swing_sole") == pytest.approx([0.45, 0.0], abs=1e-12)
    assert np.allclose(TREE.point(bvp.xT, "stance_sole"), 0, atol=1e-12)


@pytest.fixture(scope="module")
def motion():
    return periodic_assist_step()


def test_the_ballistic_step_meets_x_T_with_the_loops_closed_and_energy_conserved(motion):
    assert motion.converged and motion.residual < 1e-9
    assert np.abs(TREE.loop_residuals(motion.x)).max() < 1e-9
    C, drift = AssistSingleSupport(TREE).constraints(motion.x, motion.xdot)
    assert np.abs(np.einsum("nij,nj->ni", C, motion.xdot)).max() < 1e-8  # rates: DOP853 at 5 ms, 4e-9 m/s
    assert np.abs(TREE.point(motion.x, "stance_sole")).max() < 1e-9
    E = TREE.energy(motion.x, motion.xdot)
    assert np.ptp(E) < 1e-9 * E.mean()  # Gamma = 0, a fixed foot, ideal loops: no work (6e-8 J of 499 J)
    assert np.allclose(motion.x[-1], motion.xT, atol=1e-9)


def test_the_paper_s_single_support_claims(motion):
    """Section 5.1: the stance knee within 0.5 deg, the ZMP inside the sole (Fig. 9), a
    positive vertical reaction; the swing sole over the ground."""
    checks = assist_checks(TREE, motion)
    for name in (
        "vertical_reaction_positive",
        "zmp_inside_sole",
        "stance_knee_within_half_degree",
        "swing_sole_over_ground",
        "loops_closed",
    ):
        assert checks[name].ok, checks[name]


def test_bad_input_is_a_clear_error():
    with pytest.raises(ValueError, match="step length"):
        AssistBVP(step_length=2.0)
    with pytest.raises(ValueError, match="step period"):
        AssistBVP(step_period=0.0)
    with pytest.raises(ValueError, match="cannot reach"):
        boundary_configuration(
            TREE, 1.7
        )  # legs at 70 deg: the seat joint 0.88 m from the ankle, the device reaches 0.81


def test_a_bvp_whose_guesses_diverge_is_reported_not_raised():
    """On a 10 ms grid the straight branch's guesses run into singular configurations: the
    solve reports a failure (converged False, NaN reactions after the failure) instead of
    raising LinAlgError."""
    motion = AssistBVP(max_step=0.01).solve()
    assert not motion.converged
    assert motion.reaction.shape == (len(motion.t), 9)


def test_compiled_rate_and_step_against_the_numpy_twin(motion):
    from exo_envs.gait.assist_compiled import CompiledAssist
    from exo_envs.gait.integrate import integrate

    plain, fast = AssistSingleSupport(TREE), CompiledAssist(TREE)
    for i in (0, 37, 80):
        s = np.r_[motion.x[i], motion.xdot[i]]
        ref = plain.rate(0.0, s)
        assert np.abs(fast.rate(s) - ref).max() < 1e-12 * np.abs(ref).max()
        assert np.abs(fast.step(s, 0.005) - integrate(plain.rate, s, 0.005, 1)).max() < 1e-12


def test_compiled_shooting_against_the_numpy_twin_and_finite_differences():
    """The BVP's residual and complex-step Jacobian through the compiled flow equal the
    numpy twin's (the unstable step amplifies round-off to about 1e-10 relative), and the
    Jacobian agrees with central differences of the residual."""
    plain, fast = AssistBVP(shooting="complex_step"), AssistBVP()
    u = fast.guess(0.0)
    F0, J0 = plain.residual(u)
    F1, J1 = fast.residual(u)
    scale = np.abs(J0).max()
    assert np.abs(F1 - F0).max() < 1e-8 and np.abs(J1 - J0).max() < 1e-8 * scale
    eps = 1e-6  # over six directions, the central differences' error stays under 9e-7 relative (5e-5 at 1e-5)
    for du in np.random.default_rng(0).normal(size=(6, 6)):
        fd = (fast.residual(u + eps * du, jacobian=False) - fast.residual(u - eps * du, jacobian=False)) / (2 * eps)
        assert np.abs(fd - J1 @ du).max() < 3e-6 * np.abs(J1 @ du).max()
    with pytest.raises(ValueError, match="shooting"):
        AssistBVP(shooting="euler")


@pytest.mark.parametrize("branch", list(BRANCHES))
def test_each_branch_meets_x_T_on_its_own_swing_knee(branch):
    """Both roots of section 3.1's BVP at L = 0.45 m, T = 0.5 s pass the paper's checks
    (the leg tip over the ground, r_1y > 0); the straight branch's swing knee stays within
    1 deg of straight, the flexed one's flexes about 73 deg (theta_5 < 0: flexion)."""
    motion = periodic_assist_step(branch=branch)
    assert motion.converged and motion.branch == branch
    theta5 = np.rad2deg(motion.joint_angles()[:, 4])
    if branch == "straight":
        assert np.abs(theta5).max() < 1.0
    else:
        assert theta5.min() == pytest.approx(-72.8, abs=0.5) and theta5.max() < 0.1
    checks = assist_checks(TREE, motion)
    assert checks["swing_sole_over_ground"].ok and checks["vertical_reaction_positive"].ok


def test_an_unknown_branch_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown branch"):
        AssistBVP().solve(branch="bent")
