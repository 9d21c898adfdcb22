"""The instantaneous double support (eqs. 21-29) and its optimal impulses."""

import numpy as np
import pytest

from baselines.ballistic.solver import double_support_problem
from exo_envs.model.coordinates import D, relabel_legs
from exo_envs.model.energy import human_joint_masks
from exo_envs.model.pinocchio_model import PinocchioBiped
from tests.conftest import nominal_gait


@pytest.fixture
def problem(gait):
    return double_support_problem(gait.model, gait.motion)


def test_each_sub_phase_satisfies_its_equations(gait):
    """(21)-(29) with A, J from Pinocchio at x(T), each to 1e-9."""
    ds, m = gait.impulses, gait.model
    pin_model = PinocchioBiped(m)
    xT = gait.motion.x[-1]
    A = pin_model.mass_matrix(xT)
    J1, J2 = pin_model.ankle_jacobians(xT)
    xb, xm, xp = gait.motion.final_velocity, ds.xdot_minus, ds.xdot_plus
    xa = relabel_legs(gait.motion.initial_velocity)
    Im, Ip, f = ds.impulses_minus, ds.impulses_plus, m.foot
    assert np.abs(A @ (xm - xb) - D @ Im - J1.T @ ds.reaction_minus).max() < 1e-9  # (21)
    assert Im[4] == pytest.approx(ds.reaction_minus[1] * f.toe + ds.reaction_minus[0] * f.ankle_height)  # (22)
    assert np.abs(J1 @ xm).max() < 1e-9  # (23)
    assert np.abs(A @ (xp - xm) - D[:, 3] * ds.impact_brake - J2.T @ ds.reaction_impact).max() < 1e-9  # (25)
    assert np.abs(J2 @ xp).max() < 1e-9  # (27)
    assert np.abs(A @ (xa - xp) - D @ Ip - J2.T @ ds.reaction_plus).max() < 1e-9  # (28)
    assert Ip[5] == pytest.approx(-ds.reaction_plus[1] * f.heel + ds.reaction_plus[0] * f.ankle_height)  # (29)
    if m.has_exoskeleton:
        assert abs(D[:, 0] @ xm) < 1e-9 and abs(D[:, 3] @ xp) < 1e-9  # (24), (26)
    else:
        assert abs(ds.impact_brake) < 1e-9


def test_passive_impact_loses_energy_and_balances_momentum(gait, problem):
    ds = gait.impulses
    A = problem.A
    ke = ds.kinetic_energy
    assert ke["after_impact"] < ke["after_sub1"]
    # inelastic impact: the loss is the kinetic energy of the velocity jump
    jump = ds.xdot_plus - ds.xdot_minus
    assert ke["after_sub1"] - ke["after_impact"] == pytest.approx(0.5 * jump @ A @ jump, rel=1e-7)
    # linear momentum (rows x, y of A xdot) changes by the ground impulse alone
    np.testing.assert_allclose((A @ jump)[5:], ds.reaction_impact, atol=1e-9)


def test_impulse_energy_theorem(gait, problem):
    """Across sub-phases 1 and 3 the kinetic energy changes by sum_i I_i (a_i + b_i) / 2."""
    ds = gait.impulses
    th = lambda v: v @ D  # noqa: E731
    ke = ds.kinetic_energy
    w1 = np.sum(ds.impulses_minus * (th(problem.xdot_before) + th(ds.xdot_minus)) / 2)
    w3 = np.sum(ds.impulses_plus * (th(ds.xdot_plus) + th(problem.xdot_after)) / 2)
    assert ke["after_sub1"] - ke["before"] == pytest.approx(w1, rel=1e-8, abs=1e-8)
    assert ke["after_sub3"] - ke["after_impact"] == pytest.approx(w3, rel=1e-8, abs=1e-8)


@pytest.mark.parametrize("reading", ["cop", "free"])
def test_compiled_work_equals_the_plain_one_and_its_gradient_the_finite_differences(gait, reading):
    """DoubleSupportProblem.work_and_gradient (the optimiser's, compiled) against the plain
    split_work(joint_works(u)) at random points of the solution set, both branches of eq. (55)
    met; its gradient against central differences of the plain one."""
    from exo_envs.model.energy import split_work

    problem = double_support_problem(gait.model, gait.motion, ankle_impulses=reading)
    masks = human_joint_masks(gait.model.device)
    u0, N, _ = problem.affine_solutions()
    rng = np.random.default_rng(0)
    branches = set()
    for scale in (0.0, 0.3, 1.0, 5.0, 5.0):  # the particular solution, then farther out
        u = u0 + N @ (scale * rng.standard_normal(N.shape[1]))
        W, gradient = problem.work_and_gradient(u, masks)
        assert W == pytest.approx(split_work(*problem.joint_works(u), masks), rel=1e-13, abs=1e-12)
        h, eye = 1e-6, np.eye(len(u))
        fd = [
            (split_work(*problem.joint_works(u + h * e), masks) - split_work(*problem.joint_works(u - h * e), masks))
            / (2 * h)
            for e in eye
        ]
        np.testing.assert_allclose(gradient, fd, atol=1e-6 * max(1.0, np.abs(fd).max()))
        th_b, th_m, th_p, th_a = (v @ D for v in (problem.xdot_before, u[0:7], u[13:20], problem.xdot_after))
        branches |= set(np.sign(np.r_[th_b * th_m, th_p * th_a]).astype(int))
    assert {-1, 1} <= branches  # both of eq. (55)'s branches were evaluated


