"""The kwargs of ImpulsiveWalk-v0 (:mod:`exo_envs.envs.impulsive_walk_v0`): its frozen,
validated config, the engine registry, the observation (its bounds, :func:`observations`) and
model randomisation's spreads."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from exo_envs.model.energy import JOINT_GROUPS
from exo_envs.model.impulses import ANKLE_IMPULSES
from exo_envs.model.parameters import DEVICES, INERTIA_READINGS
from exo_envs.sim import ExactEngine, SingleSupportEngine
from exo_envs.task import BallisticStep

from .config import (
    IMPULSE_SCALE,
    MAX_STEPS,
    NOISE_MAX,
    OPTIONAL_POSITIVE,
    PAYLOAD_MASS,
    PYBULLET_TIME_STEP,
    STEP_LENGTH,
    STEP_PERIOD,
    TERM_WEIGHTS,
    WEIGHT,
    EnvConfig,
    arg,
    spread,
)


def _exact_engine(step: BallisticStep, c) -> ExactEngine:
    return ExactEngine(step.model, step.step_period, c.max_step_time_factor * c.step_period, c.ground_tolerance)


def _pybullet_engine(step: BallisticStep, c):
    from exo_envs.sim.world import BipedWorld  # PyBullet: the 'pybullet' extra

    return BipedWorld(
        step.model,
        step.step_period,
        c.max_step_time_factor * c.step_period,
        time_step=c.time_step,
        ground_tolerance=c.ground_tolerance,
        record_every=4,
    )


ENGINES: dict[str, Callable[..., SingleSupportEngine]] = {"exact": _exact_engine, "pybullet": _pybullet_engine}
"""The engine registry: name -> factory(gait step, config) of the single support's engine."""
ACTION_MODES = ("impulses", "velocity")
OBS_MODES = ("absolute", "relative")

OBS_LOW = np.array([-np.pi] * 5 + [-50.0] * 5 + [-10.0, -10.0, 0.0, 0.0], np.float32)
OBS_HIGH = np.array([np.pi] * 5 + [50.0] * 5 + [10.0, 10.0, 1.0, 5.0], np.float32)


