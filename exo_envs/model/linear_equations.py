"""Linear equations in a block-structured unknown vector, and their affine solution set: the
double supports of both papers (Aoustin & Formalskii 2017's eqs. 21-29, Aoustin 2015's eqs.
9-14) are written with it."""

from __future__ import annotations

import numba as nb
import numpy as np
import quadprog
import scipy.linalg


class LinearEquations:
    """Rows ``sum_k C_k u[slice_k] = value`` appended block by block."""

    def __init__(self, n_unknowns: int):
        self.n, self.rows, self.rhs = n_unknowns, [], []

    def add(self, value, *blocks):
        """Append the rows; ``blocks`` are ``(slice, C_k)``."""
        value = np.atleast_1d(value)
        block = np.zeros((len(value), self.n))
        for sl, c in blocks:
            block[:, sl] += np.asarray(c).reshape(len(value), -1)
        self.rows.append(block)
        self.rhs.append(value)

    def matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """E, f of E u = f."""
        return np.vstack(self.rows), np.concatenate(self.rhs)


def affine_solutions(E: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """u = u0 + N p: the least-norm particular solution, the :func:`canonical_basis` of the
    null space and the consistency residual max|E u0 - f| (SVD, rank at 1e-10 of the largest
    singular value)."""
    U, sv, Vt = np.linalg.svd(E)
    rank = int(np.sum(sv > 1e-10 * sv[0]))
    u0 = Vt[:rank].T @ ((U[:, :rank].T @ f) / sv[:rank])
    return u0, canonical_basis(Vt[rank:].T), float(np.abs(E @ u0 - f).max())


def canonical_basis(N: np.ndarray) -> np.ndarray:
    """The orthonormal basis of span(N) that depends on the span alone, not on the basis N
    (which the SVD's round-off picks: another CPU's BLAS picks another, and a search laid out
    in its coordinates, as the solvers' Halton scans are, would then search elsewhere): the
    pivoted QR of the projector N N^T, its first columns oriented so that R's diagonal is
    positive."""
    k = N.shape[1]
    if k == 0:
        return N
    Q, R, _ = scipy.linalg.qr(N @ N.T, mode="economic", pivoting=True)
    return Q[:, :k] * np.sign(np.diag(R)[:k])


def affine_margins(margins, n: int) -> tuple[np.ndarray, np.ndarray]:
    """c0, C of an affine ``margins(p) = c0 + C p`` of n unknowns, probed exactly at 0 and the
    unit vectors."""
    c0 = np.asarray(margins(np.zeros(n)), float)
    return c0, np.stack([np.asarray(margins(e), float) - c0 for e in np.eye(n)], axis=1)


def _least_squares_start(A, t, margins):
    """A, t as float arrays, c0 and C of the affine margins, and the unconstrained
    least-squares point: where both QP solvers start."""
    A, t = np.asarray(A, float), np.asarray(t, float)
    c0, C = affine_margins(margins, A.shape[1])
    return A, t, c0, C, np.linalg.lstsq(A, t, rcond=None)[0]


def nearest_feasible(A: np.ndarray, t: np.ndarray, margins, margin: float = 0.0) -> tuple[np.ndarray, bool]:
    """The p that minimises ||A p - t|| subject to ``margins(p) >= margin``, for an *affine*
    ``margins`` (:func:`affine_margins`): a small convex QP, solved by Goldfarb and Idnani's
    dual active-set method (``quadprog``; A^T A gets a ridge of 1e-12 of its trace, so a
    rank-deficient A is allowed). The unconstrained least-squares point is returned as it is
    when it already holds. Returns p and whether the constraints hold at it (to 1e-9); when
    they cannot be met, the unconstrained point and ``False``. Plain twin:
    :func:`nearest_feasible_slsqp`."""
    A, t, c0, C, p_ls = _least_squares_start(A, t, margins)
    if np.all(c0 + C @ p_ls >= margin):
        return p_ls, True
    n = A.shape[1]
    G = A.T @ A
    G[np.diag_indices(n)] += 1e-12 * max(np.trace(G), 1.0)
    try:  # min 1/2 p^T G p - (A^T t)^T p  s.t.  C p >= margin - c0
        p = quadprog.solve_qp(G, A.T @ t, C.T.copy(), margin - c0)[0]
    except ValueError:  # "constraints are inconsistent, no solution"
        return p_ls, False
    if np.all(c0 + C @ p >= margin - 1e-9):
        return p, True
    return p_ls, False


def nearest_feasible_slsqp(A: np.ndarray, t: np.ndarray, margins, margin: float = 0.0) -> tuple[np.ndarray, bool]:
    """:func:`nearest_feasible` by scipy's general SLSQP from the least-squares point: the plain
    reference that tests and ``benchmarks/bench_projection.py`` compare it with. Where SLSQP
    stops without success it reports no feasible point, as the QP solver does only when none
    exists."""
    from scipy.optimize import minimize

    A, t, c0, C, p_ls = _least_squares_start(A, t, margins)
    if np.all(c0 + C @ p_ls >= margin):
        return p_ls, True
    res = minimize(
        lambda p: 0.5 * float(np.sum((A @ p - t) ** 2)),
        p_ls,
        jac=lambda p: A.T @ (A @ p - t),
        method="SLSQP",
        options={"ftol": 1e-14, "maxiter": 200},
        constraints=[{"type": "ineq", "fun": lambda p: c0 + C @ p - margin, "jac": lambda p: C}],
    )
    if res.success and np.all(c0 + C @ res.x >= margin - 1e-9):
        return res.x, True
    return p_ls, False


@nb.njit(cache=True)
def solve_pivoted(K, r, n):
    """Gaussian elimination with partial pivoting (on the real parts), in place (r becomes
    the solution)."""
    for col in range(n):
        piv, best = col, abs(K[col, col].real)
        for i in range(col + 1, n):
            v = abs(K[i, col].real)
            if v > best:
                piv, best = i, v
        if not best > 1e-300:
            return False
        if piv != col:
            for j in range(col, n):
                K[col, j], K[piv, j] = K[piv, j], K[col, j]
            r[col], r[piv] = r[piv], r[col]
        inv = 1.0 / K[col, col]
        for i in range(col + 1, n):
            f = K[i, col] * inv
            if f != 0.0:
                for j in range(col + 1, n):
                    K[i, j] -= f * K[col, j]
                r[i] -= f * r[col]
    for i in range(n - 1, -1, -1):
        acc = r[i]
        for j in range(i + 1, n):
            acc -= K[i, j] * r[j]
        r[i] = acc / K[i, i]
    return True
