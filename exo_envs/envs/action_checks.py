"""The bad-input guarantee every env's step shares: a real, finite action of the space's
shape, as float64, clipped to [-1, 1] (and whether it had to be)."""

from __future__ import annotations

import numpy as np


def checked_action(action, space) -> tuple[np.ndarray, bool]:
    """(the action as float64, clipped to [-1, 1]; whether clipping changed it). Raises
    ``ValueError`` naming what was received for a wrong shape, a dtype that is not real (strings,
    complex numbers, objects) or a NaN / inf."""
    a = np.asarray(action)
    if a.dtype.kind not in "biuf":
        raise ValueError(f"action must be real numbers, got dtype {a.dtype} (shape {a.shape})")
    if a.shape != space.shape:
        raise ValueError(f"action must have shape {space.shape}, got shape {a.shape}")
    a = a.astype(np.float64)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"action contains NaN or inf: {a}")
    return np.clip(a, -1.0, 1.0), bool(np.any(np.abs(a) > 1.0))
