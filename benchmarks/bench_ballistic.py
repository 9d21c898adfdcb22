"""Benchmark of the reference solver: one solve and the full sweep of section 5.2.

    python benchmarks/bench_ballistic.py [--skip-baseline]

Prints wall-clock times and, as the baseline measured in the same run, one shooting
solve done the straightforward way: scipy's adaptive DOP853 (rtol 1e-10) with a
forward-difference Jacobian, from the same start (the collocation seed that ``solve`` uses).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.integrate import solve_ivp

from baselines.ballistic.solver import solve_gait
from baselines.ballistic.sweep import run_sweep
from exo_envs.gait.bvp import BallisticBVP
from exo_envs.model.parameters import build_model


def timed(fn, repeat=1):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def straightforward_residual(bvp: BallisticBVP, u: np.ndarray):
    """Residual and forward-difference Jacobian over an adaptive scipy integration."""

    def F(u):
        with np.errstate(all="ignore"):
            sol = solve_ivp(
                bvp.dynamics.rate, (0, bvp.T), bvp.initial_state(u), method="DOP853", rtol=1e-10, atol=1e-10
            )
        return sol.y[bvp.free, -1] - bvp.xT[bvp.free] if sol.success else np.full(len(bvp.free), np.inf)

    f = F(u)
    return f, np.stack([(F(u + 1e-6 * e) - f) / 1e-6 for e in np.eye(len(u))], -1)


def straightforward_newton(bvp: BallisticBVP, u0: np.ndarray, tol=1e-10, max_iter=8):
    u = u0.copy()
    for it in range(max_iter):
        f, J = straightforward_residual(bvp, u)
        if not np.all(np.isfinite(f)) or np.abs(f).max() < tol:
            break
        u = u - np.linalg.solve(J, f)
    return u, np.abs(f).max(), it


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--skip-baseline", action="store_true")
    args = ap.parse_args()
    print("exo-gym reference solver benchmark (wall clock, this machine)")
    for device in ("none", "passive"):
        t_solve, sol = timed(lambda: solve_gait(0.5, 0.5, device), repeat=3)
        bvp = BallisticBVP(build_model(device), 0.5, 0.5)
        u_seed = bvp.collocation_guess()
        t_newton, (u, res, it) = timed(lambda: bvp.newton(u_seed), repeat=3)
        t_eval, _ = timed(lambda: bvp.residual(u_seed), repeat=3)
        print(
            f"  {device:8s} solve (BVP + impulses) {t_solve:6.2f} s; shooting Newton from the seed {t_newton:6.3f} s "
            f"({it} iterations, residual {res:.1e} rad); one residual + exact Jacobian {t_eval * 1e3:6.1f} ms"
        )
        if not args.skip_baseline:
            t_base_eval, (fb, Jb) = timed(lambda: straightforward_residual(bvp, u_seed))
            t_base, (ub, rb, itb) = timed(lambda: straightforward_newton(bvp, u_seed))
            _, J = bvp.residual(u_seed)
            print(
                f"  {'':8s} baseline (adaptive DOP853 + forward differences): residual + Jacobian "
                f"{t_base_eval * 1e3:6.1f} ms (ratio {t_base_eval / t_eval:4.1f}x, Jacobian differs by "
                f"{np.abs(Jb - J).max() / np.abs(J).max():.1e} relative); Newton {t_base:6.2f} s "
                f"({itb} iterations, residual {rb:.1e} rad)"
            )
    t_sweep, points = timed(lambda: run_sweep("text"))
    n = len(points)
    print(f"  full sweep ({n} solves, both devices, warm starts): {t_sweep:6.1f} s ({t_sweep / n:.2f} s per point)")


if __name__ == "__main__":
    main()