@dataclass(frozen=True)
class ImpulsiveWalkConfig(EnvConfig):
    """The kwargs of ImpulsiveWalk-v0 (all but ``render_mode``), checked."""

    ENV_NAME = "ImpulsiveWalk-v0"
    device: str = arg("passive", "", "'none', 'passive' (braked stance knee), 'actuated'", choices=DEVICES)
    assisted_joints: tuple = arg((), "", "subset of 'hip', 'knee', 'ankle' (actuated only)", choices=JOINT_GROUPS)
    payload_mass: float = arg(40.0, "kg", "on the trunk, 0.1 m above the hip", **PAYLOAD_MASS)
    link_mass_scale: float = arg(
        1.0, "", "every link's mass and moment times this (not the payload's)", within="[0.5, 2]"
    )
    step_length: float = arg(0.5, "m", "L of the task and of the start gait", **STEP_LENGTH)
    step_period: float = arg(0.5, "s", "T", **STEP_PERIOD)
    max_steps: int = arg(20, "", "gait steps per episode", **MAX_STEPS)
    reset_noise_scale: float = arg(0.0, "", "relative noise on the start rates", within="[0, 1]", randomises="reset")
    reset_noise_max: float | None = arg(
        None, "", "None, or per episode U(reset_noise_scale, this)", **NOISE_MAX, randomises="reset"
    )
    step_noise_scale: float = arg(
        0.0, "", "relative noise on the rates after each single support", within="[0, 0.1]", randomises="step"
    )
    step_bias_angle: float = arg(
        0.0, "rad", "sd of a per-episode drift of the angles per step", within="[0, 0.05]", randomises="step"
    )
    step_bias_rate: float = arg(
        0.0, "rad/s", "sd of a per-episode drift of the rates per step", within="[0, 0.5]", randomises="step"
    )
    step_offset: tuple | None = arg(
        None,
        "rad, rad/s",
        "a drift per step: q1..q5 then dq1..dq5",
        within="[-0.5, 0.5]",
        optional=True,
        length=10,
        randomises="step",
    )
    step_offset_spread: float = arg(
        0.0, "", "per episode step_offset x U(1 - s, 1 + s)", within="[0, 1]", randomises="step"
    )
    payload_spread: float = arg(
        0.0,
        "",
        "per episode payload_mass x (1 + s u), u on model_grid",
        **spread("payload_mass", 0, 200),
        randomises="model",
    )
    link_mass_spread: float = arg(
        0.0,
        "",
        "per episode link_mass_scale x (1 + s u), likewise",
        **spread("link_mass_scale", 0.5, 2),
        randomises="model",
    )
    step_length_spread: float = arg(
        0.0, "", "per episode step_length x (1 + s u), likewise", **spread("step_length", 0.3, 0.7), randomises="model"
    )
    model_grid: int = arg(
        5, "", "points u of [-1, 1] a spread draws from", within="[2, 21]", whole=True, randomises="model"
    )
    engine: str = arg("exact", "", "'exact' or 'pybullet'", choices=tuple(ENGINES))
    time_step: float = arg(5e-4, "s", "PyBullet's physics step", **PYBULLET_TIME_STEP)
    impulse_scale: float = arg(50.0, "N m s", "impulse per action unit", **IMPULSE_SCALE)
    friction_coefficient: float | None = arg(None, "", "None: no slip (paper); else a cone", **OPTIONAL_POSITIVE)
    penalty_weight: float = arg(100.0, "J", "per unit of graded violation", **WEIGHT)
    penalty_weights: tuple | None = arg(
        None, "", "None, or {check or target term: multiplier of penalty_weight}", **TERM_WEIGHTS
    )
    ground_tolerance: float = arg(1e-2, "m", "sole height of a straight swing leg's touchdown", within="(0, 0.1)")
    clearance_tolerance: float = arg(2e-3, "m", "how far the swing sole may dip (nominal 1.5)", within="[0, 0.1)")
    step_length_tolerance: float = arg(0.01, "m", "dead band of the step-length term", within=">= 0")
    step_period_tolerance: float = arg(0.02, "s", "dead band of the step-period term", within=">= 0")
    max_step_time_factor: float = arg(2.0, "", "a single support times out at this x T", within="(1, 10]")
    fall_penalty: float = arg(1000.0, "J", "per unwalked step", **WEIGHT)
    step_cost_cap: float | None = arg(
        None, "J", "None: uncapped; else a step's cost counts at most this (< fall_penalty)", **OPTIONAL_POSITIVE
    )
    inertia_reading: str = arg("text", "", "'text' or 'centroidal' (Table 1)", choices=INERTIA_READINGS)
    ankle_impulses: str = arg("cop", "", "'cop', 'sole' or 'free' (see actions)", choices=ANKLE_IMPULSES)
    action_mode: str = arg("impulses", "", "'impulses' or 'velocity'", choices=ACTION_MODES)
    velocity_scale: float = arg(
        0.5, "rad/s", "per action unit (velocity mode; 200: the blow-up rate)", within="(0, 200]"
    )
    obs_mode: str = arg("absolute", "", "'absolute' or 'relative'", choices=OBS_MODES)
    relative_obs_scale: float = arg(100.0, "", "gain of the relative observations", within="(0, 1e6]")
    project_impulses: bool = arg(False, "", "the nearest impulses that meet (43), (44)", choices=(False, True))
    observe_model: bool = arg(False, "", "append the model's parameters to the observation", choices=(False, True))

    def __post_init__(self):
        super().__post_init__()
        if self.assisted_joints and self.device != "actuated":
            raise ValueError("assisted_joints needs device='actuated'")
        if self.engine != "exact" and any(getattr(self, f) for f in MODEL_SPREADS.values()):
            raise ValueError("model randomisation (the *_spread kwargs) needs engine='exact'")

    def model_draw(self, rng: np.random.Generator) -> tuple[int, ...]:
        """Model randomisation's draw: for each spread that is on, the index of its u among
        ``model_grid`` points of [-1, 1] (:meth:`model_variant` of it)."""
        return tuple(int(rng.integers(self.model_grid)) for s in MODEL_SPREADS.values() if getattr(self, s) > 0)

    def model_variant(self, draw: tuple[int, ...]) -> ImpulsiveWalkConfig:
        """This config with the payload, the link masses and the step length each at value x
        (1 + spread u), u the drawn point of [-1, 1] (so a few gaits, each solved once, serve
        every episode), spreads off."""
        u = np.linspace(-1.0, 1.0, self.model_grid)
        on = [(name, s) for name, s in MODEL_SPREADS.items() if getattr(self, s) > 0]
        drawn = {name: float(getattr(self, name) * (1 + getattr(self, s) * u[k])) for (name, s), k in zip(on, draw)}
        return dataclasses.replace(self, **drawn, **{s: 0.0 for s in MODEL_SPREADS.values()})


