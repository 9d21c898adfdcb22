"""The sweep's ankle re-reads as study units: stored as they finish, resumed without
recomputing, the same optimum serially and on Ray."""

import pytest

from baselines.ballistic import ankle
from baselines.ballistic.solver import solve_gait
from baselines.ballistic.sweep import SweepPoint
from exo_envs.optional import installed


@pytest.fixture(scope="module")
def points():
    return [SweepPoint("T", solve_gait(0.5, 0.5, device="passive"))]


def test_rereads_are_stored_and_a_rerun_recomputes_nothing(points, tmp_path, monkeypatch):
    first = ankle.reread(points, ("cop", "sole"), out=tmp_path)
    assert len(list((tmp_path / "points").glob("*.pkl"))) == 1
    assert first["cop"] is points and first["sole"][0].solution.W < points[0].solution.W

    def no_solve(*args, **kwargs):
        raise AssertionError("a stored point was recomputed")

    monkeypatch.setattr(ankle, "with_double_support", no_solve)
    again = ankle.reread(points, ("cop", "sole"), out=tmp_path)
    assert again["sole"][0].solution.W == first["sole"][0].solution.W


@pytest.mark.skipif(not installed("ray"), reason="the 'studies' extra")
def test_rereads_on_ray_equal_the_serial_ones(points, tmp_path):
    """Equal to the bit: the optimiser runs BLAS on one thread, in a Ray worker or not."""
    serial = ankle.reread(points, ("cop", "sole"))
    on_ray = ankle.reread(points, ("cop", "sole"), out=tmp_path, backend="ray")
    assert on_ray["sole"][0].solution.W == serial["sole"][0].solution.W


def test_the_sweep_s_continuation_chains_are_stored_and_a_rerun_solves_none(tmp_path, monkeypatch):
    """run_sweep: one unit per (device, series) chain, in the sweep's order; a rerun into the
    same ``out`` loads them (a shortened sweep: two points a series)."""
    from baselines.ballistic import sweep

    monkeypatch.setattr(sweep, "PERIODS", (0.48, 0.5))
    monkeypatch.setattr(sweep, "LENGTHS", (0.48, 0.5))
    first = sweep.run_sweep(out=tmp_path)
    assert len(list((tmp_path / "chains" / "points").glob("*.pkl"))) == 4
    assert [(p.solution.model.device, p.series) for p in first] == [
        (d, s) for d in sweep.SWEEP_DEVICES for s in ("T", "T", "L", "L")
    ]
    assert all(p.solution.converged for p in first)

    def no_solve(*args, **kwargs):
        raise AssertionError("a stored chain was solved again")

    monkeypatch.setattr(sweep, "solve_gait", no_solve)
    again = sweep.run_sweep(out=tmp_path)
    assert [p.solution.W for p in again] == [p.solution.W for p in first]
