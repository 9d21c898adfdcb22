"""Study units: serial and Ray give the same results, a rerun computes only what is missing, a
crash's truncated record is recomputed, a lost Ray node loses no finished unit."""

import json

import pytest

from baselines.studies.units import POINTS_FILE, load_points, run_units, session
from exo_envs.optional import installed

UNITS = [{"a": a, "b": b} for a in (1, 2, 3) for b in (0.5, 1.5)]


def square(unit):
    return {"value": unit["a"] ** 2 * unit["b"]}


def test_serial_results_follow_the_units_and_resume_computes_only_what_is_missing(tmp_path):
    first = run_units(square, UNITS[:4], tmp_path)
    assert first == [square(u) for u in UNITS[:4]]
    calls = []

    def counted(unit):
        calls.append(unit)
        return square(unit)

    again = run_units(counted, UNITS, tmp_path)
    assert again == [square(u) for u in UNITS] and calls == UNITS[4:]
    assert len((tmp_path / POINTS_FILE).read_text().splitlines()) == len(UNITS)


def test_a_truncated_last_record_is_recomputed_and_a_bad_one_is_an_error(tmp_path):
    run_units(square, UNITS[:2], tmp_path)
    path = tmp_path / POINTS_FILE
    path.write_text(path.read_text() + '{"unit": {"a": 9')  # the study died while writing
    assert len(load_points(tmp_path)) == 2
    assert run_units(square, UNITS[:3], tmp_path)[2] == square(UNITS[2])
    path.write_text("not json\n" + path.read_text())
    with pytest.raises(ValueError, match="points.jsonl:1"):
        load_points(tmp_path)


def test_bad_arguments_are_clear_errors(tmp_path):
    with pytest.raises(ValueError, match="backend"):
        run_units(square, UNITS, tmp_path, backend="dask")
    with pytest.raises(ValueError, match="--backend ray"):
        run_units(square, UNITS, tmp_path, address="auto")
    with pytest.raises(ValueError, match="same parameters"):
        run_units(square, [UNITS[0], dict(UNITS[0])], tmp_path)
    with pytest.raises(ValueError, match="--backend ray"), session("serial", address="auto"):
        pass


@pytest.mark.skipif(not installed("ray"), reason="the 'studies' extra")
def test_one_ray_session_serves_several_studies_and_ends_with_them(tmp_path):
    import ray

    with session("ray"):
        first = run_units(square, UNITS[:3], tmp_path / "a", backend="ray")
        assert ray.is_initialized()  # still up for the next study
        second = run_units(square, UNITS[3:], tmp_path / "b", backend="ray")
    assert not ray.is_initialized()
    assert first + second == [square(u) for u in UNITS]


def slow_square(unit):
    import time

    time.sleep(0.5)
    return square(unit)


@pytest.mark.skipif(not installed("ray"), reason="the 'studies' extra")
def test_a_two_node_ray_cluster_that_loses_a_node_gives_the_serial_table(tmp_path):
    """Two nodes on this machine; the second is removed as soon as the first unit finishes:
    its running units are retried on the head (max_retries), the finished ones are on disk."""
    import ray
    from ray.cluster_utils import Cluster

    cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 1})
    worker = cluster.add_node(num_cpus=1)
    ray.init(address=cluster.address, include_dashboard=False, log_to_driver=False)
    removed = []

    def progress(done, total, unit, result):
        if not removed:
            cluster.remove_node(worker)
            removed.append(done)

    try:
        got = run_units(slow_square, UNITS, tmp_path / "ray", backend="ray", progress=progress)
    finally:
        ray.shutdown()
        cluster.shutdown()
    assert removed and got == run_units(square, UNITS, tmp_path / "serial")
    records = [json.loads(line) for line in (tmp_path / "ray" / POINTS_FILE).read_text().splitlines()]
    assert sorted(json.dumps(r["unit"], sort_keys=True) for r in records) == sorted(
        json.dumps(u, sort_keys=True) for u in UNITS
    )
