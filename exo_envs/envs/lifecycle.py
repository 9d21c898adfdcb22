"""The env lifecycle every env shares: ``reset`` starts an episode, ``step`` runs it until it
is terminated or truncated, ``close`` ends the env. Out of order, a clear ``RuntimeError``:
stepping before ``reset``, after the episode's end (a fall's penalty would otherwise be
charged again, with the wrong count of unwalked steps) or after ``close``."""

from __future__ import annotations

NEW, RUNNING, ENDED, CLOSED = "new", "running", "ended", "closed"


class Lifecycle:
    """The state of one env: new, running, ended or closed."""

    def __init__(self, env_name: str):
        self.env_name, self.state = env_name, NEW

    def reset(self) -> None:
        self._open("reset()")
        self.state = RUNNING

    def step(self) -> None:
        """Check that a step may run now."""
        self._open("step()")
        if self.state == NEW:
            raise RuntimeError(f"{self.env_name}: call reset() before step()")
        if self.state == ENDED:
            raise RuntimeError(f"{self.env_name}: the episode has ended (terminated or truncated); call reset()")

    def end(self, terminated: bool, truncated: bool) -> None:
        if terminated or truncated:
            self.state = ENDED

    def render(self) -> None:
        self._open("render()")
        if self.state == NEW:
            raise RuntimeError(f"{self.env_name}: call reset() before render()")

    def close(self) -> None:
        self.state = CLOSED

    def _open(self, call: str) -> None:
        if self.state == CLOSED:
            raise RuntimeError(f"{self.env_name}: {call} after close(); make a new env")
