"""The solver's expert for AssistWalk-v0: the optimal impulses of the periodic step (the
distribution and criterion of the env), open loop. On the exact engine its first step is
the solver's to round-off; with no feedback it walks as long as the unstable periodic step
lets round-off grow (measured in ``tests/envs/test_assist_walk.py``)."""

from __future__ import annotations

import numpy as np

from exo_envs.model.assist.double_support import IM, IP

from .solver import solve_assist


class AssistExpert:
    """``predict(obs) -> (action, None)`` with the nominal optimal action."""

    def __init__(self, env):
        step = env.unwrapped.gait_step
        self.solution = solve_assist(
            step.assisted_joints, step.criterion, step.params, step.step_length, step.step_period
        )
        self.action = step.action_from_impulses(self.solution.u[IM], self.solution.u[IP])
        if np.abs(self.action).max() > 1.0:
            raise ValueError(
                f"the optimal impulses exceed impulse_scale={step.impulse_scale} N m s "
                f"(largest {step.impulse_scale * np.abs(self.action).max():.1f}); raise it"
            )

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return self.action.copy(), None
