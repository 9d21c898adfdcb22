"""The engine protocol: what an env asks of a simulator of the ballistic single support.

Every engine (``ExactEngine``, ``BipedWorld``, ``AssistEngine``, ``AssistWorld``) is built
for one model and step period, and answers one call with one :class:`SingleSupportResult`.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from .result import SingleSupportResult


@runtime_checkable
class SingleSupportEngine(Protocol):
    """A simulator of the single support (paper coordinates, stance = leg 1)."""

    def single_support(self, x: np.ndarray, xdot: np.ndarray, stance_leg: int = 1) -> SingleSupportResult:
        """From the state (x, xdot), the stance foot at rest on the ground, to touchdown, a
        fall, a blow-up or the engine's time limit. ``stance_leg`` says which physical leg
        is leg 1 (it matters to engines that hold the legs as bodies, such as PyBullet's)."""
        ...

    def close(self) -> None:
        """Free the engine's resources (a physics client); calling it twice is harmless."""
        ...


@runtime_checkable
class BatchedEngine(SingleSupportEngine, Protocol):
    """An engine that also runs many single supports in one batch (the native vector env)."""

    def single_support_batch(self, X: np.ndarray, XD: np.ndarray) -> list[SingleSupportResult]:
        """:meth:`single_support` of each row of (X, XD)."""
        ...
