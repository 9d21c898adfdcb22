"""How hard is the velocity action mode to learn? The feedback it needs, and a linear policy.

    python benchmarks/velocity_feedback.py [--devices passive none] [--steps 20]

In ``action_mode="velocity"`` the action sets the next step's start rates u; the rates that
return to the periodic gait, u*(q0), solve the BVP from the touchdown configuration q0 and
depend on q0 alone (the impulses absorb the pre-impact velocity). Printed per device: the
gain G = du*/dq0 at the periodic gait (rad/s per rad, central differences of the compiled
BVP) and its largest singular value, then a linear policy u = u_nom + G (q0 - q0_nom) with
zero impulse targets (the least-norm impulses) walking ``--steps`` steps: steps walked,
mean W, the largest distance of q0 from the gait. A linear policy of moderate gain that
walks means PPO's task in this mode is a smooth, low-gain feedback.

Then how precise that feedback must be: the sensitivity M = dq0(T)/du of the next
touchdown configuration to the start rates (its singular values, rad per rad/s), and the
linear policy with Gaussian noise of ``--noise`` rad/s on its start rates (what a policy's
imprecision or PPO's exploration adds): steps walked in 5 episodes each.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

from exo_envs import IMPULSIVE_WALK as ID
from exo_envs.gait.bvp import BallisticBVP
from exo_envs.model.coordinates import relabel_legs
from exo_envs.rollout import rollout


def start_rates(env, q0: np.ndarray) -> np.ndarray:
    step = env.unwrapped.gait_step
    bvp = BallisticBVP(step.model, step.step_length, step.step_period, start=q0, shooting="compiled")
    u0 = np.linalg.lstsq(bvp.S, step.nominal.xdot_a[:5], rcond=None)[0]
    u, norm, _ = bvp.newton(u0)
    if norm > 1e-8:
        raise RuntimeError(f"BVP did not converge from q0 (residual {norm:.1e})")
    return u


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--devices", nargs="*", default=["passive", "none"])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--h", type=float, default=1e-8, help="finite-difference step (rad)")
    ap.add_argument(
        "--noise",
        type=float,
        nargs="*",
        default=[5e-7, 5e-6, 5e-5, 5e-4, 2.5e-3],
        help="start-rate noise levels (rad/s); 2.5e-3 is PPO's exploration at the scratch preset",
    )
    args = ap.parse_args()
    np.set_printoptions(precision=2, suppress=True, linewidth=140)
    for device in args.devices:
        env = gym.make(ID, device=device, action_mode="velocity", max_steps=args.steps)
        e, step = env.unwrapped, env.unwrapped.gait_step
        q_nom = relabel_legs(step.nominal.x)[:5]
        G = np.stack(
            [(start_rates(env, q_nom + d) - start_rates(env, q_nom - d)) / (2 * args.h) for d in np.eye(5) * args.h],
            axis=1,
        )
        print(f"{device}: G = du*/dq0 (rad/s per rad), largest singular value {np.linalg.svd(G)[1][0]:.1f}")
        print(G)
        n_u, worst = step.start_rate_basis.shape[1], [0.0]

        def linear_policy(obs, noise=0.0, rng=None):
            q0 = relabel_legs(e.pre_impact_state[0])[:5]
            a = np.zeros(e.action_space.shape)
            a[:n_u] = G @ (q0 - q_nom) / step.velocity_scale
            if noise:
                a[:n_u] += noise * rng.standard_normal(n_u) / step.velocity_scale
            worst[0] = max(worst[0], float(np.abs(q0 - q_nom).max()))
            return a

        (episode,) = rollout(env, linear_policy)
        print(
            f"  linear policy, least-norm impulses: walked {episode.survived}/{args.steps}, "
            f"mean W {np.mean([info['W'] for info in episode.infos]):.1f} J, max |q0 - q0_nom| {worst[0]:.1e} rad",
            flush=True,
        )
        print(f"  M = dq0(T)/du, singular values (rad per rad/s): {touchdown_sensitivity(env, args.h)}")
        for noise in args.noise:
            rng = np.random.default_rng(0)
            walked = [ep.survived for ep in rollout(env, lambda obs: linear_policy(obs, noise, rng), episodes=5)]
            print(f"  + {noise:.1e} rad/s of start-rate noise: walked {walked} of {args.steps}", flush=True)
        env.close()


def touchdown_sensitivity(env, h: float) -> np.ndarray:
    """Singular values of dq0(T)/du at the periodic gait: how one step of the ballistic flow
    amplifies an error of the start rates u into the next touchdown configuration."""
    e, step = env.unwrapped, env.unwrapped.gait_step

    def q0_after(du):
        env.reset(seed=0)
        env.step(np.r_[du / step.velocity_scale, np.zeros(env.action_space.shape[0] - len(du))])
        return relabel_legs(e.pre_impact_state[0])[:5]

    n_u = step.start_rate_basis.shape[1]
    M = np.stack([(q0_after(d) - q0_after(-d)) / (2 * h) for d in np.eye(n_u) * h], axis=1)
    return np.linalg.svd(M)[1]


if __name__ == "__main__":
    main()
