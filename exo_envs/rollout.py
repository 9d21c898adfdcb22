"""One rollout loop for every report, benchmark and video: reset with a seed, act, step, stop
at the episode's end."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable


@dataclass
class Episode:
    """One episode: each step's reward and info, and how it ended."""

    seed: int
    rewards: list[float] = field(default_factory=list)
    infos: list[dict] = field(default_factory=list)
    terminated: bool = False

    @property
    def length(self) -> int:
        return len(self.rewards)

    @property
    def survived(self) -> int:
        """Steps completed: a terminating step (a fall) does not count."""
        return self.length - int(self.terminated)


def act(policy, obs):
    """The deterministic action of an SB3-style policy (``predict(obs, deterministic=True) ->
    (action, state)``) or of a plain callable ``obs -> action``."""
    if hasattr(policy, "predict"):
        return policy.predict(obs, deterministic=True)[0]
    return policy(obs)


def rollout(
    env,
    policy,
    episodes: int = 1,
    seed: int = 0,
    on_step: Callable[[int, Any, dict], None] | None = None,
    on_episode: Callable[[Episode], None] | None = None,
) -> list[Episode]:
    """Run ``episodes`` episodes, episode k reset with ``seed + k``; ``on_step(k, env, info)`` is
    called after each step (e.g. to collect the step's trace or frames), ``on_episode(episode)``
    after each episode (e.g. to show progress)."""
    out = []
    for k in range(episodes):
        episode = Episode(seed + k)
        obs, _ = env.reset(seed=seed + k)
        while True:
            obs, reward, terminated, truncated, info = env.step(act(policy, obs))
            episode.rewards.append(float(reward))
            episode.infos.append(info)
            if on_step is not None:
                on_step(k, env, info)
            if terminated or truncated:
                episode.terminated = bool(terminated)
                break
        out.append(episode)
        if on_episode is not None:
            on_episode(episode)
    return out
