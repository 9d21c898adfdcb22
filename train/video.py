"""A video of a walk: a policy steps an env (ImpulsiveWalk-v0 by default), drawn at ``fps``.

    python -m train.video --policy expert --steps 8 --out walk.gif [--env-kwargs device=none]
    python -m train.video --run runs/<id> --steps 20 --out ppo.gif
    python -m train.video --env exo_envs/BrakeWalk-v0 --policy expert --steps 600 --out brake.gif

``--steps`` counts env steps: gait steps for the impulsive envs, control steps for BrakeWalk-v0.

Writes an animated GIF (Pillow); ``--out walk.mp4`` needs ``imageio`` with ffmpeg
(``pip install -e '.[bench]'`` brings imageio).
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym

from baselines.cli import OneLineParser, exit_on_error, number

from .common import parse_kv
from .media import frames_of_walk, write_video
from .policies import RunPolicy, add_policy_arguments, make_policy


@exit_on_error("python -m train.video")
def main(argv=None) -> int:
    ap = OneLineParser(prog="python -m train.video", description=__doc__.split("\n\n")[0])
    add_policy_arguments(ap)
    ap.add_argument("--steps", type=number(">= 1", whole=True), default=8)
    ap.add_argument("--fps", type=number("(0, 1000]"), default=30.0)
    ap.add_argument("--out", type=Path, default=Path("walk.gif"))
    args = ap.parse_args(argv)
    if args.run:
        policy = RunPolicy(args.run)
        env = policy.wrap(
            gym.make(policy.config["env_id"], **{**policy.config["env_kwargs"], **parse_kv(args.env_kwargs)})
        )
    else:
        env = gym.make(args.env, **parse_kv(args.env_kwargs))
        policy = make_policy(args.policy, env)
    frames = frames_of_walk(env, policy, args.steps, args.seed, args.fps)
    print(write_video(frames, args.out, args.fps), f"({len(frames)} frames)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
