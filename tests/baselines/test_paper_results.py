"""The qualitative results of Aoustin & Formalskii 2017, section 5.2, at the points the paper discusses."""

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
    (text: about 39 %, centroidal: about 7 %; see docs/results.md)."""
    alone = nominal_gait("none", 0.5, 0.5, reading)
    exo = nominal_gait("passive", 0.5, 0.5, reading)
    economy = 1 - exo.W / alone.W
    assert 0.0 < economy < 0.6


@pytest.mark.parametrize(
    "reading,L,T,W_alone,W_exo,economy",
    [
        ("text", 0.5, 0.5, 494.0, 302.1, 38.9),
        ("text", 0.5, 0.45, 552.3, 342.5, 38.0),
        ("centroidal", 0.5, 0.5, 803.1, 749.7, 6.6),
    ],
)
def test_the_numbers_the_readme_states(reading, L, T, W_alone, W_exo, economy):
    """A stated number that drifts fails here (docs/results.md tables: W to 0.1 J, economy to 0.1 point)."""
    alone = nominal_gait("none", L, T, reading)
    exo = nominal_gait("passive", L, T, reading)
    assert alone.W == pytest.approx(W_alone, abs=0.1) and exo.W == pytest.approx(W_exo, abs=0.1)
    assert 100 * (1 - exo.W / alone.W) == pytest.approx(economy, abs=0.1)


@pytest.mark.parametrize("reading,W_alone,W_exo", [("sole", 277.4, 167.1), ("free", 72.6, 80.0)])
def test_the_ankle_readings_the_readme_states(reading, W_alone, W_exo):
    from baselines.ballistic.solver import with_double_support

    Ws = []
    for device in ("none", "passive"):
        g = with_double_support(nominal_gait(device), ankle_impulses="sole")
        if reading == "free":
            g = with_double_support(g, ankle_impulses="free")
        Ws.append(g.W)
    assert Ws[0] == pytest.approx(W_alone, abs=0.1) and Ws[1] == pytest.approx(W_exo, abs=0.1)
