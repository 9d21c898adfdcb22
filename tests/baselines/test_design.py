"""The design study: its units, its economy rows and Pareto set, and a point against the
sweep's published number."""

import pytest

from baselines.design import (
    EXOSKELETON_MASS,
    PAPER_POINT,
    QUICK_GRID,
    design_units,
    economy_rows,
    main,
    pareto_set,
    solve_point,
)
from exo_envs.model.parameters import build_model


def test_the_exoskeleton_mass_scale_scales_its_links_only():
    alone, light, table = (
        build_model(d, exoskeleton_mass_scale=k) for d, k in (("none", 1.0), ("passive", 0.5), ("passive", 1.0))
    )
    mass = {name: m.total_mass for name, m in (("alone", alone), ("light", light), ("table", table))}
    assert mass["table"] - mass["alone"] == pytest.approx(EXOSKELETON_MASS)
    assert mass["light"] - mass["alone"] == pytest.approx(EXOSKELETON_MASS / 2)
    with pytest.raises(ValueError, match="exoskeleton_mass_scale"):
        build_model("passive", exoskeleton_mass_scale=0.0)


def test_units_cover_the_grid_once():
    units = design_units(QUICK_GRID, ("cop",))
    assert len(units) == 2 * 2 * 2 * (1 + 2)  # payload x L x T x (alone + two scales)
    assert len({tuple(sorted(u.items())) for u in units}) == len(units)


def test_the_paper_s_point_solved_alone_reproduces_the_sweep():
    """From scratch, without the sweep's continuation: 494.0 J alone, 302.1 J in the
    exoskeleton (docs/results.md), economy 38.9 %."""
    base = {"ankle_impulses": "cop", **{k: PAPER_POINT[k] for k in ("payload_mass", "step_length", "step_period")}}
    units = [{"device": "none", **base}, {"device": "passive", **base, "exoskeleton_mass_scale": 1.0}]
    results = [solve_point(u) for u in units]
    assert [round(r["W"], 1) for r in results] == [494.0, 302.1]
    (row,) = economy_rows(units, results)
    assert row["economy"] == pytest.approx(0.389, abs=5e-4)


def test_pareto_set_keeps_the_undominated_designs():
    rows = [
        {"exoskeleton_mass_kg": 7.0, "economy": 0.30},
        {"exoskeleton_mass_kg": 7.0, "economy": 0.20},  # dominated: same mass, less economy
        {"exoskeleton_mass_kg": 14.0, "economy": 0.35},
        {"exoskeleton_mass_kg": 21.0, "economy": 0.33},  # dominated by the 14 kg design
        {"exoskeleton_mass_kg": 3.0, "economy": None},  # no gait: not a design
    ]
    assert pareto_set(rows) == [rows[0], rows[2]]


def test_bad_input_is_a_clear_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--out", str(tmp_path), "--backend", "dask"])
    assert exc.value.code == 2
    assert main(["--out", str(tmp_path), "--address", "auto"]) == 2
    assert "--backend ray" in capsys.readouterr().err
