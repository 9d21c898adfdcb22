"""The small QP behind ``project_impulses``: the nearest point of an affine map's feasible
set, against the closed forms of projecting on half-spaces."""

import numpy as np

from exo_envs.model.linear_equations import nearest_feasible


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