MODEL_SPREADS = {
    "payload_mass": "payload_spread",
    "link_mass_scale": "link_mass_spread",
    "step_length": "step_length_spread",
}
"""The model parameters that model randomisation draws, and the kwarg of each one's spread."""

MODEL_LOW, MODEL_HIGH = -1.0, 4.0
"""Bounds of ``observe_model``'s entries, value / default - 1 (payload 0-200 kg: -1 to 4)."""


def compiled_path(config: ImpulsiveWalkConfig) -> bool:
    """Whether a config steps through the compiled gait step (:mod:`exo_envs.task.batch`): the
    exact engine without ``project_impulses`` (its QP is the reference path's)."""
    return config.engine == "exact" and not config.project_impulses


def observation_bounds(c: ImpulsiveWalkConfig) -> tuple[np.ndarray, np.ndarray]:
    """The observation space's bounds (float32) for the config's ``obs_mode`` and ``observe_model``."""
    low, high = (OBS_LOW, OBS_HIGH) if c.obs_mode == "absolute" else (np.full(13, -1e3), np.full(13, 1e3))
    n_model = len(MODEL_SPREADS) if c.observe_model else 0
    return (
        np.r_[low, np.full(n_model, MODEL_LOW)].astype(np.float32),
        np.r_[high, np.full(n_model, MODEL_HIGH)].astype(np.float32),
    )


def model_observation(c: ImpulsiveWalkConfig) -> np.ndarray:
    """``observe_model``'s entries: each of the model's parameters (:data:`MODEL_SPREADS`) over
    its default, minus 1."""
    defaults = ImpulsiveWalkConfig.__dataclass_fields__
    return np.array([float(getattr(c, name)) / defaults[name].default - 1.0 for name in MODEL_SPREADS])


def observations(c, X, XD, K, last_duration, reference, model_observation, low, high):
    """The observations of N envs (:mod:`exo_envs.envs.impulsive_walk_v0`'s docstring) as float32 (n, size), clipped to
    [low, high], and whether each had to be (or was not finite)."""
    state = np.concatenate([X[:, :5], XD[:, :5], XD[:, 5:7]], axis=1)
    period = c.step_period
    if c.obs_mode == "absolute":
        obs = np.concatenate([state, (K / c.max_steps)[:, None], (last_duration / period)[:, None]], axis=1)
    else:
        obs = np.concatenate(
            [float(c.relative_obs_scale) * (state - reference), (last_duration / period - 1.0)[:, None]], 1
        )
    if c.observe_model:
        obs = np.concatenate([obs, model_observation], axis=1)
    obs = obs.astype(np.float32)
    clipped = np.any(obs < low, axis=1) | np.any(obs > high, axis=1) | ~np.all(np.isfinite(obs), axis=1)
    obs = np.clip(np.nan_to_num(obs, nan=0.0, posinf=high.max(), neginf=low.min()), low, high)
    return obs, clipped
