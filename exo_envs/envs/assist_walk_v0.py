"""AssistWalk-v0: the biped in a wearable walking-assist device (Aoustin 2015) walks by
impulsive torques of its own joints and of the device's assisted joints at each
instantaneous double support; the single supports are ballistic (eqs. 7-8, Gamma = 0).

One env step is one gait step: the double support (sub-phases 1-3, eqs. 9-14) from the
action's impulses, then the next ballistic single support on the exact engine
(:class:`exo_envs.sim.assist.AssistEngine`) to the paper's step time T.

The periodic step is the paper's ballistic gait on ``branch``. Neither branch is physically
possible over the whole step (:func:`exo_envs.gait.checks.physically_possible`): the free swing
ankle dorsiflexes beyond its anatomical range, and on the straight branch the swing heel passes
21 mm under the ground. No reading of the paper's text gives a possible one (the readings
study in the docs' results).

Action space
    ``Box(-1, 1, (2 n_a,), float64)``: the impulses (``impulse_scale`` N m s per unit) of the
    n_a actuated joints, first sub-phase 1 (I^-, before the impact) then sub-phase 3 (I^+,
    after it). The actuated joints are the six human ones theta_1..theta_6 (stance ankle,
    knee, hip, swing hip, knee, ankle) and the device's of ``assisted_joints``
    (:data:`exo_envs.model.assist.double_support.DISTRIBUTIONS`); :attr:`action_labels`
    names them (the step object, ``env.unwrapped.gait_step``, :class:`exo_envs.task.AssistStep`,
    converts). float64: the ballistic step is a knife edge (see ImpulsiveWalk-v0).

Observation space
    ``Box(float32, (29,))``: the 13 absolute angles and 15 rates of the pre-impact state
    (paper coordinates, section 2.2: stance leg 1), and the step progress k / max_steps.

Reward
    ``-W^b`` (eq. 17, the human's energy; ``criterion="human"``) or ``-(W^b + W^ad)``
    (eq. 19; ``criterion="total"``), minus ``penalty_weight`` times the graded violations
    of the checks (``info["penalties"]``): the sign constraints of section 4 (N s, m/s),
    r_1y > 0 through the single support (kN), the swing sole under the ankle over the
    ground (0.1 mm), the ZMP inside the stance sole (cm); and of the task, both soles on
    the ground at T as in x(T): the swing sole's height (0.1 mm), its foot's angle (deg),
    the step length beyond ``step_length_tolerance`` (cm); the step lasts T by
    construction, so there is no period term. A fall pays ``fall_penalty`` J per step it
    leaves unwalked; ``penalty_weights`` multiplies one term's weight by its name. The
    composition is ImpulsiveWalk-v0's (:mod:`exo_envs.task.reward`).
    Terms: ``info["reward_energy"]``, ``["reward_penalty"]``, ``["reward_target"]``,
    ``["reward_cap"]``, ``["reward_fall"]``. With ``step_cost_cap`` c (< ``fall_penalty``) a
    step's cost counts at most c J, so walking on returns more than falling from any state.

Starting state
    The periodic step's pre-impact state, its rates times ``1 + reset_noise_scale N(0, 1)``
    and projected onto the constraints (stance foot and loops).

Episode end
    Terminated by a fall or a blow-up (``info["reason"]``); truncated after ``max_steps``.

Arguments
    {arguments}

    Made from :class:`AssistWalkConfig` (``env.unwrapped.config``); an unknown name is a
    ``TypeError``, a value out of range a ``ValueError`` naming the range.

Engines: ``"exact"`` (:class:`exo_envs.sim.assist.AssistEngine`, the BVP's own flow; the step
runs through the compiled kernel of :mod:`exo_envs.task.assist_batch`, as a batch of one, so
``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``'s envs equal it bit for
bit) and
``"pybullet"`` (:class:`exo_envs.sim.assist_world.AssistWorld`, the tree with its loops and
stance foot welded by ``createConstraint``; its first-order integration drifts:
``benchmarks/assist_agreement.py``). The ZMP check is the exact engine's only.

Version history
    v0: initial version.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from exo_envs.gait.assist import BRANCHES, DEFAULT_BRANCH
from exo_envs.model.assist import relabel_legs
from exo_envs.model.assist.double_support import DISTRIBUTIONS, IM, IP
from exo_envs.sim import SingleSupportEngine
from exo_envs.sim.assist import AssistEngine
from exo_envs.task import AssistStep, RewardWeights, admissible, compose_reward
from exo_envs.task.assist_batch import AssistStepBatch

from .action_checks import checked_action
from .config import (
    IMPULSE_SCALE,
    MAX_STEPS,
    OPTIONAL_POSITIVE,
    PYBULLET_TIME_STEP,
    STEP_PERIOD,
    TERM_WEIGHTS,
    WEIGHT,
    EnvConfig,
    arg,
)
from .lifecycle import Lifecycle
from .rendering import PolylineRenderer

CRITERIA = ("human", "total")


def _pybullet_engine(step: AssistStep, c):
    from exo_envs.sim.assist_world import AssistWorld  # PyBullet: the 'pybullet' extra

    return AssistWorld(step.tree, step.step_period, float(c.time_step))


ENGINES: dict[str, Callable[..., SingleSupportEngine]] = {
    "exact": lambda step, c: AssistEngine(step.tree, step.step_period),
    "pybullet": _pybullet_engine,
}
"""The engine registry: name -> factory(gait step, config) of the single support's engine."""


