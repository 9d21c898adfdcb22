"""The randomisation registry: every env kwarg that draws at random is declared in its config
(``arg(..., randomises=...)``), so evaluation strips it from a training's kwargs. With the
declared ones off, an episode does not depend on the seed, whatever any other kwarg is set to;
each declared one, set, makes it depend on the seed."""

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

from exo_envs import ENV_IDS, config_class

ON = {"reset_noise_max": 0.05, "model_grid": None, "step_offset": None, "push_interval": None}
"""Declared kwargs that draw only beside another (None: not tested alone), or need a value."""
PARTNERS = {"reset_noise_max": {"reset_noise_scale": 0.01}, "step_offset_spread": {"step_offset": (0.001,) * 10}}


def _episodes(env_id, kwargs, steps):
    """The observations and rewards of seeds 0 and 1's episodes under zero actions."""
    env, out = gym.make(env_id, **kwargs), []
    for seed in (0, 1):
        obs, _ = env.reset(seed=seed)
        out.append([obs])
        for _ in range(steps):
            obs, reward, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape))
            out[-1] += [obs, np.array([reward])]
            if terminated or truncated:
                break
    env.close()
    return out


def _same(a, b) -> bool:
    return len(a) == len(b) and all(np.array_equal(x, y, equal_nan=True) for x, y in zip(a, b))


def _variants(cls, f):
    """Values of field f other than its default that its config accepts."""
    d = f.default
    if f.metadata["choices"] is not None:
        if isinstance(d, tuple):
            candidates = [tuple(list(f.metadata["choices"])[:1])]
        else:
            candidates = [c for c in f.metadata["choices"] if c != d]
    elif isinstance(d, bool):
        candidates = [not d]
    elif isinstance(d, (int, float)) and not isinstance(d, bool):
        candidates = [d * 1.1, d * 0.9, d + 1, d + 0.1, d - 0.1] if d else [0.1, 1.0, 0.01, 1e4]
        candidates = [int(round(c)) if isinstance(d, int) else c for c in candidates]
    elif d is None and f.metadata["length"] is None:
        candidates = [1e4, 0.1, 1.0]
    else:
        return []
    valid = []
    for value in candidates:
        try:
            cls(**{f.name: value})
        except (ValueError, TypeError):
            continue
        valid.append(value)
    return valid


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_no_undeclared_kwarg_draws_at_random(env_id):
    cls = config_class(env_id)
    declared = cls.randomisations()
    assert all(declared.get(k, "reset") for k in ON), "ON names declared kwargs only"
    steps = 1 if env_id.endswith("ExoWalk3D-v0") else 2
    assert _same(*_episodes(env_id, {}, steps)), "the defaults draw"
    for f in dataclasses.fields(cls):
        if f.name in declared:
            continue
        for value in _variants(cls, f):
            kwargs = {f.name: value}
            try:
                a, b = _episodes(env_id, kwargs, steps)
            except ValueError:  # refused by the env with the other kwargs at their defaults
                continue
            assert _same(a, b), f"{f.name}={value!r} makes the episode depend on the seed: declare it (randomises=...)"
            break


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_each_declared_randomisation_draws(env_id):
    cls = config_class(env_id)
    steps = 1 if env_id.endswith("ExoWalk3D-v0") else 2
    for name in cls.randomisations():
        if name in ON and ON[name] is None:
            continue
        if name.startswith("push"):  # pushes of 5-10 N s every 0.2 s or so
            kwargs, steps = {"push_min": 5.0, "push_max": 10.0, "push_interval": 0.2, "duration": 1.0}, 40
        else:
            field = next(f for f in dataclasses.fields(cls) if f.name == name)
            kwargs = {**PARTNERS.get(name, {}), name: ON.get(name) or _variants(cls, field)[0]}
        assert not _same(*_episodes(env_id, kwargs, steps)), f"{kwargs} is declared a randomisation but draws nothing"
