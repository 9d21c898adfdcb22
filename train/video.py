"""A video of a walk: a policy steps ImpulsiveWalk-v0, each single support drawn at ``fps``.

    python -m train.video --policy expert --steps 8 --out walk.gif [--env-kwargs device=none]
    python -m train.video --run runs/<id> --steps 20 --out ppo.gif

Writes an animated GIF (Pillow); ``--out walk.mp4`` needs ``imageio`` with ffmpeg
(``pip install -e '.[bench]'`` brings imageio).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import gymnasium as gym
from gymnasium.wrappers import TimeLimit
import numpy as np

from exo_envs.rollout import rollout

from .common import ENV_ID, parse_kv
from .evaluate import POLICIES, RunPolicy, make_policy


def frames_of_walk(env, policy, steps: int, seed: int = 0, fps: float = 30.0) -> list[np.ndarray]:
    """The frames of one episode's single supports at ``fps`` (simulated time), at most ``steps``
    gait steps."""
    frames = []

    def collect(k, env, info):
        frames.extend(env.unwrapped.step_frames(fps))

    rollout(TimeLimit(env, steps), policy, seed=seed, on_step=collect)
    return frames


def write_video(frames: list[np.ndarray], path: Path, fps: float) -> Path:
    if path.suffix == ".gif":
        from PIL import Image

        images = [Image.fromarray(f) for f in frames]
        # GIF delays are whole centiseconds: frame k lasts from round(k / fps) to round((k+1) / fps)
        # in 10 ms units, so the video keeps real time on average (30 fps: 30, 30, 40, ... ms)
        ends = np.round(np.arange(len(frames) + 1) * 100.0 / fps) * 10
        images[0].save(path, save_all=True, append_images=images[1:], duration=np.diff(ends).astype(int).tolist(),
                       loop=0)
    else:
        import imageio.v3 as iio

        iio.imwrite(path, np.stack(frames), fps=fps)
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m train.video", description=__doc__.split("\n\n")[0])
    who = ap.add_mutually_exclusive_group(required=True)
    who.add_argument("--run", type=Path)
    who.add_argument("--policy", choices=POLICIES)
    ap.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V")
    ap.add_argument("--steps", type=int, default=8)
    ap.add_argument("--fps", type=float, default=30.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("walk.gif"))
    args = ap.parse_args(argv)
    try:
        if args.run:
            policy = RunPolicy(args.run)
            env = policy.wrap(gym.make(policy.config["env_id"], **{**policy.config["env_kwargs"],
                                                                  **parse_kv(args.env_kwargs)}))
        else:
            env = gym.make(ENV_ID, **parse_kv(args.env_kwargs))
            policy = make_policy(args.policy, env)
    except (ValueError, TypeError) as exc:
        print(f"python -m train.video: error: {exc}", file=sys.stderr)
        return 2
    frames = frames_of_walk(env, policy, args.steps, args.seed, args.fps)
    print(write_video(frames, args.out, args.fps), f"({len(frames)} frames)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
