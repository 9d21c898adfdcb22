"""Aoustin 2015's single support (eqs. 7-8 with Gamma = 0) and its fixed-step Dormand-Prince 8
step, compiled with numba: the fast twin of :meth:`exo_envs.gait.assist_single_support.AssistSingleSupport.rate`
on the same tree coefficients (``tests/model/test_assist.py`` checks the rate to 1e-12 and a
whole step's flow against the plain twin). The dynamics are analytic, so a complex state
gives complex-step derivatives: :func:`flow_batch` is the BVP's compiled shooting.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from exo_envs.model.assist import AssistTree
from exo_envs.model.assist.compiled import (
    TreeArrays,
    directions,
    foot_rows_into,
    inertia_into,
    loop_rows_into,
    transpose_constraints,
)
from exo_envs.model.assist.parameters import Q6
from exo_envs.model.linear_equations import solve_pivoted

from .integrate import TABLEAU

TABLEAU_A, TABLEAU_B = (np.ascontiguousarray(a, dtype=np.float64) for a in TABLEAU[:2])


class CompiledAssist:
    """The tree's coefficients packed for the compiled rate
    (:class:`~exo_envs.model.assist.compiled.TreeArrays`)."""

    def __init__(self, tree: AssistTree):
        self.arrays = TreeArrays.of(tree)
        self.args = self.arrays.rate_args

    def rate(self, s: np.ndarray) -> np.ndarray:
        out = np.empty(30)
        if not rate_into(np.asarray(s, np.float64), *self.args, out, np.empty(9)):
            out[:] = np.nan
        return out

    def step(self, s: np.ndarray, h: float) -> np.ndarray:
        """One DOP853 step of size h (NaN on a singular KKT matrix)."""
        return step_into(np.asarray(s, np.float64), h, TABLEAU_A, TABLEAU_B, *self.args, np.empty(30), np.empty(9))

    def flow(self, S0: np.ndarray, duration: float, steps: int) -> np.ndarray:
        """Each row of S0 (real or complex, (n, 30)) after ``steps`` fixed steps over
        ``duration``: :func:`exo_envs.gait.integrate.integrate`'s end state; NaN rows where
        the dynamics turn singular."""
        S0 = np.ascontiguousarray(S0)
        if S0.dtype != np.complex128:
            S0 = S0.astype(np.float64)
        return _flow_batch(S0, duration / steps, steps, TABLEAU_A, TABLEAU_B, *self.args)

    def trajectory(self, s0: np.ndarray, duration: float, steps: int) -> np.ndarray:
        """The real states (steps + 1, 30) at the grid points from s0 (NaN after a
        singular KKT matrix): ``integrate(..., record=True)``'s states."""
        return _trajectory(np.asarray(s0, np.float64), duration / steps, steps, TABLEAU_A, TABLEAU_B, *self.args)


@nb.njit(cache=True)
def rate_into(s, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g, out, lam):
    """ds/dt of (x, xdot) into ``out`` and lambda = (r_1, m_1z, f_c1, f_c2) into ``lam``: the
    KKT solve [A, -C^T; C, 0] of eqs. (7)-(8). False if singular."""
    q, w = s[:13], s[15:28]
    dt = s.dtype  # real, or complex for complex-step derivatives
    e, f = np.empty((13, 2), dtype=dt), np.empty((13, 2), dtype=dt)
    directions(q, e, f)
    K = np.zeros((24, 24), dtype=dt)
    rhs = np.zeros(24, dtype=dt)
    J, dr = np.empty((2, 15), dtype=dt), np.empty(2, dtype=dt)
    inertia_into(Uc, Vc, m, rot, g, e, f, w, K, rhs, J, dr)
    foot_rows_into(Us, Vs, Q6, e, f, w, K, rhs, 15, J, dr)
    loop_rows_into(Ul, Vl, e, f, w, K, rhs, 18, J, dr)
    transpose_constraints(K, 9)
    if not solve_pivoted(K, rhs, 24):
        return False
    for i in range(15):
        out[i] = s[15 + i]
        out[15 + i] = rhs[i]
    for i in range(9):
        lam[i] = rhs[15 + i]
    return True


@nb.njit(cache=True)
def step_into(s, h, A, B, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g, out, lam):
    """One DOP853 step of size h from s into ``out`` (NaN on a singular KKT matrix); the
    multipliers at s (the first stage's) into ``lam``."""
    dt = s.dtype
    k = np.empty((len(B), 30), dtype=dt)
    sj = np.empty(30, dtype=dt)
    stage_lam = np.empty(9, dtype=dt)
    for j in range(len(B)):
        for i in range(30):
            acc = 0.0 * s[i]
            for l in range(j):
                acc += A[j, l] * k[l, i]
            sj[i] = s[i] + h * acc
        if not rate_into(sj, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g, k[j], lam if j == 0 else stage_lam):
            out[:] = np.nan
            return out
    for i in range(30):
        acc = 0.0 * s[i]
        for j in range(len(B)):
            acc += B[j] * k[j, i]
        out[i] = s[i] + h * acc
    return out


@nb.njit(cache=True)
def _flow(s0, h, steps, A, B, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g):
    s, nxt, lam = s0.copy(), np.empty_like(s0), np.empty(9, dtype=s0.dtype)
    for _ in range(steps):
        step_into(s, h, A, B, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g, nxt, lam)
        s, nxt = nxt, s
        if not np.isfinite(s[0]):
            break
    return s


@nb.njit(cache=True, parallel=True)
def _flow_batch(S0, h, steps, A, B, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g):
    out = np.empty_like(S0)
    for r in nb.prange(S0.shape[0]):
        out[r] = _flow(S0[r], h, steps, A, B, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g)
    return out


@nb.njit(cache=True)
def _trajectory(s0, h, steps, A, B, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g):
    out = np.full((steps + 1, 30), np.nan)
    out[0] = s0
    lam = np.empty(9)
    for i in range(steps):
        step_into(out[i], h, A, B, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g, out[i + 1], lam)
        if not np.isfinite(out[i + 1, 0]):
            break
    return out
