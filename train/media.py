"""Videos of a walk: a policy steps ImpulsiveWalk-v0, each single support drawn at ``fps``;
an animated GIF (Pillow) or, with ``imageio`` and ffmpeg, an MP4."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from gymnasium.wrappers import TimeLimit

from exo_envs.rollout import rollout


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
        images[0].save(
            path, save_all=True, append_images=images[1:], duration=np.diff(ends).astype(int).tolist(), loop=0
        )
    else:
        from exo_envs.optional import require

        require("imageio.v3").imwrite(path, np.stack(frames), fps=fps)
    return path
