"""Independent work units of a study (a design point, a sweep point, a seed's training), run
serially or on Ray, each finished one stored as soon as it ends: appended to
``DIR/points.jsonl`` (results of JSON values), or written to ``DIR/points/<key hash>.pkl``
(``store="pickle"``: any picklable result, e.g. a solver's solution object).

A unit is a dict of JSON values that fixes its own computation (never the order it runs in),
so serial and Ray give the same results (to round-off where BLAS is involved: Ray's workers
run it on one thread). Rerunning into the same ``DIR`` computes only the
units missing from ``points.jsonl``: a killed study resumes. On Ray a task whose worker dies is
retried (``max_retries``); a finished unit is on the driver's disk, so a lost node loses none.

    results = run_units(solve_point, units, out_dir, backend="ray", address="auto")

    with session("ray"):  # several studies on one Ray start-up
        first = run_units(f, units_f, out_f, backend="ray")
        second = run_units(g, units_g, out_g, backend="ray")

``address``: None starts a local Ray on this machine's cores; ``"auto"`` or ``"host:port"``
joins a cluster started by ``ray start --head`` (the other machines: ``ray start
--address=host:port``; each needs exo-gym installed).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import pickle
import time
from collections.abc import Callable
from pathlib import Path

from exo_envs.optional import require

BACKENDS = ("serial", "ray")
STORES = ("jsonl", "pickle")
POINTS_FILE = "points.jsonl"
POINTS_DIR = "points"
MAX_RETRIES = 3
"""Ray's retries of a unit whose worker died."""


def unit_key(unit: dict) -> str:
    """The unit's identity: its parameters as canonical JSON."""
    return json.dumps(unit, sort_keys=True)


def load_points(out: Path) -> dict[str, dict]:
    """{unit key: result} of ``out/points.jsonl``; a truncated last line (a crash while
    writing) is skipped, any other bad line is a ``ValueError`` naming it."""
    path = Path(out) / POINTS_FILE
    if not path.is_file():
        return {}
    found, lines = {}, path.read_text().splitlines()
    for i, line in enumerate(lines):
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            if i == len(lines) - 1:
                continue  # the unit being written when the study died: computed again
            raise ValueError(f"{path}:{i + 1} is not a JSON record") from None
        found[unit_key(record["unit"])] = record["result"]
    return found


def load_pickled(out: Path) -> dict[str, object]:
    """{unit key: result} of ``out/points/*.pkl``; an unreadable file is computed again."""
    found = {}
    for path in sorted((Path(out) / POINTS_DIR).glob("*.pkl")):
        try:
            unit, result = pickle.loads(path.read_bytes())
        except Exception:  # noqa: BLE001 - a file cut short by a crash: the unit is redone
            continue
        found[unit_key(unit)] = result
    return found


def _store(out: Path, store: str, unit: dict, result) -> None:
    if store == "jsonl":
        with (Path(out) / POINTS_FILE).open("a") as f:
            f.write(json.dumps({"unit": unit, "result": result}) + "\n")
            f.flush()
            os.fsync(f.fileno())
        return
    folder = Path(out) / POINTS_DIR
    folder.mkdir(exist_ok=True)
    name = hashlib.sha256(unit_key(unit).encode()).hexdigest()[:20]
    tmp = folder / f".{name}.tmp"
    tmp.write_bytes(pickle.dumps((unit, result)))
    os.replace(tmp, folder / f"{name}.pkl")  # atomic: a crash leaves the old state or the new


def _check_backend(backend: str, address: str | None) -> None:
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; valid: {', '.join(BACKENDS)}")
    if address is not None and backend != "ray":
        raise ValueError("--address joins a Ray cluster: use it with --backend ray")


def run_units(
    fn: Callable[[dict], dict],
    units: list[dict],
    out: Path,
    backend: str = "serial",
    address: str | None = None,
    progress: Callable[[int, int, dict, dict], None] | None = None,
    max_retries: int = MAX_RETRIES,
    store: str = "jsonl",
) -> list:
    """``fn(unit) -> result`` for every unit not yet stored under ``out``; the results in the
    order of ``units``. ``store``: ``"jsonl"`` (results of JSON values) or ``"pickle"``.
    ``progress(done, total, unit, result)`` is called as each finishes."""
    _check_backend(backend, address)
    if store not in STORES:
        raise ValueError(f"unknown store {store!r}; valid: {', '.join(STORES)}")
    keys = [unit_key(u) for u in units]
    if len(set(keys)) != len(keys):
        raise ValueError("two units have the same parameters")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    done = load_points(out) if store == "jsonl" else load_pickled(out)
    todo = [u for u, k in zip(units, keys) if k not in done]
    total, finished = len(units), len(units) - len(todo)

    def record(unit, result):
        nonlocal finished
        _store(out, store, unit, result)
        done[unit_key(unit)] = result
        finished += 1
        if progress:
            progress(finished, total, unit, result)

    if backend == "serial":
        for unit in todo:
            record(unit, fn(unit))
    elif todo:
        _run_on_ray(fn, todo, address, max_retries, record)
    return [done[k] for k in keys]


@contextlib.contextmanager
def session(backend: str = "serial", address: str | None = None):
    """One Ray session around several :func:`run_units` calls (they share its start-up, 3-4 s
    on 2 cores, and its warm workers); nothing for ``backend="serial"`` or a Ray already running."""
    _check_backend(backend, address)
    if backend == "serial":
        yield
        return
    require("ray")
    import ray

    if ray.is_initialized():
        yield
        return
    threads = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}  # one unit per core
    ray.init(address=address, include_dashboard=False, log_to_driver=False, runtime_env={"env_vars": threads})
    try:
        yield
    finally:
        ray.shutdown()


def _run_on_ray(fn, todo: list[dict], address, max_retries: int, record) -> None:
    with session("ray", address):
        import ray

        def call(unit):  # ray.remote takes functions only (not a functools.partial)
            return fn(unit)

        remote = ray.remote(max_retries=max_retries)(call)
        pending = {remote.remote(u): u for u in todo}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                record(pending.pop(ref), ray.get(ref))


def add_unit_arguments(parser, what: str = "the units") -> None:
    """A study's command-line choice of where its units run: ``--backend`` (serial or Ray) and
    ``--address`` (a Ray cluster to join), for :func:`run_units`' arguments of the same names."""
    parser.add_argument("--backend", default="serial", choices=list(BACKENDS), help=f"where {what} run")
    parser.add_argument("--address", default=None, help="join a Ray cluster ('auto' or host:port); default a local Ray")


def timed(fn: Callable[[dict], dict]) -> Callable[[dict], dict]:
    """``fn`` whose result also carries its wall time (``seconds``, not part of any table)."""

    def wrapped(unit: dict) -> dict:
        start = time.perf_counter()
        return {**fn(unit), "seconds": time.perf_counter() - start}

    return wrapped
