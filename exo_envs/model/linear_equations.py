"""Linear equations in a block-structured unknown vector, and their affine solution set: the
double supports of both seeds (seed 000's eqs. 21-29, seed 001's eqs. 9-14) are written with it."""

from __future__ import annotations

import numpy as np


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
    """u = u0 + N p: the least-norm particular solution, an orthonormal null-space basis and
    the consistency residual max|E u0 - f| (SVD, rank at 1e-10 of the largest singular value)."""
    U, sv, Vt = np.linalg.svd(E)
    rank = int(np.sum(sv > 1e-10 * sv[0]))
    u0 = Vt[:rank].T @ ((U[:, :rank].T @ f) / sv[:rank])
    return u0, Vt[rank:].T, float(np.abs(E @ u0 - f).max())
