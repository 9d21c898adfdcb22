"""The expert's feedback linearised at the simulated periodic state: a fast, smooth policy.

The expert walks ``warmup`` steps from the nominal state to the periodic pre-impact state s*
of the simulated gait (PyBullet's, slightly off the solver's); its action there, a*, is
differentiated by central differences in the pre-impact state s = (q1..q5, dq1..dq5) (the
stance foot kept at rest), and the policy is ``a = a* + K (s - s*)``. It costs one env step
per step (the expert replans a BVP: about 1 s), and shows how precise a learned feedback
must be (gains up to thousands of N m s per rad).
"""

from __future__ import annotations

import numpy as np

from .expert import BallisticExpert


def pre_impact_state(env) -> np.ndarray:
    e = env.unwrapped
    x, xdot = e.pre_impact_state
    return np.concatenate([x[:5], xdot[:5]])


class LinearizedExpert:
    """SB3-style policy ``predict(obs, deterministic=True) -> (action, None)``; ``K`` is in
    action units per rad (q) or per rad/s (dq)."""

    def __init__(self, env, warmup: int = 4, h: float = 1e-5, seed: int = 0):
        self.env = env.unwrapped
        if self.env.randomised_model:
            raise ValueError("the linear expert linearises one model's step: it needs the *_spread kwargs at 0")
        expert = BallisticExpert(env)
        obs, _ = env.reset(seed=seed)
        for _ in range(warmup):
            obs, _, terminated, truncated, _ = env.step(expert.predict(obs)[0])
            if terminated:
                raise RuntimeError("the expert fell during the warm-up: no periodic state to linearise at")
            if truncated:  # a short episode: linearise where it ended
                break
        self.s_star = pre_impact_state(env)
        self.a_star = expert.predict(obs)[0].astype(float)
        self.K = np.zeros((len(self.a_star), 10))
        for j in range(10):
            step = np.eye(10)[j] * h
            plus, minus = (self._expert_at(expert, self.s_star + sign * step) for sign in (1.0, -1.0))
            self.K[:, j] = (plus - minus) / (2 * h)
        self.env.place(self.s_star[:5], self.s_star[5:])

    def _expert_at(self, expert, s):
        self.env.place(s[:5], s[5:])
        return expert.predict(None)[0].astype(float)

    def predict(self, observation=None, state=None, episode_start=None, deterministic=True):
        a = self.a_star + self.K @ (pre_impact_state(self.env) - self.s_star)
        return np.clip(a, -1.0, 1.0), None