@dataclass(frozen=True)
class AssistWalkConfig(EnvConfig):
    """The kwargs of AssistWalk-v0 (all but ``render_mode``), checked."""

    ENV_NAME = "AssistWalk-v0"
    assisted_joints: str = arg("knees", "", "the distribution of the device's impulses", choices=tuple(DISTRIBUTIONS))
    criterion: str = arg("human", "", "'human': eq. (17); 'total': eq. (19)", choices=CRITERIA)
    step_length: float = arg(0.45, "m", "L of the periodic step", within="> 0")
    step_period: float = arg(0.5, "s", "T, the single support's duration", **STEP_PERIOD)
    max_steps: int = arg(20, "", "gait steps per episode", **MAX_STEPS)
    reset_noise_scale: float = arg(0.0, "", "relative noise on the start rates", within="[0, 1]", randomises="reset")
    impulse_scale: float = arg(
        60.0, "N m s", "impulse per action unit ((17)'s optimum needs 50-54 on the straight branch)", **IMPULSE_SCALE
    )
    penalty_weight: float = arg(100.0, "J", "per unit of graded violation", **WEIGHT)
    penalty_weights: tuple | None = arg(
        None, "", "None, or {check or target term: multiplier of penalty_weight}", **TERM_WEIGHTS
    )
    fall_penalty: float = arg(1000.0, "J", "per unwalked step", **WEIGHT)
    step_cost_cap: float | None = arg(
        None, "J", "None: uncapped; else a step's cost counts at most this (< fall_penalty)", **OPTIONAL_POSITIVE
    )
    step_length_tolerance: float = arg(0.01, "m", "dead band of the step-length term", within=">= 0")
    branch: str = arg(DEFAULT_BRANCH, "", "the periodic step's BVP branch (swing knee)", choices=tuple(BRANCHES))
    device_knee_flexion: float = arg(
        float(np.deg2rad(15.0)),
        "rad",
        "the device-leg reading (AssistParameters)",
        within="(0, 1.5707963267948966)",
        valid="in (0, pi/2) rad",
    )
    engine: str = arg("exact", "", "'exact' or 'pybullet' (the tree, welded loops)", choices=tuple(ENGINES))
    time_step: float = arg(5e-4, "s", "PyBullet's physics step", **PYBULLET_TIME_STEP)


