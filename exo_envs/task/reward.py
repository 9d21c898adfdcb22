"""One reward composition for every env (ImpulsiveWalk-v0 and its vector twin, AssistWalk-v0,
BrakeWalk-v0, ExoWalk3D-v0): a table of terms, each a small function, and their weights.

    reward = -energy - penalty_weight * sum(violations) - penalty_weight * sum(target offsets)
             - fall_penalty * steps left unwalked (a fall only)

With ``step_cost_cap`` c set (below ``fall_penalty`` f), a step's cost (energy, violations and
target offsets together) counts at most c (the excess is given back as ``reward_cap``). Then
the remaining n steps walked cost at most c n, and a fall now at least f n > c n: from any
state, walking on returns more than falling (``tests/task/test_reward_bound.py``). The
torque-level envs (BrakeWalk-v0) pay an ``alive_bonus`` b for each step walked instead, b above c
and their bounded gains, so that every step walked has a positive reward.
ExoWalk3D-v0, whose step is a 10 ms control period, charges a fall once
(``fall_charges_steps_left=False``) and gives its progress, ZMP and roll terms as gains.

``violations`` are the graded violations of the paper's a-posteriori checks
(:func:`graded_violation`), ``target offsets`` how far the step lands from the task's
(:func:`dead_band`). Each term goes to ``info`` (:data:`TERMS`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from exo_envs.model.impulses import MARGIN_TOLERANCE

UNIT_SCALES = {
    "r1y > 0 (single support)": 1e-3,  # per kN of the least vertical reaction below 0
    "swing sole over the ground": 1e4,  # per 0.1 mm of the swing sole under the ground
    "ZMP inside the stance sole": 100.0,  # per cm of the ZMP outside the sole (Aoustin 2015)
    "step_length_off": 100.0,  # per cm beyond the step length's dead band
    "step_period_off": 100.0,  # per 10 ms beyond the period's
    "touchdown_height_off": 1e4,  # per 0.1 mm of the swing sole's height at touchdown
    "foot_angle_off": float(np.rad2deg(1.0)),  # per deg of the swing sole off the ground's slope (Aoustin 2015)
}
"""The unit of each graded check and target term of the single support, one table for the
reference steps and the compiled batches: a term counts ``scale x`` its shortfall (SI). The
double support's margins (43), (44) are graded in their own units (N s, m/s, rad/s; scale 1)."""

TERMS = ("reward_energy", "reward_penalty", "reward_target", "reward_cap", "reward_fall")
"""The ``info`` keys of the reward's terms; they sum to the reward."""
OFF_TASK_TERMS = ("reward_penalty", "reward_target")
"""The terms by which a step is off the paper's task (graded violations and target offsets, J):
what a report counts as ``off_task``."""


def graded_violation(margin, scale):
    """The violation of a check whose margin must be >= 0, in units of ``1 / scale`` (round-off
    up to ``MARGIN_TOLERANCE`` forgiven; a margin that is not finite is not graded). Batched
    over arrays; a float for floats."""
    m = np.asarray(margin, float)
    with np.errstate(invalid="ignore"):
        v = np.where(np.isfinite(m), scale * np.maximum(0.0, -m - MARGIN_TOLERANCE), 0.0)
    return float(v) if v.ndim == 0 else v


def violations(checks: dict[str, tuple[float, float]]) -> dict[str, float]:
    """:func:`graded_violation` of each check given as (margin, scale)."""
    return {name: graded_violation(v, scale) for name, (v, scale) in checks.items()}


def admissible(checks: dict[str, tuple[float, float]]) -> bool:
    """Every check's margin >= 0, round-off forgiven."""
    return all(v >= -MARGIN_TOLERANCE for v, _ in checks.values())


def dead_band(value, target, tolerance: float, scale: float):
    """``scale * max(0, |value - target| - tolerance)``: a target term with a dead band (batched
    over arrays; a float for floats)."""
    v = scale * np.maximum(0.0, np.abs(np.asarray(value, float) - target) - tolerance)
    return float(v) if v.ndim == 0 else v


@dataclass(frozen=True)
class RewardWeights:
    """The weights of the reward's terms (env kwargs of the same names)."""

    penalty_weight: float  # J per unit of graded violation or target offset
    fall_penalty: float  # J per step a fall leaves unwalked
    max_steps: int  # steps of an episode
    step_cost_cap: float | None = None  # J: a step's cost counts at most this (None: uncapped)
    alive_bonus: float = 0.0  # J per step walked (the torque-level envs'; term reward_alive if > 0)
    fall_charges_steps_left: bool = True  # False: a fall costs fall_penalty once (ExoWalk3D-v0's)
    term_weights: tuple[tuple[str, float], ...] = ()  # (name, multiplier of penalty_weight) of named terms

    @classmethod
    def of(cls, config) -> "RewardWeights":
        """The weights of an env config's fields of the same names (``alive_bonus`` 0 where it has none)."""
        cap = config.step_cost_cap
        return cls(float(config.penalty_weight), float(config.fall_penalty), int(config.max_steps),
                   None if cap is None else float(cap), float(getattr(config, "alive_bonus", 0.0)),
                   term_weights=tuple(getattr(config, "penalty_weights", None) or ()))  # fmt: skip

    def check_names(self, names) -> None:
        """A ``ValueError`` if ``term_weights`` names a term that is not among ``names`` (the
        env's checks and target terms)."""
        unknown = sorted({name for name, _ in self.term_weights} - set(names))
        if unknown:
            raise ValueError(f"penalty_weights names no term of this env: {unknown}; its terms: {', '.join(names)}")

    def multipliers(self, names) -> np.ndarray:
        """Each named term's multiplier of ``penalty_weight`` (1 where ``term_weights`` has none)."""
        given = dict(self.term_weights)
        return np.array([given.get(name, 1.0) for name in names])

    def __post_init__(self):
        bound = self.fall_penalty + self.alive_bonus
        if self.step_cost_cap is not None and not 0 < self.step_cost_cap < bound:
            raise ValueError(
                f"step_cost_cap must lie in (0, fall_penalty + alive_bonus = {bound:g} J), got {self.step_cost_cap!r}: "
                "a fall must cost more per step than walking at the cap"
            )


