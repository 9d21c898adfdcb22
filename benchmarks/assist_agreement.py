"""Aoustin 2015's periodic single support on the exact engine and on PyBullet at several time
steps: joint angles at T against x(T), the loops' closure, the energy's drift (Gamma = 0
conserves it) and the wall time, as a ratio to the exact engine's measured in the same run;
then AssistWalk-v0's gait steps per second on each engine (the solver's action, resets on
a fall).

    python benchmarks/assist_agreement.py [--time-steps 5e-4 1e-4]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from exo_envs.gait.assist import periodic_assist_step
from exo_envs.model.assist import AssistParameters, AssistTree
from exo_envs.sim.assist import AssistEngine
from exo_envs.sim.assist_world import AssistWorld

STEP_PERIOD = 0.5


def report(name, tree, motion, result, wall, base_wall):
    X, Xd = result.trace["x"], result.trace["xdot"]
    E = tree.energy(X, Xd)
    print(
        f"{name:22s} {result.event:9s} "
        f"angles at T off x(T) {np.rad2deg(np.abs(result.x[:13] - motion.xT[:13]).max()):9.2e} deg, "
        f"loops {np.abs(tree.loop_residuals(X)).max():8.1e} m, energy drift {np.ptp(E):8.1e} J, "
        f"wall {1e3 * wall:7.1f} ms (x{wall / base_wall:5.1f} the exact engine's)",
        flush=True,
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--time-steps", type=float, nargs="+", default=[5e-4, 1e-4])
    args = ap.parse_args(argv)
    params = AssistParameters()
    tree = AssistTree.from_parameters(params)
    motion = periodic_assist_step(params, 0.45, STEP_PERIOD)
    exact = AssistEngine(tree, STEP_PERIOD)
    exact.single_support(motion.x[0], motion.xdot[0])  # compile first
    t0 = time.perf_counter()
    result = exact.single_support(motion.x[0], motion.xdot[0])
    base = time.perf_counter() - t0
    report("exact", tree, motion, result, base, base)
    for dt in args.time_steps:
        world = AssistWorld(tree, STEP_PERIOD, dt)
        t0 = time.perf_counter()
        result = world.single_support(motion.x[0], motion.xdot[0])
        report(f"pybullet {dt * 1e3:.2f} ms", tree, motion, result, time.perf_counter() - t0, base)
        world.close()
    rates = {engine: env_steps_per_second(engine) for engine in ("exact", "pybullet")}
    for engine, rate in rates.items():
        print(f"AssistWalk-v0 {engine:9s} {rate:7.1f} gait steps/s (x{rates['exact'] / rate:5.1f} slower than exact)")


def env_steps_per_second(engine: str, steps: int = 40) -> float:
    import gymnasium as gym

    import exo_envs
    from baselines.assist.expert import AssistExpert

    env = gym.make(exo_envs.ASSIST_WALK, engine=engine)
    action = AssistExpert(env).predict(None)[0]
    env.reset(seed=0)
    env.step(action)  # compile
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, term, trunc, _ = env.step(action)
        if term or trunc:
            env.reset(seed=0)
    env.close()
    return steps / (time.perf_counter() - t0)


if __name__ == "__main__":
    main()
