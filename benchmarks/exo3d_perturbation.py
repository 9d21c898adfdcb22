"""How much perturbation the ZMP + IK expert of ExoWalk3D-v0 survives (the room a residual
policy has to explore in).

    python benchmarks/exo3d_perturbation.py [--episodes 3] [--controller balanced]

The expert is action 0 (the walker's joint targets) of ``--controller`` (a name of
:data:`exo_envs.task.zmp_walk.CONTROLLERS`; the env's default is the balanced one).
Printed: steps walked (of 1000 = 10 s) with, added to its targets, white Gaussian noise
(fresh every 10 ms tick, as PPO explores), smooth noise (a first-order filter of time
constant 0.5 s, the same stationary spread), and a constant offset on each of the 8 joints in
turn.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

from exo_envs import EXO_WALK_3D
from exo_envs.rollout import rollout
from exo_envs.task.zmp_walk import CONTROLLERS

NOISE_LEVELS = (0.002, 0.005, 0.01)  # rad
OFFSETS = (0.002, 0.005)  # rad
SMOOTH_TIME_CONSTANT = 0.5  # s


def noise_policy(env, sigma: float, tau: float | None, seed: int):
    """Residual actions of stationary spread ``sigma`` rad: white (``tau`` None) or filtered."""
    scale, rng = env.unwrapped.config.action_scale, np.random.default_rng(seed)
    a = np.exp(-0.01 / tau) if tau else 0.0
    z = np.zeros(env.action_space.shape)

    def policy(obs):
        z[:] = a * z + np.sqrt(1 - a * a) * rng.normal(0.0, sigma / scale, z.shape)
        return np.clip(z, -1.0, 1.0)

    return policy


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--controller", choices=list(CONTROLLERS), default="balanced")
    args = ap.parse_args()
    env = gym.make(EXO_WALK_3D, **CONTROLLERS[args.controller])
    scale = env.unwrapped.config.action_scale
    (clean,) = rollout(env, lambda obs: np.zeros(env.action_space.shape))
    print(f"expert alone: {clean.length} steps")
    for tau, name in ((None, "white"), (SMOOTH_TIME_CONSTANT, f"smooth ({SMOOTH_TIME_CONSTANT} s)")):
        for sigma in NOISE_LEVELS:
            steps = [rollout(env, noise_policy(env, sigma, tau, k), seed=k)[0].length for k in range(args.episodes)]
            print(f"{name} noise {1e3 * sigma:.0f} mrad: steps {steps}", flush=True)
    for offset in OFFSETS:
        steps = []
        for j in range(env.action_space.shape[0]):
            a = np.zeros(env.action_space.shape)
            a[j] = offset / scale
            steps.append(rollout(env, lambda obs: a)[0].length)
        print(
            f"constant {1e3 * offset:.0f} mrad on joint ({', '.join(env.unwrapped.action_labels)}): steps {steps}",
            flush=True,
        )
    env.close()


if __name__ == "__main__":
    main()
