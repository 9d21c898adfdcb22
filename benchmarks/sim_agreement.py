"""Agreement of the two engines: the exact engine and PyBullet against the reference solver.

    python benchmarks/sim_agreement.py [--time-steps 1e-3 5e-4 2.5e-4]

From the solver's x(0), xdot^a (L = 0.5 m, T = 0.45 s) each engine runs for T (the exact
engine to its touchdown); printed: the largest joint error at T (deg), ground reaction
error (max, % of its peak), brake torque error (max and RMS, % of its peak), W_ss error
(%), the wall time of the step, and each link angle's and rate's drift at T (the size of
ImpulsiveWalk's ``step_bias_angle``, ``step_bias_rate`` randomisation). The exact engine
integrates the solver's equations, so it is the reference PyBullet is measured against.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from baselines.ballistic.solver import solve_gait
from exo_envs.model.coordinates import joint_variables
from exo_envs.sim import BipedWorld, ExactEngine


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--time-steps", type=float, nargs="*", default=[1e-3, 5e-4, 2.5e-4])
    args = ap.parse_args()
    for device in ("passive", "none"):
        g = solve_gait(0.5, 0.45, device)
        engine = ExactEngine(g.model, 0.45, 0.9)
        engine.single_support(g.motion.x[0], g.motion.initial_velocity)  # compile
        t0 = time.perf_counter()
        run = engine.single_support(g.motion.x[0], g.motion.initial_velocity)
        wall = time.perf_counter() - t0
        joint = np.rad2deg(np.abs(joint_variables(run.x)[:5] - joint_variables(g.motion.x[-1])[:5])).max()
        print(
            f"{device:8s} exact engine:     joints {joint:.1e} deg, touchdown at {run.duration:.12f} s, "
            f"W_ss {100 * (run.W_ss / g.W_ss - 1):+.4f} %, wall {wall * 1e3:6.2f} ms",
            flush=True,
        )
        for dt in args.time_steps:
            world = BipedWorld(g.model, 0.45, 0.45, time_step=dt)
            world.set_state(g.motion.x[0], g.motion.initial_velocity, stance_leg=1)
            t0 = time.perf_counter()
            run = world.simulate(record_every=1, detect_touchdown=False)
            wall = time.perf_counter() - t0
            world.close()
            tr = run.trace
            i = np.clip(np.searchsorted(g.motion.t, tr["t"] - dt), 0, len(g.motion.t) - 1)
            late = tr["t"] > 0.01
            joint = np.rad2deg(np.abs(joint_variables(run.x)[:5] - joint_variables(g.motion.x[-1])[:5])).max()
            r_err = (
                100 * np.abs(tr["reaction"][late] - g.motion.reaction[i][late]).max() / np.abs(g.motion.reaction).max()
            )
            line = f"{device:8s} dt {dt * 1e3:5.2f} ms: joints {joint:7.3f} deg, reaction {r_err:6.2f} %"
            if g.model.has_exoskeleton:
                b = (
                    np.abs(tr["brake_torque"][late] - g.motion.brake_torque[i][late])
                    / np.abs(g.motion.brake_torque).max()
                )
                line += f", brake max {100 * b.max():5.1f} % rms {100 * np.sqrt(np.mean(b**2)):4.2f} %"
            line += f", W_ss {100 * (run.W_ss / g.W_ss - 1):+6.2f} %, wall {wall * 1e3:6.1f} ms"
            print(line, flush=True)
            drift_q = 1e3 * (run.x[:5] - g.motion.x[-1][:5])
            drift_v = run.xdot[:5] - g.motion.final_velocity[:5]
            print(
                f"{'':8s} drift of q1..q5 at T: {np.array2string(drift_q, precision=1)} mrad, "
                f"of their rates {np.array2string(drift_v, precision=3)} rad/s",
                flush=True,
            )


if __name__ == "__main__":
    main()
