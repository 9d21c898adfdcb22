"""The qualitative results of seed 000, section 5.2, at the points the paper discusses."""

import pytest

from tests.conftest import nominal_gait


@pytest.mark.parametrize("L,T", [(0.5, 0.5), (0.5, 0.45), (0.52, 0.45)])
def test_energy_ordering(L, T):
    alone, exo = nominal_gait("none", L, T), nominal_gait("passive", L, T)
    assert alone.converged and exo.converged
    assert alone.W_ds > 5 * alone.W_ss and exo.W_ds > 5 * exo.W_ss  # W_ds >> W_ss
    assert exo.W_ss > alone.W_ss  # Fig. 10
    assert exo.W < alone.W  # Fig. 12


@pytest.mark.parametrize("reading", ["text", "centroidal"])
def test_exoskeleton_saves_energy_at_the_headline_point(reading):
    """The paper reports about 28 % at L = 0.5 m, T = 0.5 s; the reading decides how much
    (text: about 39 %, centroidal: about 7 %; see the README)."""
    alone = nominal_gait("none", 0.5, 0.5, reading)
    exo = nominal_gait("passive", 0.5, 0.5, reading)
    economy = 1 - exo.W / alone.W
    assert 0.0 < economy < 0.6
