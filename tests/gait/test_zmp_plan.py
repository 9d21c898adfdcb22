"""Soliman et al.'s plan corrected for the multibody ZMP: the ZMP of the planned motion by two routes,
the cart-table offset against its own equation, and the correction's effect on the plan."""

import numpy as np
import pinocchio as pin
import pytest

from exo_envs.gait.zmp_plan import START, cart_table_offset, multibody_zmp, plan_walk, table_i_model


@pytest.fixture(scope="module")
def plans():
    """Table I's gait, 3.5 s: the generator's plan and the plan after 4 correction passes."""
    ik, gait = table_i_model()
    return ik, plan_walk(gait, ik, 3.5), plan_walk(gait, ik, 3.5, zmp_passes=4)


def test_multibody_zmp_is_the_stance_soles_centre_of_pressure(plans):
    """In single support the centroidal route (:func:`multibody_zmp`) equals the centre of
    pressure of the stance sole's wrench that the inverse dynamics' base rows give (RNEA):
    two computations of one physical point."""
    ik, plan, _ = plans
    model, data, gait = ik.model, ik.model.createData(), plan.gait
    zmp = multibody_zmp(plan, ik)
    checked = 0
    for k in range(60, len(plan.q) - 1, 7):
        _, single, _ = gait.phase(k * ik.T)
        if not single:
            continue
        rate, acc = 0.5 * (plan.v[k] + plan.v[k + 1]), (plan.v[k + 1] - plan.v[k]) / ik.T
        b = pin.rnea(model, data, plan.q[k], rate, acc)
        pin.computeJointJacobians(model, data, plan.q[k])
        pin.updateFramePlacements(model, data)
        sole = ik.sole[gait.stance_side(k * ik.T)]
        J = pin.getFrameJacobian(model, data, sole, pin.LOCAL_WORLD_ALIGNED)
        f, n = np.split(np.linalg.solve(J[:, :6].T, b[:6]), 2)  # at the sole point, world axes
        o = data.oMf[sole].translation
        cop = o[:2] + np.array([-n[1] - o[2] * f[0], n[0] - o[2] * f[1]]) / f[2]  # moved to the ground z = 0
        np.testing.assert_allclose(zmp[k], cop, atol=1e-9)
        checked += 1
    assert checked > 20


def test_cart_table_offset_solves_its_equation():
    """dc - (z / g) dc'' = shift at every inner sample (central differences), dc = 0 at both ends."""
    rng = np.random.default_rng(0)
    shift, z, T, g = rng.normal(0.0, 0.01, (200, 2)), 0.885, 0.01, 9.81
    dc = cart_table_offset(shift, z, T, g)
    second = (dc[2:] - 2 * dc[1:-1] + dc[:-2]) / T**2
    np.testing.assert_allclose(dc[1:-1] - z / g * second, shift[1:-1], atol=1e-12)
    np.testing.assert_allclose(dc[[0, -1]], 0.0, atol=1e-15)


def test_the_correction_brings_the_multibody_zmp_to_the_generators(plans):
    """The generator's LIPM COM leaves the whole body's ZMP 11 mm (rms) off the planned one on
    Table I's gait; after 4 passes it is within 3 mm, with the COM moved by a few mm and the
    feet's plan unchanged."""
    ik, plain, corrected = plans
    after = int(round(START / ik.T))

    def rms(plan):
        return np.sqrt(np.mean((multibody_zmp(plan, ik) - plan.zmp_des)[after:] ** 2, axis=0))

    assert np.all(rms(plain) > 0.008), rms(plain)
    assert np.all(rms(corrected) < 0.003), rms(corrected)
    assert 0.001 < np.abs(corrected.com_offset).max() < 0.03
    np.testing.assert_array_equal(plain.zmp_des, corrected.zmp_des)
    assert not np.any(plain.com_offset)
