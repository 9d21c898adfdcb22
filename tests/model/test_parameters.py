import dataclasses

import numpy as np
import pytest

from exo_envs.model.parameters import build_model, combine, human_parameters


def test_table1_masses():
    alone, exo = build_model("none"), build_model("passive")
    assert alone.total_mass == pytest.approx(75 + 40)
    assert exo.total_mass == pytest.approx(75 + 14 + 40)
    assert alone.leg_length == pytest.approx(1.0)


def test_inertia_readings():
    text, central = human_parameters("text"), human_parameters("centroidal")
    # text: trunk and thigh about the hip -> central = I - m s^2
    assert text.trunk.central_inertia() == pytest.approx(11.3 - 48.6 * 0.386**2)
    assert text.thigh.central_inertia() == pytest.approx(0.75 - 8.6 * 0.18**2)
    assert central.trunk.central_inertia() == 11.3
    assert text.shin.central_inertia() == central.shin.central_inertia() == 0.0521


def test_combine_is_parallel_axis():
    link = combine("x", 1.0, [(2.0, 0.1, 0.01), (3.0, 0.6, 0.02)])
    assert link.mass == 5.0
    assert link.com == pytest.approx((0.2 + 1.8) / 5)
    expected = 0.01 + 2 * (0.1 - link.com) ** 2 + 0.02 + 3 * (0.6 - link.com) ** 2
    assert link.inertia == pytest.approx(expected)


def test_payload_on_trunk_axis():
    m0 = build_model("none", payload_mass=0.0)
    m = build_model("none", payload_mass=40.0, payload_offset=0.1)
    assert m.trunk.mass == pytest.approx(m0.trunk.mass + 40)
    assert m.trunk.com == pytest.approx((m0.trunk.mass * m0.trunk.com + 4.0) / m.trunk.mass)


@pytest.mark.parametrize("kwargs", [dict(device="robot"), dict(inertia_reading="about"), dict(payload_mass=-1)])
def test_bad_parameters(kwargs):
    with pytest.raises(ValueError):
        build_model(**kwargs)


def test_models_are_frozen():
    m = build_model()
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.device = "passive"  # type: ignore[misc]
    assert np.isfinite(m.trunk.inertia) and m.trunk.inertia > 0


def test_the_link_mass_scale_scales_every_link_but_not_the_payload():
    """A 5 % model error: the links' masses and moments times 1.05, the geometry unchanged."""
    nominal, heavy = build_model("passive"), build_model("passive", link_mass_scale=1.05)
    payload = nominal.payload.mass
    assert heavy.total_mass - payload == pytest.approx(1.05 * (nominal.total_mass - payload))
    for role in ("shin", "thigh"):
        a, b = getattr(nominal, role), getattr(heavy, role)
        assert (b.mass, b.inertia, b.com, b.length) == pytest.approx((1.05 * a.mass, 1.05 * a.inertia, a.com, a.length))
    with pytest.raises(ValueError, match="link_mass_scale"):
        build_model("passive", link_mass_scale=-1.0)