class AssistWalkEnv(gym.Env):
    CONFIG = AssistWalkConfig  # its kwargs: ranges, units, randomisations
    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, render_mode: str | None = None, **kwargs):
        self.config = c = AssistWalkConfig.for_env(self, render_mode, **kwargs)
        self.render_mode, self.lifecycle = render_mode, Lifecycle(c.ENV_NAME)
        self.gait_step = step = AssistStep(c)
        self.engine = ENGINES[c.engine](step, c)
        # the compiled gait step (exact engine), a batch of one; None: the plain path
        self.batch = AssistStepBatch(step, self.engine, 1) if c.engine == "exact" else None
        self.max_steps = int(c.max_steps)
        self.reward_weights = RewardWeights.of(c)
        self.reward_weights.check_names(step.term_names)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (step.action_size,), np.float64)
        high = np.r_[np.full(13, np.pi), np.full(15, 50.0), 1.0].astype(np.float32)
        self.observation_space = gym.spaces.Box(-high, high, dtype=np.float32)
        self.obs_low, self.obs_high = self.observation_space.low, self.observation_space.high
        self.x = self.xdot = None
        self.k = 0

    @property
    def action_labels(self) -> list[str]:
        """A name for each action entry."""
        return self.gait_step.action_labels

    @property
    def pre_impact_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of x and xdot just before the next double support, in full precision (the
        observation is float32)."""
        return self.x.copy(), self.xdot.copy()

    # --- Gymnasium API -----------------------------------------------------------------------
    def reset(self, *, seed=None, options=None):
        self.lifecycle.reset()
        info = self.start_episode(seed)
        return self._observation(), info

    def start_episode(self, seed=None) -> dict:
        """:meth:`reset` without the observation (the vector env's call); its info."""
        super().reset(seed=seed)
        step, noise = self.gait_step, float(self.config.reset_noise_scale)
        x, xdot = step.nominal_x.copy(), step.nominal_xdot.copy()
        if noise > 0:  # back onto the stance foot's and the loops' constraints
            xdot = step.onto_constraints(x, xdot * (1 + noise * self.np_random.standard_normal(15)))
        self.x, self.xdot, self.k = x, xdot, 0
        return {}

    def step(self, action):
        self.lifecycle.step()
        a, clipped = checked_action(action, self.action_space)
        if self.batch is None:
            reward, terminated, info = self._reference_step(a)
        else:
            out = self.batch.run(self.x[None], self.xdot[None], a[None], self.k + 1, self.reward_weights)
            self.x, self.xdot = out.x[0].copy(), out.xdot[0].copy()
            reward, terminated, info = float(out.reward[0]), bool(out.terminated[0]), out.info(0)
        self.k += 1
        truncated = (not terminated) and self.k >= self.max_steps
        self.lifecycle.end(terminated, truncated)
        info["action_clipped"] = clipped
        return self._observation(), reward, terminated, truncated, info

    def _reference_step(self, a) -> tuple[float, bool, dict]:
        """The gait step by the plain twins (:class:`AssistStep` and the engine's
        single support): PyBullet's path."""
        step = self.gait_step
        problem, u = step.double_support(self.x, self.xdot, *step.impulses_from_action(a))
        ss = self.engine.single_support(relabel_legs(self.x), relabel_legs(problem.xdot_after))
        self.x, self.xdot = ss.x, ss.xdot
        out = step.outcome(problem, u, ss)
        reward, terms, terminated = compose_reward(
            out.cost, out.penalties, out.target, self.reward_weights, not out.touchdown, self.k + 1
        )
        info = {
            "W_b": out.W_b,
            "W_ad": out.W_ad,
            "W": out.W_b + out.W_ad,
            **terms,
            "penalties": {**out.penalties, **out.target},
            "checks": {name: v for name, (v, _) in out.checks.items()},
            "admissible": out.touchdown and admissible(out.checks),
            "event": ss.event,
            "reason": ss.reason,
            "step_length": ss.step_length,
            "impulses_minus": u[IM].copy(),
            "impulses_plus": u[IP].copy(),
        }
        return float(reward), terminated, info

    def close(self):
        self.engine.close()
        self.lifecycle.close()

    def _observation(self) -> np.ndarray:
        return observations(
            self.x[None], self.xdot[None], np.array([self.k]), self.max_steps, self.obs_low, self.obs_high
        )[0][0]

    def render(self):
        """``"rgb_array"``: the human legs (black) and the device legs (blue) at the current
        (pre-impact) state, the camera on the hip."""
        self.lifecycle.render()
        if self.render_mode != "rgb_array":
            return None
        if getattr(self, "_renderer", None) is None:
            self._renderer = PolylineRenderer(
                [dict(ls=ls, color=color, lw=lw) for ls in ("-", "--") for color, lw in (("k", 2), ("tab:blue", 3))]
                + [dict(color="k", lw=3)],
                ylim=(-0.1, 1.7),
            )
        tree = self.gait_step.tree
        pt = {n: tree.point(self.x, n) for n in tree.landmarks}
        lines = [
            np.array([pt[f"{side}_{n}"] for n in names] + ([pt["hip"]] if human else []))
            for side in ("stance", "swing")
            for human, names in (
                (True, ("toe", "heel", "ankle", "knee")),
                (False, ("ankle", "device_knee", "seat_joint")),
            )
        ]
        lines.append(np.array([pt["stance_seat_joint"], pt["head"]]))
        return self._renderer.frame(lines, float(pt["hip"][0]), f"step {self.k}")


def observations(X, XD, k, max_steps, low, high) -> tuple[np.ndarray, np.ndarray]:
    """The observations of N envs (angles, rates, k / max_steps; NaN read as 0, clipped to
    the space) and whether each was clipped."""
    obs = np.nan_to_num(np.column_stack([X[:, :13], XD, k / max_steps]).astype(np.float32), nan=0.0)
    inside = np.clip(obs, low, high)
    return inside, np.any(inside != obs, axis=1)


__doc__ = AssistWalkConfig.document(__doc__, "None or 'rgb_array'")
