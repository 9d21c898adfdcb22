"""How precise must a policy's impulses be? The expert plus Gaussian action noise.

    python benchmarks/impulse_precision.py [--sigmas 0 0.01 0.03 0.1 0.3 1 3] [--seeds 5]
                                           [--steps 10] [--device passive] [--plot FILE.png]

For each noise level sigma (N m s, on every impulse the policy sets), the expert's action
plus N(0, sigma^2) walks ``--steps`` steps from the nominal state; printed: mean steps
walked before a fall and the mean W per walked step. This is the precision a learned policy
needs to reach before it can walk (PPO explores with such noise).
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

from baselines.expert import BallisticExpert
from exo_envs import IMPULSIVE_WALK as ID
from exo_envs.rollout import rollout


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sigmas", type=float, nargs="*", default=[0.0, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--device", default="passive")
    ap.add_argument("--plot", default=None)
    args = ap.parse_args()
    env = gym.make(ID, device=args.device, max_steps=args.steps)
    expert = BallisticExpert(env)
    scale = env.unwrapped.gait_step.impulse_scale
    walked_mean = []
    for sigma in args.sigmas:
        walked, W = [], []
        for seed in range(args.seeds):
            rng = np.random.default_rng(seed)

            def noisy(obs):
                return (expert.predict(obs)[0] + rng.normal(0.0, sigma / scale, env.action_space.shape)).astype(
                    np.float32
                )

            (episode,) = rollout(env, noisy, seed=seed)
            W += [info["W"] for info in episode.infos if info["event"] == "touchdown"]
            walked.append(sum(info["event"] == "touchdown" for info in episode.infos))
        walked_mean.append(np.mean(walked))
        print(
            f"sigma {sigma:5.2f} N m s: steps walked {np.mean(walked):5.1f} of {args.steps} "
            f"(per seed {walked}), W per walked step {np.mean(W) if W else np.nan:7.1f} J",
            flush=True,
        )
    if args.plot:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = Figure(figsize=(5, 3.2))
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        ax.semilogx(np.maximum(args.sigmas, 1e-3), walked_mean, marker="o")
        ax.set(
            xlabel="impulse noise sigma (N m s; 0 plotted at 1e-3)",
            ylabel=f"steps walked (of {args.steps})",
            title=f"expert + action noise, device {args.device}",
        )
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
