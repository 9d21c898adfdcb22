"""The Aoustin & Formalskii 2017 sweep (its four continuation chains, then the ankle re-reads of its 28 points)
serially, on a local Ray, and on a simulated cluster of 1 and 2 one-core nodes
(``ray.cluster_utils.Cluster`` on this machine); then the speed-up on paper for 4-64 cores,
from the unit times the serial run measured.

    python benchmarks/study_scaling.py [--out results/study_scaling] [--skip-cluster]

Prints each run's wall time, its speed-up over the serial run of the same invocation, and
whether its sweep.csv and ankle_impulses.csv equal the serial ones byte for byte; writes
``scaling.md`` and ``scaling.png``. The model: Ray's start-up (measured) plus the chains,
then the re-reads, each list-scheduled in the order submitted onto P workers, plus the
driver's serial remainder (tables, the serial run's total less its units).
"""

from __future__ import annotations

import argparse
import filecmp
import tempfile
import time
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from baselines.ballistic import ankle
from baselines.ballistic.sweep import run_sweep, write_tables
from baselines.studies.units import session
from exo_envs.model.impulses import ANKLE_IMPULSES

TABLES = ("sweep.csv", "ankle_impulses.csv")
MODEL_WORKERS = (1, 2, 4, 8, 16, 32, 64)


def run(out: Path, backend: str = "serial", address: str | None = None) -> dict:
    """One sweep into ``out``: wall time, Ray's start-up, and each unit's finishing times."""
    stamps = {"chains": [], "rereads": []}
    start = time.perf_counter()
    with session(backend, address):
        started = time.perf_counter()
        points = run_sweep(
            progress=lambda *_: stamps["chains"].append(time.perf_counter()),
            out=out,
            backend=backend,
            address=address,
        )
        by_reading = ankle.reread(
            points, ANKLE_IMPULSES, lambda *_: stamps["rereads"].append(time.perf_counter()), out, backend, address
        )
    write_tables(points, out)
    ankle.write(by_reading, out)
    return {"wall": time.perf_counter() - start, "startup": started - start, "stamps": stamps, "began": started}


def unit_times(serial: dict) -> dict[str, list[float]]:
    """A serial run's unit times: the gaps between successive finishes."""
    chains, rereads = serial["stamps"]["chains"], serial["stamps"]["rereads"]
    return {
        "chains": list(np.diff([serial["began"], *chains])),
        "rereads": list(np.diff([chains[-1], *rereads])),
    }


def list_schedule(times: list[float], workers: int) -> float:
    """The makespan of ``times`` taken in order by the first free of ``workers``."""
    free = np.zeros(workers)
    for t in times:
        free[np.argmin(free)] += t
    return float(free.max())


def modelled(times: dict, serial_wall: float, startup: float, workers: int) -> float:
    remainder = serial_wall - sum(times["chains"]) - sum(times["rereads"])
    return startup + list_schedule(times["chains"], workers) + list_schedule(times["rereads"], workers) + remainder


def figure(rows: list[dict], model: dict[int, float], path: Path) -> Path:
    fig = Figure(figsize=(6.4, 4.2))
    ax = fig.add_subplot()
    P = np.array(sorted(model))
    ax.plot(P, P, ":", color="0.6", label="ideal")
    ax.plot(P, [model[p] for p in P], "-o", color="C0", label="model: serial unit times, no overhead")
    for r, marker in zip(rows[1:], "sD^v"):
        ax.plot(r["workers"], r["speedup"], marker, ms=9, label=f"measured: {r['name']}")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log", base=2)
    ax.set_xticks(P, [str(p) for p in P])
    ax.set_yticks(P, [str(p) for p in P])
    ax.set_xlabel("workers (cores)")
    ax.set_ylabel("speed-up over serial")
    ax.set_title("Aoustin & Formalskii 2017's sweep (4 chains, 28 ankle re-reads) on Ray")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    FigureCanvasAgg(fig).print_png(str(path))
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path("results/study_scaling"))
    ap.add_argument("--skip-cluster", action="store_true", help="serial and local Ray only")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    with tempfile.TemporaryDirectory(prefix="scaling-") as tmp:
        tmp = Path(tmp)

        def measure(name, workers, backend="serial", address=None):
            result = run(tmp / name, backend, address)
            same = all(filecmp.cmp(tmp / "serial" / t, tmp / name / t, shallow=False) for t in TABLES)
            speedup = rows[0]["wall"] / result["wall"] if rows else 1.0
            rows.append({"name": name, "workers": workers, "speedup": speedup, "same": same, **result})
            print(
                f"{name:22s} {workers} worker(s) {result['wall']:7.1f} s (start-up {result['startup']:4.1f} s) "
                f"{speedup:5.2f}x  tables equal to serial: {same}",
                flush=True,
            )

        measure("serial", 1)
        measure("local Ray", 2, "ray")
        if not args.skip_cluster:
            import ray
            from ray.cluster_utils import Cluster

            for nodes in (1, 2):
                cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 1})
                for _ in range(nodes - 1):
                    cluster.add_node(num_cpus=1)
                try:
                    measure(f"cluster, {nodes} node(s)", nodes, "ray", cluster.address)
                finally:
                    ray.shutdown()
                    cluster.shutdown()
    times = unit_times(rows[0])
    startup = float(np.median([r["startup"] for r in rows[1:]]))
    model = {p: rows[0]["wall"] / modelled(times, rows[0]["wall"], startup if p > 1 else 0.0, p) for p in MODEL_WORKERS}
    lines = [
        "| run | workers | wall (s) | Ray start-up (s) | speed-up | tables equal to serial |",
        "| --- | ---: | ---: | ---: | ---: | --- |",
    ]
    lines += [
        f"| {r['name']} | {r['workers']} | {r['wall']:.1f} | {r['startup']:.1f} | {r['speedup']:.2f}x | {r['same']} |"
        for r in rows
    ]
    lines += [
        "",
        f"Units, serially: 4 chains {sum(times['chains']):.1f} s (longest {max(times['chains']):.1f} s), "
        f"{len(times['rereads'])} re-reads {sum(times['rereads']):.1f} s (longest {max(times['rereads']):.1f} s).",
        "",
        "| workers (model) | " + " | ".join(str(p) for p in MODEL_WORKERS) + " |",
        "| --- |" + " ---: |" * len(MODEL_WORKERS),
        "| speed-up | " + " | ".join(f"{model[p]:.2f}x" for p in MODEL_WORKERS) + " |",
    ]
    (args.out / "scaling.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {figure(rows, model, args.out / 'scaling.png')} and {args.out / 'scaling.md'}")


if __name__ == "__main__":
    main()
