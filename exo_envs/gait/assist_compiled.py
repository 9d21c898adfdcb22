"""Seed 001's single support (eqs. 7-8 with Gamma = 0) and its fixed-step Dormand-Prince 8
step, compiled with numba: the fast twin of :meth:`exo_envs.gait.assist.AssistSingleSupport.rate`
on the same tree coefficients (``tests/model/test_assist.py`` checks the rate to 1e-12 and a
whole step's flow against the plain twin). The dynamics are analytic, so a complex state
gives complex-step derivatives: :func:`flow_batch` is the BVP's compiled shooting.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from exo_envs.model.assist import AssistTree
from exo_envs.model.assist.parameters import Q6, Q91, Q92, Q101, Q102

from .compiled import solve_pivoted
from .integrate import TABLEAU

_A, _B, _C = (np.ascontiguousarray(a, dtype=np.float64) for a in TABLEAU)
_STAGES = len(_B)


class CompiledAssist:
    """The tree's coefficients packed for the compiled rate."""

    def __init__(self, tree: AssistTree):
        sole = tree.landmarks["stance_sole"]
        self.args = (
            np.ascontiguousarray(tree.centres.U),
            np.ascontiguousarray(tree.centres.V),
            tree.masses.copy(),
            self._rotation(tree),
            tree.marks.U[sole].copy(),
            tree.marks.V[sole].copy(),
            np.ascontiguousarray(tree.loops.U),
            np.ascontiguousarray(tree.loops.V),
            float(tree.params.gravity),
        )

    @staticmethod
    def _rotation(tree):
        rot = np.zeros(15)
        np.add.at(rot, tree.body_angle, tree.inertias)
        return rot

    def rate(self, s: np.ndarray) -> np.ndarray:
        out = np.empty(30)
        if not _rate(np.asarray(s, np.float64), *self.args, out):
            out[:] = np.nan
        return out

    def step(self, s: np.ndarray, h: float) -> np.ndarray:
        """One DOP853 step of size h (NaN on a singular KKT matrix)."""
        return _step(np.asarray(s, np.float64), h, _A, _B, _C, *self.args)

    def flow(self, S0: np.ndarray, duration: float, steps: int) -> np.ndarray:
        """Each row of S0 (real or complex, (n, 30)) after ``steps`` fixed steps over
        ``duration``: :func:`exo_envs.gait.integrate.integrate`'s end state; NaN rows where
        the dynamics turn singular."""
        S0 = np.ascontiguousarray(S0)
        if S0.dtype != np.complex128:
            S0 = S0.astype(np.float64)
        return _flow_batch(S0, duration / steps, steps, _A, _B, _C, *self.args)

    def trajectory(self, s0: np.ndarray, duration: float, steps: int) -> np.ndarray:
        """The real states (steps + 1, 30) at the grid points from s0 (NaN after a
        singular KKT matrix): ``integrate(..., record=True)``'s states."""
        return _trajectory(np.asarray(s0, np.float64), duration / steps, steps, _A, _B, _C, *self.args)


@nb.njit(cache=True)
def _point(U, V, hip, e, f, w, J, drift):
    """Jacobian (2, 15) and drift (2,) of the point hip * H + sum U e + V f."""
    J[:, :] = 0.0
    drift[:] = 0.0
    for j in range(13):
        u, v = U[j], V[j]
        if u == 0.0 and v == 0.0:
            continue
        for k in range(2):
            J[k, j] = -u * f[j, k] + v * e[j, k]
            drift[k] -= w[j] * w[j] * (u * e[j, k] + v * f[j, k])
    J[0, 13] = hip
    J[1, 14] = hip


@nb.njit(cache=True)
def _inertia_rows(Uc, Vc, m, rot, g, e, f, w, K, rhs, J, dr):
    """The mass matrix A into K[:15, :15] and -h into rhs[:15] (eq. 7): A = sum m J^T J plus
    the links' rotational inertias, h = sum m J^T (Jdot xdot + g)."""
    for b in range(Uc.shape[0]):
        _point(Uc[b], Vc[b], 1.0, e, f, w, J, dr)
        dr[1] += g
        for i in range(15):
            if J[0, i] == 0.0 and J[1, i] == 0.0:
                continue
            rhs[i] -= m[b] * (J[0, i] * dr[0] + J[1, i] * dr[1])
            for k in range(15):
                K[i, k] += m[b] * (J[0, i] * J[0, k] + J[1, i] * J[1, k])
    for i in range(15):
        K[i, i] += rot[i]


