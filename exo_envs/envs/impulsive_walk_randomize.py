"""Domain randomisation of ImpulsiveWalk-v0, every random draw in one place, each from the
env's own generator; off by default. Its kwargs are declared with ``randomises=`` in
:class:`~exo_envs.envs.impulsive_walk_config.ImpulsiveWalkConfig` (the registry evaluation
strips training noise by); the single env and the vector env both draw here.

- reset (``reset_noise_scale``, ``reset_noise_max``): the start rates times ``1 + s N(0, 1)``,
  s the scale or per episode U(scale, max);
- per step (``step_noise_scale``): likewise after every single support (an engine's noise);
- per episode, a drift added after every single support (an engine's systematic error, as
  PyBullet's): offsets of the five link angles and rates, N(0, ``step_bias_angle``) and N(0,
  ``step_bias_rate``), plus a given ``step_offset`` (an identified engine's) times U(1 - s,
  1 + s), s = ``step_offset_spread``;
- the episode's model (``payload_spread``, ``link_mass_spread``, ``step_length_spread`` on
  ``model_grid`` points): :meth:`ImpulsiveWalkConfig.model_draw`, its periodic gait re-solved
  once per model and process.
"""

from __future__ import annotations

import numpy as np


def reset_noise_level(c, rng: np.random.Generator) -> float:
    """This episode's relative noise on the start rates."""
    if c.reset_noise_max is None:
        return float(c.reset_noise_scale)
    return float(rng.uniform(c.reset_noise_scale, c.reset_noise_max))


def drifts(c) -> bool:
    """Whether the config's episodes drift after every single support."""
    return c.step_bias_angle > 0 or c.step_bias_rate > 0 or c.step_offset is not None


def episode_drift(c, rng: np.random.Generator) -> np.ndarray | None:
    """This episode's drift per step as a (10,) row (five angles, rad; five rates, rad/s), or
    None without one."""
    if not drifts(c):
        return None
    drift = np.zeros(10)
    if c.step_bias_angle > 0 or c.step_bias_rate > 0:
        drift[:5] = c.step_bias_angle * rng.standard_normal(5)
        drift[5:] = c.step_bias_rate * rng.standard_normal(5)
    if c.step_offset is not None:
        drift += rng.uniform(1 - c.step_offset_spread, 1 + c.step_offset_spread) * np.asarray(c.step_offset)
    return drift


def step_normals(c, generators) -> np.ndarray:
    """This step's N(0, 1) draws of the engine's noise, (n, 5): a row from each env's generator
    (zeros, and no draw, without ``step_noise_scale``)."""
    Z = np.zeros((len(generators), 5))
    if c.step_noise_scale > 0:
        for i, rng in enumerate(generators):
            Z[i] = rng.standard_normal(5)
    return Z