def test_dimension_of_the_solution_set(gait, problem):
    _, N, residual = problem.affine_solutions()
    assert N.shape[1] == (2 if gait.model.has_exoskeleton else 3)  # 31 - 29, 30 - 27
    assert residual < 1e-9


def test_optimum_beats_a_dense_scan(gait, problem):
    """No feasible point of a dense scan around the optimum is cheaper."""
    u0, N, _ = problem.affine_solutions()
    sub1, sub3 = human_joint_masks(gait.model.device)
    p_opt = N.T @ (gait.impulses.u - u0)
    k = N.shape[1]
    rng = np.random.default_rng(7)
    for radius in (0.5, 5.0, 50.0):
        P = p_opt + rng.uniform(-radius, radius, size=(60000 if k == 3 else 20000, k))
        U = u0 + P @ N.T
        w1, w3 = problem.joint_works(U)
        cost = (w1 * sub1).sum(-1) + (w3 * sub3).sum(-1)
        feasible = np.all(problem.constraints(U) >= 0, axis=-1)
        assert feasible.any()
        assert cost[feasible].min() >= gait.W_ds - 1e-6 * gait.W_ds
    assert np.all(gait.impulses.constraint_values >= -1e-9)


def test_friction_and_reactions_reported(gait):
    f = gait.impulses.friction_needed()
    assert set(f) == {"I_r1^-", "I_r2", "I_r2^+"}
    assert gait.impulses.reaction_minus[1] >= -1e-9 and gait.impulses.reaction_plus[1] >= -1e-9


def test_friction_cones_as_constraints():
    """With |I_x| <= 0.8 I_y imposed the biped alone still has a (costlier) optimum; with the
    exoskeleton at L = 0.5, T = 0.5 the constrained problem has no feasible point."""
    from baselines.ballistic.solver import solve_gait

    alone = solve_gait(0.5, 0.5, "none", friction_coefficient=0.8)
    free = nominal_gait("none")
    assert all(c["ok"] for c in alone.double_support_checks().values())
    assert max(alone.impulses.friction_needed().values()) <= 0.8 + 1e-6
    assert alone.W_ds >= free.W_ds - 1e-6
    exo = solve_gait(0.5, 0.5, "passive", friction_coefficient=0.8)
    assert not exo.admissible and not all(c["ok"] for c in exo.double_support_checks().values())


@pytest.fixture(scope="module")
def readings():
    """The nominal gaits' double supports under the three ankle readings, each seeded by
    the stricter one (as the sweep does)."""
    from baselines.ballistic.solver import with_double_support

    out = {}
    for device in ("none", "passive"):
        cop = nominal_gait(device)
        sole = with_double_support(cop, ankle_impulses="sole")
        free = with_double_support(sole, ankle_impulses="free")
        out[device] = {"cop": cop, "sole": sole, "free": free}
    return out


@pytest.mark.parametrize("device", ["none", "passive"])
def test_relaxed_ankle_readings_contain_the_stricter(readings, device):
    """ "sole" contains "cop"'s solution set and "free" contains "sole"'s: the optima never rise,
    and each is feasible to 1e-9 with its centres of pressure under the soles."""
    from exo_envs.model.impulses import cop_margins

    r = readings[device]
    assert r["sole"].W_ds <= r["cop"].W_ds + 1e-9 and r["free"].W_ds <= r["sole"].W_ds + 1e-9
    assert r["sole"].W_ds < 0.9 * r["cop"].W_ds  # and the relaxation matters (docs/results.md: 45-48 % less)
    for name in ("cop", "sole"):
        ds, foot = r[name].impulses, r[name].model.foot
        assert np.all(ds.constraint_values >= -1e-9) and ds.equation_residual < 1e-9
        margins = cop_margins(ds.impulses_minus[4], ds.reaction_minus, ds.impulses_plus[5], ds.reaction_plus, foot)
        assert np.all(margins >= -1e-9)
    cop = r["cop"].impulses  # (22), (29) put the COPs at the toe and at the heel
    m = cop_margins(
        cop.impulses_minus[4], cop.reaction_minus, cop.impulses_plus[5], cop.reaction_plus, r["cop"].model.foot
    )
    assert abs(m[1]) < 1e-9 and abs(m[2]) < 1e-9


@pytest.mark.parametrize("device", ["none", "passive"])
def test_sole_optimum_beats_a_dense_scan(readings, device):
    """No feasible point of a dense scan around the "sole" optimum is cheaper."""
    from baselines.ballistic.solver import double_support_problem as dsp

    g = readings[device]["sole"]
    problem = dsp(g.model, g.motion, ankle_impulses="sole")
    u0, N, _ = problem.affine_solutions()
    masks = human_joint_masks(g.model.device)
    p_opt = N.T @ (g.impulses.u - u0)
    rng = np.random.default_rng(11)
    for radius in (0.5, 5.0, 50.0):
        P = p_opt + rng.uniform(-radius, radius, size=(60000, N.shape[1]))
        U = u0 + P @ N.T
        w1, w3 = problem.joint_works(U)
        cost = (w1 * masks[0]).sum(-1) + (w3 * masks[1]).sum(-1)
        feasible = np.all(problem.constraints(U) >= 0, axis=-1)
        assert feasible.any()
        assert cost[feasible].min() >= g.W_ds - 1e-6 * g.W_ds
