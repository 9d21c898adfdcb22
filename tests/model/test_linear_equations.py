"""The affine solution set of the double supports' equations (its canonical null-space basis), and
the small QP behind ``project_impulses``: the nearest point of an affine map's feasible
set, against the closed forms of projecting on half-spaces, the KKT conditions and a plain
reference twin (scipy's SLSQP)."""

import numpy as np
import pytest
from scipy.optimize import nnls

from exo_envs.model.linear_equations import affine_solutions, canonical_basis, nearest_feasible, nearest_feasible_slsqp


def test_projection_on_a_half_space_is_the_closed_form():
    rng = np.random.default_rng(0)
    for _ in range(20):
        a, b, r = rng.standard_normal(5), rng.standard_normal(), rng.standard_normal(5)
        p, ok = nearest_feasible(np.eye(5), r, lambda p: np.array([a @ p - b]))
        expected = r + max(0.0, b - a @ r) / (a @ a) * a
        assert ok and np.allclose(p, expected, atol=1e-8)


def test_projection_on_a_corner_and_a_feasible_point():
    # x >= 1 and y >= 2 from (0, 0): the corner; from (3, 4): the point itself, untouched
    corner = lambda p: np.array([p[0] - 1.0, p[1] - 2.0])  # noqa: E731
    p, ok = nearest_feasible(np.eye(2), np.zeros(2), corner)
    assert ok and np.allclose(p, [1.0, 2.0], atol=1e-9)
    p, ok = nearest_feasible(np.eye(2), np.array([3.0, 4.0]), corner)
    assert ok and np.array_equal(p, [3.0, 4.0])


def test_a_weighted_map_and_an_infeasible_set():
    # min ||A p - t|| on a line of a plane: A = diag(1, 10) weighs y; p_x + p_y >= 1 from 0
    A, t = np.diag([1.0, 10.0]), np.zeros(2)
    p, ok = nearest_feasible(A, t, lambda p: np.array([p[0] + p[1] - 1.0]))
    assert ok and np.allclose(p, [100 / 101, 1 / 101], atol=1e-7)  # the KKT point
    # p_x >= 1 and p_x <= 0 cannot both hold: the unconstrained point, flagged
    p, ok = nearest_feasible(np.eye(2), np.array([0.5, 0.0]), lambda p: np.array([p[0] - 1.0, -p[0]]))
    assert not ok and np.array_equal(p, [0.5, 0.0])


@pytest.mark.parametrize("n,m", [(2, 5), (3, 9), (6, 5), (8, 11)])  # the env's sizes
def test_random_qps_meet_the_kkt_conditions_and_agree_with_slsqp(n, m):
    """On random feasible QPs of the env's sizes (velocity mode: 2-3 unknowns; impulses
    mode: 6-8): the constraints hold, the gradient is a non-negative combination of the
    active constraints' (KKT), and the point is SLSQP's wherever SLSQP succeeds."""
    rng = np.random.default_rng(n * 100 + m)
    solved = agreed = 0
    for _ in range(40):
        A, t = rng.standard_normal((n + 2, n)), 3 * rng.standard_normal(n + 2)
        C, c0 = rng.standard_normal((m, n)), rng.uniform(-1.0, 0.5, m)  # p = 0 is feasible where c0 >= 0
        c0 += 0.05 - np.minimum(0.0, C @ rng.standard_normal(n) + c0)  # a known interior point
        p, ok = nearest_feasible(A, t, lambda p: c0 + C @ p)
        assert ok and np.all(c0 + C @ p >= -1e-9)
        active = np.abs(c0 + C @ p) < 1e-7
        grad = A.T @ (A @ p - t)
        if active.any():
            lam, residual = nnls(C[active].T, grad)  # multipliers >= 0 (not unique where degenerate)
            assert residual < 1e-6 * max(1.0, np.linalg.norm(grad))
            solved += 1
        else:
            assert np.allclose(grad, 0.0, atol=1e-8)
        p_slsqp, ok_slsqp = nearest_feasible_slsqp(A, t, lambda p: c0 + C @ p)
        if ok_slsqp:  # SLSQP stops short now and then ("positive directional derivative")
            np.testing.assert_allclose(p, p_slsqp, atol=1e-5)
            agreed += 1
    assert solved > 10 and agreed >= 20  # most draws are constrained; SLSQP solves half or more


def test_a_rank_deficient_map():
    # A weighs only p_x; p_y is free: the ridge picks the point, and the constraint holds
    p, ok = nearest_feasible(np.array([[1.0, 0.0]]), np.array([0.0]), lambda p: np.array([p[0] + p[1] - 1.0]))
    assert ok and p[0] + p[1] >= 1.0 - 1e-9 and abs(p[0]) < 1e-6


def test_the_null_space_basis_depends_on_the_space_alone():
    """affine_solutions' canonical_basis: any orthonormal basis of the same null space (here a
    random rotation and sign flips of the SVD's) gives the same basis to round-off, so the
    solvers' searches in its coordinates do not depend on which basis the SVD's round-off
    (another CPU's BLAS) picked; it is orthonormal and spans the null space."""
    rng = np.random.default_rng(0)
    E = rng.standard_normal((6, 10))
    E[5] = E[0] + E[1]  # rank 5: a 5-dimensional null space
    u0, N, residual = affine_solutions(E, E @ rng.standard_normal(10))
    assert N.shape == (10, 5) and residual < 1e-12
    np.testing.assert_allclose(N.T @ N, np.eye(5), atol=1e-12)
    np.testing.assert_allclose(E @ N, 0.0, atol=1e-12)
    rotation, _ = np.linalg.qr(rng.standard_normal((5, 5)))
    for other in (N @ rotation, -N[:, ::-1]):
        assert np.abs(other - N).max() > 0.1  # a different basis of the same space
        np.testing.assert_allclose(canonical_basis(other), N, atol=1e-12)
    assert canonical_basis(np.zeros((4, 0))).shape == (4, 0)
