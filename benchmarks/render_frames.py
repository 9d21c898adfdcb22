"""Frame time of ImpulsiveWalk-v0's pictures: the Agg renderer's fast path (blitting) and its
plain twin (a full redraw), against PyBullet's own camera (TinyRenderer, DIRECT mode) drawing
the same stick figure as capsules, all at 320 x 320 pixels over one simulated step.

    python benchmarks/render_frames.py [--frames 200]

Prints ms per frame and each one's speed as a ratio to the full redraw, measured in the same
run. The env keeps the fastest at an equal picture (docs/training.md, videos).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

from exo_envs import IMPULSIVE_WALK as ID
from exo_envs.envs.rendering import VIEW_WIDTH, PolylineRenderer
from exo_envs.model.geometry import STICK_FIGURE_STYLES, stick_figure_lines
from exo_envs.sim.bullet import quiet

with quiet(2):  # PyBullet's banner
    import pybullet as p
    from pybullet_utils import bullet_client

SIZE = 320
CAPSULE_RADIUS = 0.012


class TinyRendererFigure:
    """The stick figure as one capsule per segment (the links are rigid: each capsule keeps the
    length of its segment) in a PyBullet scene with a ground plane."""

    def __init__(self, lengths: list[float]):
        with quiet(1):
            self.client = bullet_client.BulletClient(connection_mode=p.DIRECT)
        c = self.client
        ground = c.createVisualShape(p.GEOM_BOX, halfExtents=[50, 0.5, 0.005], rgbaColor=[0.6, 0.6, 0.6, 1])
        c.createMultiBody(baseVisualShapeIndex=ground, basePosition=[0, 0, -0.005])
        self.bodies = []
        for length in lengths:
            shape = c.createVisualShape(
                p.GEOM_CAPSULE, radius=CAPSULE_RADIUS, length=max(length, 1e-3), rgbaColor=[0.1, 0.3, 0.8, 1]
            )
            self.bodies.append(c.createMultiBody(baseVisualShapeIndex=shape))
        self.projection = c.computeProjectionMatrixFOV(fov=40, aspect=1.0, nearVal=0.1, farVal=10.0)

    def frame(self, polylines, center_x: float) -> np.ndarray:
        c = self.client
        segments = [(a, b) for line in polylines for a, b in zip(line[:-1], line[1:])]
        for body, (a, b) in zip(self.bodies, segments):
            d, mid = b - a, 0.5 * (a + b)
            pitch = np.arctan2(d[0], d[1])  # the capsule's axis (z) turned about y onto the segment
            c.resetBasePositionAndOrientation(body, [mid[0], 0.0, mid[1]], c.getQuaternionFromEuler([0.0, pitch, 0.0]))
        view = c.computeViewMatrix([center_x, -VIEW_WIDTH * 1.4, 0.9], [center_x, 0.0, 0.9], [0, 0, 1])
        _, _, rgba, _, _ = c.getCameraImage(SIZE, SIZE, view, self.projection, renderer=p.ER_TINY_RENDERER)
        return np.asarray(rgba, np.uint8).reshape(SIZE, SIZE, 4)[..., :3]


def per_frame(draw, states) -> float:
    draw(states[0])  # warm up
    t0 = time.perf_counter()
    for x in states:
        draw(x)
    return (time.perf_counter() - t0) / len(states)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=200)
    args = ap.parse_args()
    env = gym.make(ID, action_mode="velocity")
    env.reset(seed=0)
    env.step(np.zeros(env.action_space.shape, np.float32))
    model, trace = env.unwrapped.gait_step.model, env.unwrapped.last_trace["x"]
    states = trace[np.linspace(0, len(trace) - 1, args.frames).astype(int)]
    styles = [dict(lw=2, **s) for s in STICK_FIGURE_STYLES]
    fast, plain = PolylineRenderer(styles, size=SIZE), PolylineRenderer(styles, size=SIZE, blit=False)
    tiny = TinyRendererFigure(
        [
            float(np.hypot(*(b - a)))
            for line in stick_figure_lines(model, states[0])
            for a, b in zip(line[:-1], line[1:])
        ]
    )
    times = {
        "Agg, full redraw (plain twin)": per_frame(lambda x: plain.frame(stick_figure_lines(model, x), x[5]), states),
        "Agg, blitting (the env's)": per_frame(lambda x: fast.frame(stick_figure_lines(model, x), x[5]), states),
        "PyBullet TinyRenderer": per_frame(lambda x: tiny.frame(stick_figure_lines(model, x), x[5]), states),
    }
    base = times["Agg, full redraw (plain twin)"]
    print(f"{args.frames} frames of {SIZE} x {SIZE} pixels over one simulated step")
    for name, t in times.items():
        print(f"  {name:32s} {1e3 * t:7.2f} ms per frame   x{base / t:6.1f} vs the full redraw")


if __name__ == "__main__":
    main()
