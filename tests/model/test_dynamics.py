"""Pinocchio (from the generated URDF) against the closed-form chain, and both against
finite differences of the kinematics and of the Lagrangian."""

import numpy as np
import pytest

from exo_envs.model.chain import PlanarChain
from exo_envs.model.coordinates import D, from_pinocchio, joint_variables, relabel_legs, to_pinocchio
from exo_envs.model.gait import boundary_configurations
from exo_envs.model.parameters import build_model
from exo_envs.model.pinocchio_model import PinocchioBiped

CASES = [(d, r) for d in ("none", "passive") for r in ("text", "centroidal")]


@pytest.fixture(scope="module", params=CASES, ids=[f"{d}-{r}" for d, r in CASES])
def engines(request):
    model = build_model(request.param[0], inertia_reading=request.param[1])
    return PlanarChain.from_model(model), PinocchioBiped(model)


def random_states(n=5, seed=0):
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-1, 1, 7), rng.normal(0, 2, 7)) for _ in range(n)]


def test_mass_matrix_gravity_coriolis_agree(engines):
    chain, pinm = engines
    for x, v in random_states():
        A = pinm.mass_matrix(x)
        np.testing.assert_allclose(chain.mass_matrix(x), A, atol=1e-9)
        np.testing.assert_allclose(A, A.T, atol=1e-12)
        assert np.linalg.eigvalsh(A).min() > 0
        np.testing.assert_allclose(chain.bias(x, v), pinm.bias(x, v), atol=1e-8)
        np.testing.assert_allclose(chain.bias(x, 0 * v), pinm.gravity(x), atol=1e-8)
        for a, b in zip(chain.ankle_jacobians(x), pinm.ankle_jacobians(x)):
            np.testing.assert_allclose(a, b, atol=1e-12)
        for a, b in zip(chain.ankle_drifts(x, v), pinm.ankle_drifts(x, v)):
            np.testing.assert_allclose(a, b, atol=1e-10)
        assert chain.kinetic_energy(x, v) == pytest.approx(pinm.kinetic_energy(x, v), rel=1e-10)
        # potentials differ by a constant only
        x2 = x + 0.1
        dV = chain.potential_energy(x2) - chain.potential_energy(x)
        assert dV == pytest.approx(pinm.potential_energy(x2) - pinm.potential_energy(x), rel=1e-9)


def test_bias_is_lagrangian_by_finite_differences(engines):
    """h_i = sum_jk (dA_ij/dx_k - 1/2 dA_jk/dx_i) v_j v_k + dV/dx_i."""
    chain, _ = engines
    eps = 1e-6
    for x, v in random_states(3, seed=1):
        dA = np.stack(
            [(chain.mass_matrix(x + eps * e) - chain.mass_matrix(x - eps * e)) / (2 * eps) for e in np.eye(7)], -1
        )
        dV = np.array(
            [(chain.potential_energy(x + eps * e) - chain.potential_energy(x - eps * e)) / (2 * eps) for e in np.eye(7)]
        )
        h = np.einsum("ijk,j,k->i", dA, v, v) - 0.5 * np.einsum("jki,j,k->i", dA, v, v) + dV
        np.testing.assert_allclose(chain.bias(x, v), h, atol=1e-6)


def test_ankle_jacobian_and_drift_by_finite_differences(engines):
    chain, _ = engines
    eps = 1e-6
    for x, v in random_states(3, seed=2):
        for leg in (0, 1):
            J = chain.ankle_jacobians(x)[leg]
            J_fd = np.stack(
                [
                    (chain.ankle_positions(x + eps * e)[leg] - chain.ankle_positions(x - eps * e)[leg]) / (2 * eps)
                    for e in np.eye(7)
                ],
                -1,
            )
            np.testing.assert_allclose(J, J_fd, atol=1e-8)
            Jdot = (chain.ankle_jacobians(x + eps * v)[leg] - chain.ankle_jacobians(x - eps * v)[leg]) / (2 * eps)
            np.testing.assert_allclose(chain.ankle_drifts(x, v)[leg], Jdot @ v, atol=1e-6)


def test_coordinate_map_both_ways():
    x = np.random.default_rng(3).normal(size=7)
    np.testing.assert_allclose(from_pinocchio(to_pinocchio(x)), x, atol=1e-14)
    q = to_pinocchio(x)
    theta = joint_variables(x)
    # Pinocchio's hip and knee angles are the paper's joint variables (eq. 4)
    np.testing.assert_allclose(q[[3, 4, 5, 6]], theta[[1, 0, 2, 3]], atol=1e-14)
    np.testing.assert_allclose(q[[0, 1, 2]], x[[5, 6, 4]])


def test_matrix_D_is_virtual_work():
    """theta = D^T x (eq. 4 with eq. 5): the joint velocities follow from D."""
    x = np.random.default_rng(4).normal(size=7)
    q1, q2, q3, q4, q5 = x[:5]
    np.testing.assert_allclose(x @ D, [q2 - q1, q5 - q2, q5 - q3, q3 - q4, q1, q4])


def test_relabelling_swaps_legs_and_closes_the_gait():
    model = build_model()
    x0, xT = boundary_configurations(model, 0.5)
    np.testing.assert_allclose(relabel_legs(xT)[:5], x0[:5])
    x = np.arange(7.0)
    np.testing.assert_allclose(relabel_legs(relabel_legs(x)), x)
    np.testing.assert_allclose(relabel_legs(x), [3, 2, 1, 0, 4, 5, 6])
    # the stance ankle of x(0) is on the ground under the front foot, the step is L
    a1, a2 = PlanarChain.from_model(model).ankle_positions(x0)
    assert a1[0] - a2[0] == pytest.approx(0.5)
    assert a1[1] == pytest.approx(model.foot.ankle_height) and a2[1] == pytest.approx(model.foot.ankle_height)
