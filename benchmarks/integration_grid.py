"""The exact engine's fixed-step DOP853 grid: accuracy and cost of the nominal step per step size.

    python -m benchmarks.integration_grid [--device passive] [--divisions 20 25 50 100 400]

Integrates the periodic gait's single support (L = 0.5 m, T = 0.5 s) with T / n steps for
each n and prints, against the finest grid measured in the same run: the end state's largest
difference (rad, rad/s), W_ss's (J), the event instant, the deepest swing sole the checks saw,
and the wall time of one single support (one core), as a ratio to the 5 ms grid's.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from exo_envs.gait import periodic_gait
from exo_envs.model.parameters import build_model
from exo_envs.sim.exact_kernel import Stat, kernel_parameters, single_support_kernel


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--device", default="passive")
    ap.add_argument("--divisions", type=int, nargs="*", default=[20, 25, 50, 100, 400])
    ap.add_argument("--repeats", type=int, default=200)
    args = ap.parse_args()
    model = build_model(args.device)
    gait = periodic_gait(model, 0.5, 0.5)
    P = kernel_parameters(model, 0.5, 1e-2)
    s0 = np.r_[gait.x[0][:5], gait.initial_velocity[:5]]
    rows = {}
    for n in sorted(args.divisions):
        h = 0.5 / n
        n_max = int(np.ceil(1.0 / h))
        buf = (np.zeros(n_max + 2), np.zeros((n_max + 2, 11)), np.zeros((n_max + 2, 4)), np.zeros(6))
        single_support_kernel(s0, P, h, n_max, *buf)
        t0 = time.perf_counter()
        for _ in range(args.repeats):
            single_support_kernel(s0, P, h, n_max, *buf)
        seconds = (time.perf_counter() - t0) / args.repeats
        r = int(buf[3][Stat.ROWS])
        rows[n] = (buf[0][r], buf[1][r].copy(), buf[3][Stat.SCUFF], seconds)
    finest = rows[max(rows)]
    at_5ms = rows.get(100, finest)[3]
    print(f"{args.device}: nominal step against T / {max(rows)} ({0.5 / max(rows) * 1e3:.2f} ms)")
    print("   h (ms)   end state   W_ss (J)   event t (s)   deepest sole (mm)   time (ms)   / 5 ms")
    for n, (t, s, scuff, seconds) in rows.items():
        print(
            f"  {0.5 / n * 1e3:7.2f}   {np.abs(s[:10] - finest[1][:10]).max():9.1e}   {abs(s[10] - finest[1][10]):8.1e}"
            f"   {abs(t - finest[0]):11.1e}   {scuff * 1e3:17.4f}   {seconds * 1e3:9.3f}   {seconds / at_5ms:6.2f}"
        )


if __name__ == "__main__":
    main()
