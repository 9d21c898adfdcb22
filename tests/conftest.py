"""Shared fixtures: solved nominal gaits are expensive, so each is solved once per session."""

import functools

import pytest

from baselines.ballistic.solver import solve_gait


@functools.lru_cache(maxsize=None)
def nominal_gait(device: str, step_length: float = 0.5, step_period: float = 0.5, inertia_reading: str = "text"):
    return solve_gait(step_length, step_period, device=device, inertia_reading=inertia_reading)


@pytest.fixture(params=["none", "passive"])
def gait(request):
    return nominal_gait(request.param)
