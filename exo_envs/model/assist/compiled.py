"""Aoustin 2015's tree compiled with numba, for one state at a time (so that a batch of envs runs
it inside one parallel kernel): the rows of eqs. (7)-(8)'s KKT matrix (the inertia A, -h and
the constraints C = [J_r1; J_1; J_2]) and the instantaneous double support, eqs. (9)-(14),
with its works (17)-(18) and the sign constraints of section 4.

The plain twins, which ``tests/model/test_assist.py`` compares these with:
:class:`exo_envs.model.assist.AssistTree` (A, h, J) and
:meth:`exo_envs.task.AssistStep.double_support` with
:meth:`~exo_envs.model.assist.double_support.AssistDoubleSupport.works` and
:meth:`~exo_envs.model.assist.double_support.AssistDoubleSupport.constraints`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from ..compiled_double_support import joint_impulse_work
from ..linear_equations import solve_pivoted
from .double_support import FC, FM, FP, IM, IP, R2, RM, RP, XM, XP
from .parameters import Q6, Q7, Q91, Q92, Q101, Q102, D, relabel_legs
from .tree import AssistTree

_XM, _IM, _FM, _RM, _XP, _FC, _R2, _IP, _FP, _RP = (s.start for s in (XM, IM, FM, RM, XP, FC, R2, IP, FP, RP))

RELABEL = relabel_legs(np.arange(15))
"""Index form of :func:`exo_envs.model.assist.relabel_legs`."""


@dataclass(frozen=True)
class TreeArrays:
    """An :class:`AssistTree`'s coefficients packed for the kernels: the bodies' centres
    (``Uc``, ``Vc``), masses, the rotational inertia on each angle, the stance and swing
    soles under the ankles (``Us``, ``Vs``; ``Uw``, ``Vw``), the loops' cut gaps (``Ul``,
    ``Vl``) and gravity."""

    Uc: np.ndarray
    Vc: np.ndarray
    m: np.ndarray
    rot: np.ndarray
    Us: np.ndarray
    Vs: np.ndarray
    Uw: np.ndarray
    Vw: np.ndarray
    Ul: np.ndarray
    Vl: np.ndarray
    g: float

    @classmethod
    def of(cls, tree: AssistTree) -> "TreeArrays":
        stance, swing = tree.landmarks["stance_sole"], tree.landmarks["swing_sole"]
        rot = np.zeros(15)
        np.add.at(rot, tree.body_angle, tree.inertias)
        return cls(
            np.ascontiguousarray(tree.centres.U),
            np.ascontiguousarray(tree.centres.V),
            tree.masses.copy(),
            rot,
            tree.marks.U[stance].copy(),
            tree.marks.V[stance].copy(),
            tree.marks.U[swing].copy(),
            tree.marks.V[swing].copy(),
            np.ascontiguousarray(tree.loops.U),
            np.ascontiguousarray(tree.loops.V),
            float(tree.params.gravity),
        )

    @property
    def kernel_args(self) -> tuple:
        """Every array, in the field order (the gait step's kernels)."""
        return self.Uc, self.Vc, self.m, self.rot, self.Us, self.Vs, self.Uw, self.Vw, self.Ul, self.Vl, self.g

    @property
    def rate_args(self) -> tuple:
        """The arguments of the single support's rate (eq. 7-8): no swing sole."""
        return self.Uc, self.Vc, self.m, self.rot, self.Us, self.Vs, self.Ul, self.Vl, self.g


@nb.njit(cache=True)
def directions(q, e, f):
    """e(q) = (-sin q, cos q) and f(q) = (cos q, sin q) of the 13 angles (the tree's
    docstring), real or complex."""
    for j in range(13):
        e[j, 0], e[j, 1] = -np.sin(q[j]), np.cos(q[j])
        f[j, 0], f[j, 1] = np.cos(q[j]), np.sin(q[j])


@nb.njit(cache=True)
def point_into(U, V, hip, e, f, w, J, drift):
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
def height(U, V, y_hip, e, f):
    """The height of the point H + sum U e + V f."""
    acc = y_hip
    for j in range(13):
        acc += U[j] * e[j, 1] + V[j] * f[j, 1]
    return acc


@nb.njit(cache=True)
def inertia_into(Uc, Vc, m, rot, g, e, f, w, K, rhs, J, dr):
    """The mass matrix A into K[:15, :15] and -h into rhs[:15] (eq. 7): A = sum m J^T J plus
    the links' rotational inertias, h = sum m J^T (Jdot xdot + g)."""
    for b in range(Uc.shape[0]):
        point_into(Uc[b], Vc[b], 1.0, e, f, w, J, dr)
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
def _point_rows(J, dr, K, rhs, r):
    """A point's Jacobian J and drift dr into rows r, r + 1 of K[:, :15] and rhs (-dr), and
    row r + 2 cleared for its angle's constraint."""
    for k in range(2):
        for i in range(15):
            K[r + k, i] = J[k, i]
        rhs[r + k] = -dr[k]
    for i in range(15):
        K[r + 2, i] = 0.0
    rhs[r + 2] = 0.0


@nb.njit(cache=True)
def foot_rows_into(U, V, foot_angle, e, f, w, K, rhs, r0, J, dr):
    """J_r of a flat foot (its sole point under the ankle and its angle) into rows r0..r0+2
    of K[:, :15], its drift's negative into rhs (eq. 8)."""
    point_into(U, V, 1.0, e, f, w, J, dr)
    _point_rows(J, dr, K, rhs, r0)
    K[r0 + 2, foot_angle] = 1.0


@nb.njit(cache=True)
def loop_rows_into(Ul, Vl, e, f, w, K, rhs, r0, J, dr):
    """J_1, J_2 (eqs. 22-23: the cut points' gaps and q91 - q92, q101 - q102) into rows
    r0..r0+5 of K[:, :15], the drifts' negatives (eqs. 24-25) into rhs."""
    for loop in range(2):
        point_into(Ul[loop], Vl[loop], 0.0, e, f, w, J, dr)
        r = r0 + 3 * loop
        _point_rows(J, dr, K, rhs, r)
        K[r + 2, Q91 if loop == 0 else Q101] = 1.0
        K[r + 2, Q92 if loop == 0 else Q102] = -1.0


@nb.njit(cache=True)
def transpose_constraints(K, n_rows):
    """-C^T beside A: K[:15, 15:15+n] = -K[15:15+n, :15]^T."""
    for r in range(15, 15 + n_rows):
        for i in range(15):
            K[i, r] = -K[r, i]


@nb.njit(cache=True)
def _impulsive_response(A, C, momentum, v, lam):
    """v and lam of ``A v = momentum + C^T lam``, ``C v = 0`` (one sub-phase; the twin of
    :func:`exo_envs.model.assist.double_support.impulsive_response`). False if singular."""
    n = C.shape[0]
    K = np.zeros((15 + n, 15 + n))
    r = np.zeros(15 + n)
    for i in range(15):
        r[i] = momentum[i]
        for k in range(15):
            K[i, k] = A[i, k]
        for c in range(n):
            K[i, 15 + c] = -C[c, i]
            K[15 + c, i] = C[c, i]
    if not solve_pivoted(K, r, 15 + n):
        return False
    v[:] = r[:15]
    lam[:] = r[15:]
    return True


@nb.njit(cache=True)
def double_support_into(x, xdot, I_minus, I_plus, Uc, Vc, m, rot, Us, Vs, Uw, Vw, Ul, Vl, g, u, xa):
    """Sub-phases 1-3 (eqs. 9-14) at configuration x from the pre-impact rates xdot and the
    joint impulses I^-, I^+ (12 each): the unknown vector u (81, the layout of
    :mod:`exo_envs.model.assist.double_support`) and xdot^a into ``xa``. False if a
    sub-phase's KKT matrix is singular."""
    e, f = np.empty((13, 2)), np.empty((13, 2))
    directions(x[:13], e, f)
    zero = np.zeros(15)
    A, h = np.zeros((15, 15)), np.zeros(15)
    J, dr = np.empty((2, 15)), np.empty(2)
    inertia_into(Uc, Vc, m, rot, g, e, f, zero, A, h, J, dr)
    C1, C2, rhs = np.zeros((9, 15)), np.zeros((9, 15)), np.zeros(9)
    foot_rows_into(Us, Vs, Q6, e, f, zero, C1, rhs, 0, J, dr)  # [J_r1; J_l]
    loop_rows_into(Ul, Vl, e, f, zero, C1, rhs, 3, J, dr)
    loop_rows_into(Ul, Vl, e, f, zero, C2, rhs, 0, J, dr)  # [J_l; J_r2]
    foot_rows_into(Uw, Vw, Q7, e, f, zero, C2, rhs, 6, J, dr)
    p = A @ xdot + D @ I_minus
    xm, xp, lam = np.empty(15), np.empty(15), np.empty(9)
    if not _impulsive_response(A, C1, p, xm, lam):  # (9)-(10)
        return False
    u[_XM : _XM + 15], u[_IM : _IM + 12], u[_RM : _RM + 3], u[_FM : _FM + 6] = xm, I_minus, lam[:3], lam[3:]
    if not _impulsive_response(A, C2, A @ xm, xp, lam):  # (11)-(13)
        return False
    u[_XP : _XP + 15], u[_FC : _FC + 6], u[_R2 : _R2 + 3] = xp, lam[:6], lam[6:]
    if not _impulsive_response(A, C2, A @ xp + D @ I_plus, xa, lam):  # (14)
        return False
    u[_IP : _IP + 12], u[_FP : _FP + 6], u[_RP : _RP + 3] = I_plus, lam[:6], lam[6:]
    return True


@nb.njit(cache=True)
def works_into(u, xdot_b, xdot_a, works):
    """W^b (eq. 17, the human joints 1-6) and W^ad (eq. 18, the device's 7-12) of u into
    works (2,): each joint's impulse work (eqs. 15-16) in sub-phases 1 and 3."""
    works[0] = works[1] = 0.0
    for i in range(12):
        tb = tm = tp = ta = 0.0
        for j in range(15):
            tb += xdot_b[j] * D[j, i]
            tm += u[_XM + j] * D[j, i]
            tp += u[_XP + j] * D[j, i]
            ta += xdot_a[j] * D[j, i]
        w = joint_impulse_work(u[_IM + i], tb, tm) + joint_impulse_work(u[_IP + i], tp, ta)
        works[0 if i < 6 else 1] += w


@nb.njit(cache=True)
def sign_margins_into(x, u, Us, Vs, Uw, Vw, margins):
    """The sign constraints of section 4 (>= 0 holds; the order of
    :data:`~exo_envs.model.assist.double_support.CONSTRAINT_NAMES`) into margins (5)."""
    e, f = np.empty((13, 2)), np.empty((13, 2))
    directions(x[:13], e, f)
    zero = np.zeros(15)
    J1, J2, dr = np.empty((2, 15)), np.empty((2, 15)), np.empty(2)
    point_into(Us, Vs, 1.0, e, f, zero, J1, dr)
    point_into(Uw, Vw, 1.0, e, f, zero, J2, dr)
    v2 = v1 = 0.0
    for j in range(15):
        v2 += u[_XM + j] * J2[1, j]
        v1 += u[_XP + j] * J1[1, j]
    margins[0], margins[1], margins[2] = u[_RM + 1], u[_R2 + 1], u[_RP + 1]
    margins[3], margins[4] = -v2, v1
