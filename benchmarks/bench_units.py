"""Serial against Ray on study units, measured in one run: the sweep's ankle re-reads
("sole" then "free") of the points along T at L = 0.5 m, the biped alone's by default (the
sweep's costly ones; the passive exoskeleton's take about a second each).

    python benchmarks/bench_units.py [--points 7] [--device none|passive]

Prints each backend's wall time and the ratio. Ray's figure includes its start-up (about
8 s here) and each worker's cold numba cache; the machine's other load changes both.
"""

from __future__ import annotations

import argparse
import tempfile
import time

from baselines.ballistic import ankle
from baselines.ballistic.solver import solve_gait
from baselines.ballistic.sweep import FIXED_LENGTH, PERIODS, SweepPoint


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--points", type=int, default=len(PERIODS))
    ap.add_argument("--device", choices=("none", "passive"), default="none")
    args = ap.parse_args()
    points = [SweepPoint("T", solve_gait(FIXED_LENGTH, T, device=args.device)) for T in PERIODS[: args.points]]
    seconds = {}
    for backend in ("serial", "ray"):
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            ankle.reread(points, ("cop", "sole", "free"), out=out, backend=backend)
            seconds[backend] = time.perf_counter() - start
        print(f"{backend:6s} {seconds[backend]:7.1f} s for {len(points)} points", flush=True)
    print(f"Ray / serial speed-up: {seconds['serial'] / seconds['ray']:.2f}x")


if __name__ == "__main__":
    main()
