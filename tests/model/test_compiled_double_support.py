"""The compiled double support (exo_envs.model.compiled_double_support) against its plain twins."""

import numpy as np
import pytest

from exo_envs.model.chain import PlanarChain
from exo_envs.model.compiled_double_support import DS, chain_into, double_support_into, joint_works_into, margins_into
from exo_envs.model.coordinates import D
from exo_envs.model.energy import impulse_work
from exo_envs.model.impulses import cop_margins, double_support, impulse_margins
from exo_envs.model.parameters import build_model


def _state(rng):
    x = np.r_[rng.uniform(-0.4, 0.4, 5), 0.1, 0.9]
    return x, np.r_[rng.normal(0, 1.0, 5), rng.normal(0, 0.5, 2)]


@pytest.mark.parametrize("device", ["none", "passive"])
def test_chain_terms_equal_the_plain_chain(device):
    chain = PlanarChain.from_model(build_model(device))
    rng = np.random.default_rng(1)
    for _ in range(5):
        x, _ = _state(rng)
        A, J1, J2 = np.empty((7, 7)), np.empty((2, 7)), np.empty((2, 7))
        chain_into(x, chain.C, chain.b, chain.inertias, chain.total_mass, chain.model.shin.length,
                   chain.model.thigh.length, A, J1, J2)  # fmt: skip
        ref = chain.terms(x, np.zeros(7))
        np.testing.assert_allclose(A, ref.A, rtol=0, atol=1e-13)
        np.testing.assert_allclose(J1, ref.J1, rtol=0, atol=1e-15)
        np.testing.assert_allclose(J2, ref.J2, rtol=0, atol=1e-15)


@pytest.mark.parametrize("device,ankle", [("none", "cop"), ("passive", "cop"), ("passive", "sole"), ("none", "free")])
def test_double_support_equals_the_plain_sub_phases(device, ankle):
    """Velocities, impulses, reactions, works and margins of eqs. (21)-(29), (34)-(38), (43),
    (44) and the soles' COP, to round-off, at random states and impulses."""
    model = build_model(device)
    chain = PlanarChain.from_model(model)
    braked, foot = model.has_exoskeleton, model.foot
    rng = np.random.default_rng(2)
    for _ in range(5):
        x, xd = _state(rng)
        t = chain.terms(x, np.zeros(7))
        Im, Ip = rng.normal(0, 5, 4), rng.normal(0, 5, 4)
        ankles = None if ankle == "cop" else tuple(rng.normal(0, 2, 2))
        ref = double_support(t.A, t.J1, t.J2, xd, Im, Ip, braked, foot, ankles)
        out = np.zeros(DS.SIZE)
        a5, a6 = ankles or (0.0, 0.0)
        double_support_into(t.A, t.J1, t.J2, xd, Im, Ip, braked, foot.heel, foot.toe, foot.ankle_height,
                            ankle == "cop", a5, a6, out)  # fmt: skip
        for start, size, value in [
            (DS.XM, 7, ref.xdot_minus), (DS.XP, 7, ref.xdot_plus), (DS.XA, 7, ref.xdot_a),
            (DS.IM, 6, ref.impulses_minus), (DS.IP, 6, ref.impulses_plus), (DS.R1, 2, ref.reaction_minus),
            (DS.R2, 2, ref.reaction_impact), (DS.R2P, 2, ref.reaction_plus), (DS.IK, 1, ref.impact_brake),
        ]:  # fmt: skip
            np.testing.assert_allclose(out[start : start + size], np.atleast_1d(value), rtol=1e-10, atol=1e-10)
        works = np.empty((2, 6))
        joint_works_into(xd, out, works)
        np.testing.assert_allclose(works[0], impulse_work(ref.impulses_minus, xd @ D, ref.xdot_minus @ D), atol=1e-9)
        np.testing.assert_allclose(
            works[1], impulse_work(ref.impulses_plus, ref.xdot_plus @ D, ref.xdot_a @ D), atol=1e-9
        )
        margins = np.zeros(13)
        n = margins_into(t.J1, t.J2, out, not braked, ankle == "sole", foot.heel, foot.toe, foot.ankle_height, margins)
        expected = impulse_margins(t.J1, t.J2, ref.xdot_minus, ref.xdot_plus, ref.reaction_minus,
                                   ref.reaction_impact, ref.reaction_plus, not braked)  # fmt: skip
        if ankle == "sole":
            expected = np.r_[expected, cop_margins(ref.impulses_minus[4], ref.reaction_minus, ref.impulses_plus[5],
                                                   ref.reaction_plus, foot)]  # fmt: skip
        assert n == len(expected)
        np.testing.assert_allclose(margins[:n], expected, rtol=1e-10, atol=1e-10)
