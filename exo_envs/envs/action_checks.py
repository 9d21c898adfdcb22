"""The bad-input guarantee every env's step shares: a float64 action of the space's shape,
finite, clipped to [-1, 1] (and whether it had to be)."""

from __future__ import annotations

import numpy as np


def checked_action(action, space) -> tuple[np.ndarray, bool]:
    """(the action as float64, clipped to [-1, 1]; whether clipping changed it). Raises
    ``ValueError`` for a wrong shape or a NaN / inf."""
    a = np.asarray(action, dtype=np.float64).reshape(-1)
    if a.shape != space.shape:
        raise ValueError(f"action must have shape {space.shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"action contains NaN or inf: {a}")
    return np.clip(a, -1.0, 1.0), bool(np.any(np.abs(a) > 1.0))
