"""The impulse work formula (eqs. 34-38 in the appendix's form) against the limit of
eq. (49), computed numerically for a small Delta."""

import numpy as np
import pytest

from exo_envs.model.energy import impulse_work
from exo_envs.model.gait import cop_abscissa, cop_progression
from exo_envs.model.parameters import build_model


def limit_eq49(I, a, b, delta=1e-4, n=200001):
    t = np.linspace(-delta, delta, n)
    torque = I / (2 * delta)
    velocity = a + (b - a) * (t + delta) / (2 * delta)  # eq. (48)
    return np.trapezoid(np.abs(torque * velocity), t)


@pytest.mark.parametrize(
    "I,a,b", [(3.0, 1.0, 2.0), (-2.0, -1.5, -0.2), (4.0, -1.0, 3.0), (-1.0, 2.0, -0.5), (5.0, 0.0, 1.0)]
)
def test_impulse_work_matches_the_limit(I, a, b):
    assert impulse_work(I, a, b) == pytest.approx(limit_eq49(I, a, b), rel=1e-6)


def test_impulse_work_vectorised():
    w = impulse_work([1.0, 2.0], [1.0, -1.0], [1.0, 1.0])
    np.testing.assert_allclose(w, [1.0, 1.0])  # |2 (1 + 1) / (2 (1 - -1))| = 1


def test_cop_law():
    m = build_model()
    s = np.linspace(0, 1, 101)
    psi = cop_progression(s)
    assert psi[0] == 0 and psi[-1] == 1 and psi[50] == pytest.approx(0.5)
    assert np.all(np.diff(psi) >= 0)
    ds = 1e-6
    assert (cop_progression(ds) - cop_progression(0)) / ds == pytest.approx(0, abs=1e-5)
    assert cop_abscissa(m, 0.0) == pytest.approx(-0.04) and cop_abscissa(m, 1.0) == pytest.approx(0.07)
