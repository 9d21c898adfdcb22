"""Is the expert's feedback smooth? Its linearisation at the env's periodic state, as a policy.

    python benchmarks/linear_feedback.py [--device passive] [--steps 20] [--warmup 4]

The expert walks ``--warmup`` steps to the periodic state s* of the simulated gait; its action
there is differentiated by central differences in the pre-impact state (q1..q5, dq1..dq5,
the stance foot kept at rest), and the policy a = a* + K (s - s*) then walks on its own.
Printed: the gain matrix K (N m s per rad or per rad/s), and per step the event, W and the
distance to s*. A smooth policy that walks means PPO's task is learnable in principle; the
size of K says how precise it has to be.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import exo_envs  # noqa: F401
from baselines.expert import BallisticExpert


def pre_impact_state(env):
    e = env.unwrapped
    return np.concatenate([e.x[:5], e.xdot[:5]])


def set_pre_impact_state(env, x_star, s):
    """Put the env at pre-impact state ``s`` (hip velocity from the stance foot at rest)."""
    e = env.unwrapped
    x, xdot = x_star.copy(), np.zeros(7)
    x[:5], xdot[:5] = s[:5], s[5:]
    J1 = e.pin.ankle_jacobians(x)[0]
    xdot[5:] = -np.linalg.solve(J1[:, 5:], J1[:, :5] @ xdot[:5])
    e.x, e.xdot = x, xdot


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--device", default="passive")
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--warmup", type=int, default=4)
    ap.add_argument("--h", type=float, default=1e-5, help="finite-difference step (rad, rad/s)")
    args = ap.parse_args()
    env = gym.make("exo_envs/ImpulsiveWalk-v0", device=args.device, max_steps=args.steps + args.warmup)
    expert = BallisticExpert(env)
    obs, _ = env.reset(seed=0)
    for _ in range(args.warmup):
        obs, *_ = env.step(expert.predict(obs)[0])
    x_star, s_star = env.unwrapped.x.copy(), pre_impact_state(env)
    a_star = expert.predict(obs)[0].astype(float)
    K = np.zeros((len(a_star), 10))
    for j in range(10):
        e_j = np.eye(10)[j] * args.h
        actions = []
        for sign in (1, -1):
            set_pre_impact_state(env, x_star, s_star + sign * e_j)
            actions.append(expert.predict(obs)[0].astype(float))
        K[:, j] = (actions[0] - actions[1]) / (2 * args.h)
    set_pre_impact_state(env, x_star, s_star)
    scale = env.unwrapped.impulse_scale
    np.set_printoptions(precision=1, suppress=True, linewidth=140)
    print("K (N m s per rad for q1..q5, per rad/s for dq1..dq5); rows: actions", env.unwrapped.action_joints)
    print(K * scale)
    for k in range(args.steps):
        s = pre_impact_state(env)
        action = np.clip(a_star + K @ (s - s_star), -1.0, 1.0).astype(np.float32)
        obs, _, term, trunc, info = env.step(action)
        print(f"step {k + 1:2d}: {info['event']:9s} W {info['W']:7.1f} J   |s - s*| "
              f"{np.abs(pre_impact_state(env) - s_star).max():.1e}", flush=True)
        if term:
            break


if __name__ == "__main__":
    main()
