"""Fixed-step explicit Runge-Kutta integration (Dormand-Prince 8(5,3) stages, used at a
fixed step). A fixed step keeps the discrete flow an analytic function of the initial
state, so complex-step derivatives through it are the exact discrete variational
equations; at 5 ms the global error of a step is about 2e-9 rad for the biped alone (its free
stance knee is an unstable mode that amplifies truncation errors) and 1e-12 rad with the
braked knee (``tests/baselines``)."""

from __future__ import annotations

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _dop

_STAGES = _dop.N_STAGES
_A = _dop.A[:_STAGES, :_STAGES]
_B = _dop.B
_C = _dop.C[:_STAGES]
TABLEAU = (_A, _B, _C)
"""Butcher tableau (A, b, c) of the 12 stages."""

MAX_STEP = 0.005
"""Default largest step (s)."""


def n_steps(duration: float, max_step: float = MAX_STEP) -> int:
    return max(1, int(np.ceil(duration / max_step - 1e-9)))


def integrate(rate, s0: np.ndarray, duration: float, steps: int, record: bool = False):
    """Integrate ds/dt = rate(t, s) from t = 0 over ``duration`` in ``steps`` equal steps.

    ``s0`` may carry leading batch axes and be complex. Returns the final state, or with
    ``record`` the times (steps + 1,) and states (steps + 1, ...) at the step points.
    """
    h = duration / steps
    s = np.asarray(s0)
    states = [s] if record else None
    for i in range(steps):
        t = i * h
        k = []
        for j in range(_STAGES):
            sj = s + h * sum(_A[j, l] * k[l] for l in range(j)) if j else s
            k.append(rate(t + _C[j] * h, sj))
        s = s + h * sum(_B[j] * k[j] for j in range(_STAGES))
        if record:
            states.append(s)
    if record:
        return np.linspace(0.0, duration, steps + 1), np.stack(states)
    return s


def hermite_resample(t, states, rates, t_new):
    """Cubic Hermite interpolation of a recorded trajectory (states and their rates)."""
    i = np.clip(np.searchsorted(t, t_new, side="right") - 1, 0, len(t) - 2)
    h = (t[i + 1] - t[i])[:, None]
    u = ((t_new - t[i]) / h[:, 0])[:, None]
    h00, h10 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u
    h01, h11 = -2 * u**3 + 3 * u**2, u**3 - u**2
    return h00 * states[i] + h10 * h * rates[i] + h01 * states[i + 1] + h11 * h * rates[i + 1]
