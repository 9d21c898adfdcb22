"""The vendored Dormand-Prince tableau: the order conditions it must meet and the 8th-order
convergence it must show on a nonlinear problem (a pendulum)."""

from __future__ import annotations

import numpy as np
import pytest

from exo_envs.gait.integrate import TABLEAU, integrate

A, B, C = TABLEAU


def test_explicit_and_consistent():
    assert np.allclose(np.triu(A), 0.0)  # explicit: a_ij = 0 for j >= i
    np.testing.assert_allclose(A.sum(axis=1), C, atol=1e-14)  # row sums are the nodes


@pytest.mark.parametrize("k", range(1, 9))
def test_quadrature_conditions(k):
    """b . c^(k-1) = 1/k up to order 8 (the bushy trees)."""
    assert abs(B @ C ** (k - 1) - 1.0 / k) < 1e-13


@pytest.mark.parametrize("k", range(1, 7))
def test_tall_tree_conditions(k):
    """b . A c^(k-1) = 1/(k (k+1)) and b . A A c^(k-1) = 1/(k (k+1) (k+2)) (two more families of
    trees of order <= 8)."""
    assert abs(B @ A @ C ** (k - 1) - 1.0 / (k * (k + 1))) < 1e-13
    if k <= 5:
        assert abs(B @ A @ A @ C ** (k - 1) - 1.0 / (k * (k + 1) * (k + 2))) < 1e-13


def test_eighth_order_convergence_on_a_pendulum():
    """Halving the step divides the global error by about 2^8 = 256."""

    def rate(t, s):
        return np.array([s[1], -9.81 * np.sin(s[0])])

    s0, duration = np.array([2.5, 0.0]), 2.0
    reference = integrate(rate, s0, duration, 4000)
    errors = [np.abs(integrate(rate, s0, duration, n) - reference).max() for n in (10, 20, 40)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 7.5), (errors, orders)