def compose_rewards(
    energy: np.ndarray,
    penalties: np.ndarray,
    target: np.ndarray,
    weights: RewardWeights,
    fell: np.ndarray,
    steps_walked,
    gains: dict[str, np.ndarray] | None = None,
    names: tuple[list[str], list[str]] | None = None,
) -> tuple[np.ndarray, dict[str, np.ndarray], np.ndarray]:
    """The rewards of one gait step of N envs (energy (n,), penalties (n, p), target (n, t), fell
    (n,), steps_walked scalar or (n,)), their terms (:data:`TERMS`, each (n,)) and whether each
    episode ends by it. A fall at step ``steps_walked`` is charged the steps it leaves
    unwalked, itself included, so that falling early never pays; a reward that is not finite
    (a blow-up) is replaced by the fall of the whole episode, all of it in ``reward_fall`` (the
    terms still sum to the reward). ``gains``: name -> (n,) J, each a term ``reward_<name>`` added
    as it is (the torque-level envs' progress, ExoWalk3D-v0's terms; not capped, so the caller
    bounds them); ``names``: the penalties' and the target's column names, by which
    ``weights.term_weights`` multiply their columns' weight; with
    ``weights.alive_bonus`` > 0, the term ``reward_alive``: that much for each step walked."""
    energy, fell = np.asarray(energy, float), np.asarray(fell, bool)
    if weights.term_weights and names is not None:  # per-term weights; without them the plain sums
        penalties = np.asarray(penalties, float) * weights.multipliers(names[0])
        target = np.asarray(target, float) * weights.multipliers(names[1])
    reward_penalty = -weights.penalty_weight * np.sum(penalties, axis=1)
    reward_target = -weights.penalty_weight * np.sum(target, axis=1)
    steps_left = weights.max_steps - np.asarray(steps_walked) + 1 if weights.fall_charges_steps_left else 1
    reward_fall = np.where(fell, -weights.fall_penalty * steps_left, 0.0)
    cost = energy - reward_penalty - reward_target
    reward_cap = np.zeros_like(cost)
    if weights.step_cost_cap is not None:  # the excess over the cap given back (a finite cost only)
        with np.errstate(invalid="ignore"):
            reward_cap = np.where(np.isfinite(cost), np.maximum(cost - weights.step_cost_cap, 0.0), 0.0)
    reward = -energy + reward_penalty + reward_target + reward_cap + reward_fall
    terms = dict(zip(TERMS, (-energy, reward_penalty, reward_target, reward_cap, reward_fall)))
    extra = {f"reward_{name}": np.asarray(g, float) for name, g in (gains or {}).items()}
    if weights.alive_bonus > 0:
        extra["reward_alive"] = np.where(fell, 0.0, weights.alive_bonus)
    for name, g in extra.items():
        reward = reward + g
        terms[name] = g
    blown = ~np.isfinite(reward)
    whole = weights.max_steps + 1 if weights.fall_charges_steps_left else 1
    reward = np.where(blown, -weights.fall_penalty * whole, reward)
    terms = {k: np.where(blown, reward if k == "reward_fall" else 0.0, v) for k, v in terms.items()}
    return reward, terms, fell | blown


def compose_named(energy, penalties: dict, target: dict, weights: RewardWeights, fell, steps_walked, gains=None):
    """:func:`compose_rewards` of terms given by name (each name -> (n,) array): the columns in
    the dicts' order, their names for ``weights.term_weights``."""
    n = len(np.atleast_1d(energy))
    return compose_rewards(
        energy,
        np.stack(list(penalties.values()), 1) if penalties else np.zeros((n, 0)),
        np.stack(list(target.values()), 1) if target else np.zeros((n, 0)),
        weights,
        fell,
        steps_walked,
        gains,
        (list(penalties), list(target)),
    )


def compose_reward(
    energy: float,
    penalties: dict[str, float],
    target: dict[str, float],
    weights: RewardWeights,
    fell: bool,
    steps_walked: int,
    gains: dict[str, float] | None = None,
) -> tuple[float, dict[str, float], bool]:
    """:func:`compose_rewards` of one env, its terms as floats."""
    one = lambda terms: {name: np.array([v], float) for name, v in (terms or {}).items()}  # noqa: E731
    reward, terms, ended = compose_named(
        np.array([energy], float), one(penalties), one(target), weights, np.array([fell]), steps_walked, one(gains)
    )
    return float(reward[0]), {k: float(v[0]) for k, v in terms.items()}, bool(ended[0])
