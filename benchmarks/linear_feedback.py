"""Is the expert's feedback smooth? Its linearisation at the env's periodic state, as a policy.

    python benchmarks/linear_feedback.py [--device passive] [--steps 20] [--warmup 4]

Printed: the gain matrix K of :class:`baselines.linear_expert.LinearizedExpert` (N m s per
rad or per rad/s), then per step of the linear policy (from the nominal start) the event, W and the distance to the
periodic state s*. A smooth policy that walks means PPO's task is learnable in principle;
the size of K says how precise it has to be.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

from baselines.linear_expert import LinearizedExpert, pre_impact_state
from exo_envs import IMPULSIVE_WALK as ID
from exo_envs.rollout import rollout


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--device", default="passive")
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--warmup", type=int, default=4)
    args = ap.parse_args()
    env = gym.make(ID, device=args.device, max_steps=args.steps + args.warmup)
    policy = LinearizedExpert(env, warmup=args.warmup)
    np.set_printoptions(precision=1, suppress=True, linewidth=140)
    print("K (N m s per rad for q1..q5, per rad/s for dq1..dq5); rows: actions", env.unwrapped.action_labels)
    print(policy.K * env.unwrapped.gait_step.impulse_scale)

    def show(k, env, info):
        print(
            f"step {len(shown) + 1:2d}: {info['event']:9s} W {info['W']:7.1f} J   |s - s*| "
            f"{np.abs(pre_impact_state(env) - policy.s_star).max():.1e}",
            flush=True,
        )
        shown.append(info)

    shown = []
    rollout(env, policy, on_step=show)  # from the nominal start: the transient to s*, then s*


if __name__ == "__main__":
    main()
