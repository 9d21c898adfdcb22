"""The analytic expert: the reference solver's impulses as a policy for ImpulsiveWalk-v0.

From the observed pre-impact state it replans the next ballistic step (the BVP of [AF17,
sec. 3.3] from the actual configuration, relabelled, to the nominal x(T) in the nominal
period) and returns the impulses of sub-phases 1 and 3 that minimise W_ds (eq. 33 or 41)
under (43)/(44) between the actual pre-impact velocity and that step's initial velocity. In
the velocity action mode it returns that step's start rates (offsets from the nominal ones)
with those impulses as the target. It reads the env through ``pre_impact_state`` and the
step object (``env.unwrapped.gait_step``).

With ``step_lengths`` it also places the foot: the replanned step may end at another step
length, tried in the given order, the first whose action lies in the env's action range
being taken. :data:`FOOT_PLACEMENT` is the order of the ``adaptive_expert`` baseline.
"""

from __future__ import annotations

import numpy as np

from exo_envs.gait.bvp import BallisticBVP
from exo_envs.model.coordinates import relabel_legs

from .ballistic.double_support import solve_double_support

FOOT_PLACEMENT = (1.0, 0.95, 0.9, 0.85, 0.8, 0.75, 1.05, 1.1)
"""Step lengths (fractions of the nominal) the adaptive expert tries, in order: shorter steps
first, as the capture of a forward push asks (measured under reset noise 0.03:
docs/training.md)."""


class BallisticExpert:
    """SB3-style policy: ``predict(obs, deterministic=True) -> (action, None)``."""

    def __init__(self, env, respect_friction: bool = False, step_lengths=(1.0,)):
        """``respect_friction``: keep every impulsive reaction in the env's friction cone.
        Off by default, as in the paper, whose optimum can need any coefficient: with the
        exoskeleton at L = 0.5 m, T = 0.5 s no impulses satisfy (43) and mu = 0.8 at once.
        ``step_lengths``: the replanned step's lengths, fractions of the nominal, tried in
        order (the first whose action is in range is taken; if none is, the first that
        replans). ``(1.0,)``: the nominal x(T) alone, the paper's replanning."""
        lengths = tuple(float(f) for f in step_lengths)
        if not lengths or not all(0.5 <= f <= 1.5 for f in lengths):
            raise ValueError(f"step_lengths must be fractions of the nominal step length in [0.5, 1.5], got {lengths}")
        self.env = env.unwrapped
        self.respect_friction = respect_friction
        self.step_lengths = lengths
        self.seeds = {}  # per gait step (model randomisation swaps it per episode): the continuation seed
        self.last_step_length = None  # the step length the last action aims at (m); None: the nominal start

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        step = self.env.gait_step
        if step not in self.seeds:
            self.seeds[step] = BallisticBVP(step.model, step.step_length, step.step_period).solve()
        friction = step.friction_coefficient if self.respect_friction else None
        x, xdot = self.env.pre_impact_state  # the observation's state, in full precision
        start = relabel_legs(x)  # the next step starts from this configuration, legs swapped
        chosen = None
        for f in self.step_lengths:
            length = f * step.step_length
            bvp = BallisticBVP(step.model, length, step.step_period, start=start[:5], shooting="compiled")
            motion = bvp.solve(warm_start=self.seeds[step])
            if not (motion.converged and motion.checks["swing_knee_bends_forward"].ok):
                continue  # cannot replan onto the human-like branch
            action = self._action(step, x, xdot, motion.initial_velocity, friction)
            in_range = np.abs(action).max() <= 1.0
            if chosen is None or in_range:
                chosen = action, length
            if in_range:
                break
        if chosen is None:  # no step replanned: aim at the nominal start velocity
            chosen = self._action(step, x, xdot, step.nominal.xdot_a, friction), None
        action, self.last_step_length = chosen
        return np.clip(action, -1.0, 1.0), None

    @staticmethod
    def _action(step, x, xdot, xdot_a, friction):
        """The unclipped action of the impulses to the step starting with ``xdot_a``; in the
        velocity mode its start rates (offsets from the nominal) ahead of them."""
        action, _ = optimal_action(step, x, xdot, xdot_a, friction, clip=False)
        if step.action_mode == "velocity":  # the same step: its start rates, its impulses as the target
            offset = np.linalg.lstsq(step.start_rate_basis, xdot_a[:5], rcond=None)[0] - step.nominal.start_rates
            action = np.concatenate([offset / step.velocity_scale, action])
        return action


def optimal_action(step, x, xdot, xdot_a, friction_coefficient=None, clip: bool = True):
    """The action of the impulses that take the pre-impact state (x, xdot) to the next step's
    initial velocity ``xdot_a`` at least cost (eqs. 21-29, 33/41 under 43/44), for the step
    object ``step`` (:class:`exo_envs.task.BallisticStep`); clipped to the action range unless
    ``clip`` is False."""
    problem = step.double_support_problem(xdot_a, x, xdot, friction_coefficient=friction_coefficient)
    sol = solve_double_support(problem, step.human_masks)
    return step.action_from_impulses(sol.impulses_minus, sol.impulses_plus, clip=clip), sol


def nominal_action(env) -> np.ndarray:
    """The action of the periodic gait: its optimal impulses at its own pre-impact state."""
    step = env.unwrapped.gait_step
    n = step.nominal
    return optimal_action(step, n.x, n.xdot_b, n.xdot_a)[0]
