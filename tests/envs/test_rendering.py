"""The fast (blitting) frames against their plain twin, a full redraw of the same artists."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from exo_envs import ASSIST_WALK, IMPULSIVE_WALK
from exo_envs.envs.rendering import PolylineRenderer
from exo_envs.model.geometry import STICK_FIGURE_STYLES, stick_figure_lines


def test_blit_frames_equal_full_redraws():
    env = gym.make(IMPULSIVE_WALK, action_mode="velocity")  # action 0: the nominal gait's step
    env.reset(seed=0)
    env.step(np.zeros(env.action_space.shape, np.float32))
    trace = env.unwrapped.last_trace["x"]
    styles = [dict(lw=2, **s) for s in STICK_FIGURE_STYLES]
    fast, plain = PolylineRenderer(styles, blit=True), PolylineRenderer(styles, blit=False)
    for x in trace[:: max(1, len(trace) // 5)]:
        a = fast.frame(stick_figure_lines(env.unwrapped.gait_step.model, x), float(x[5]), "caption")
        b = plain.frame(stick_figure_lines(env.unwrapped.gait_step.model, x), float(x[5]), "caption")
        assert a.shape == b.shape == (320, 320, 3)
        assert np.mean(np.abs(a.astype(int) - b.astype(int))) < 0.5  # grey levels, over all pixels
        assert (a < 250).any(axis=-1).sum() > 500  # the figure is drawn, not a blank frame


@pytest.mark.parametrize("env_id", [IMPULSIVE_WALK, ASSIST_WALK])
def test_camera_follows_the_hip(env_id):
    """Two frames of the same figure shifted by a ground mark's spacing are the same picture."""
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    e = env.unwrapped
    first = env.render()
    e.x = e.x.copy()
    if env_id == IMPULSIVE_WALK:
        e.x[5] += 0.25
    else:
        e.x[13] += 0.25  # the hip's x (COORDINATES)
    moved = env.render()
    assert np.mean(np.any(first != moved, axis=-1)) < 1e-4  # a few pixels of round-off at most