@nb.njit(cache=True)
def _constraint_rows(Us, Vs, Ul, Vl, e, f, w, K, rhs, J, dr):
    """The constraint rows of the KKT matrix (eq. 8): C = [J_r1 (sole point, foot angle);
    J_1; J_2] into K[15:24, :15], -C^T beside them, -Cdot xdot into rhs[15:24]."""
    _point(Us, Vs, 1.0, e, f, w, J, dr)
    for k in range(2):
        for i in range(15):
            K[15 + k, i] = J[k, i]
        rhs[15 + k] = -dr[k]
    K[17, Q6] = 1.0
    for loop in range(2):
        _point(Ul[loop], Vl[loop], 0.0, e, f, w, J, dr)
        r0 = 18 + 3 * loop
        for k in range(2):
            for i in range(15):
                K[r0 + k, i] = J[k, i]
            rhs[r0 + k] = -dr[k]
        K[r0 + 2, Q91 if loop == 0 else Q101] = 1.0
        K[r0 + 2, Q92 if loop == 0 else Q102] = -1.0
    for r in range(15, 24):
        for i in range(15):
            K[i, r] = -K[r, i]


@nb.njit(cache=True)
def _rate(s, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g, out):
    """ds/dt of (x, xdot): the KKT solve [A, -C^T; C, 0] of eqs. (7)-(8). False if singular."""
    q, w = s[:13], s[15:28]
    dt = s.dtype  # real, or complex for complex-step derivatives
    e, f = np.empty((13, 2), dtype=dt), np.empty((13, 2), dtype=dt)
    for j in range(13):
        e[j, 0], e[j, 1] = -np.sin(q[j]), np.cos(q[j])
        f[j, 0], f[j, 1] = np.cos(q[j]), np.sin(q[j])
    K = np.zeros((24, 24), dtype=dt)
    rhs = np.zeros(24, dtype=dt)
    J, dr = np.empty((2, 15), dtype=dt), np.empty(2, dtype=dt)
    _inertia_rows(Uc, Vc, m, rot, g, e, f, w, K, rhs, J, dr)
    _constraint_rows(Us, Vs, Ul, Vl, e, f, w, K, rhs, J, dr)
    if not solve_pivoted(K, rhs, 24):
        return False
    for i in range(15):
        out[i] = s[15 + i]
        out[15 + i] = rhs[i]
    return True


@nb.njit(cache=True)
def _step(s, h, A, B, C, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g):
    dt = s.dtype
    k = np.empty((len(B), 30), dtype=dt)
    sj = np.empty(30, dtype=dt)
    out = np.empty(30, dtype=dt)
    for j in range(len(B)):
        for i in range(30):
            acc = 0.0 * s[i]
            for l in range(j):
                acc += A[j, l] * k[l, i]
            sj[i] = s[i] + h * acc
        if not _rate(sj, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g, k[j]):
            out[:] = np.nan
            return out
    for i in range(30):
        acc = 0.0 * s[i]
        for j in range(len(B)):
            acc += B[j] * k[j, i]
        out[i] = s[i] + h * acc
    return out


@nb.njit(cache=True)
def _flow(s0, h, steps, A, B, C, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g):
    s = s0.copy()
    for _ in range(steps):
        s = _step(s, h, A, B, C, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g)
        if not np.isfinite(s[0]):
            break
    return s


@nb.njit(cache=True, parallel=True)
def _flow_batch(S0, h, steps, A, B, C, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g):
    out = np.empty_like(S0)
    for r in nb.prange(S0.shape[0]):
        out[r] = _flow(S0[r], h, steps, A, B, C, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g)
    return out


@nb.njit(cache=True)
def _trajectory(s0, h, steps, A, B, C, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g):
    out = np.full((steps + 1, 30), np.nan)
    out[0] = s0
    for i in range(steps):
        out[i + 1] = _step(out[i], h, A, B, C, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g)
        if not np.isfinite(out[i + 1, 0]):
            break
    return out
