"""The solver's expert for AssistWalk-v0. From the observed pre-impact state it replans the
next ballistic step (section 3.1's BVP from the actual configuration, legs relabelled, to the
nominal x(T)'s angles in the period T, on the env's branch) and returns the impulses that
take the actual pre-impact rates to that step's initial rates at least cost ((17) or (19)
under the sign constraints of section 4), as Aoustin & Formalskii 2017's :class:`baselines.expert.BallisticExpert`
does. ``replan=False`` gives the open-loop expert: the periodic step's optimal impulses at
every step (it walks until the unstable step has amplified round-off)."""

from __future__ import annotations

import numpy as np

from exo_envs.gait.assist import AssistBVP
from exo_envs.model.assist import relabel_legs
from exo_envs.model.assist.double_support import IM, IP

from .solver import optimal_impulses, solve_assist

REPLAN_SCAN_POINTS = 64
"""Scan points of a replanned double support when SLSQP from the previous step's optimum
and the periodic step's ends infeasible (the problems of neighbouring steps are close)."""
REPLAN_LOCAL_STARTS = 1


class AssistExpert:
    """``predict(obs) -> (action, None)``: the replanned optimal impulses (or, with
    ``replan=False``, the nominal ones)."""

    def __init__(self, env, replan: bool = True):
        self.env = env.unwrapped
        step = self.step = self.env.gait_step
        self.solution = solve_assist(
            step.assisted_joints, step.criterion, step.params, step.step_length, step.step_period, branch=step.branch
        )
        self.action = self._checked(self.solution.u)
        self.replan = replan
        self.previous_u = self.solution.u
        if replan:  # the periodic step's Jacobian: the replanned BVPs' chord Newton
            bvp = AssistBVP(step.params, step.step_length, step.step_period)
            u = np.linalg.lstsq(bvp.N, step.motion.initial_velocity, rcond=None)[0]
            self.rate_jacobian = bvp.rate_jacobian(u)
        self.last_replan = None  # (converged, Newton iterations) of the last replanned step

    def _checked(self, u) -> np.ndarray:
        step = self.step
        action = step.action_from_impulses(u[IM], u[IP])
        if np.abs(action).max() > 1.0:
            raise ValueError(
                f"the optimal impulses exceed impulse_scale={step.impulse_scale} N m s "
                f"(largest {step.impulse_scale * np.abs(action).max():.1f}); raise it"
            )
        return action

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        if not self.replan:
            return self.action.copy(), None
        step = self.step
        x, xdot = self.env.pre_impact_state
        bvp = AssistBVP(step.params, step.step_length, step.step_period, start=relabel_legs(x))
        motion = bvp.solve(warm_start=step.motion, branch=step.branch, rate_jacobian=self.rate_jacobian)
        self.last_replan = (motion.converged, motion.iterations)
        # no replanned step on the branch: aim at the periodic step's start
        xdot_a = motion.initial_velocity if motion.converged else step.motion.initial_velocity
        problem = step.problem_at(x, xdot, relabel_legs(xdot_a))
        u, _, _ = optimal_impulses(
            problem,
            step.criterion,
            REPLAN_SCAN_POINTS,
            starts=[self.previous_u, self.solution.u],
            n_local_starts=REPLAN_LOCAL_STARTS,
            local_only=True,
        )
        self.previous_u = u
        return np.clip(step.action_from_impulses(u[IM], u[IP]), -1.0, 1.0), None
