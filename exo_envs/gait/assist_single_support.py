"""Aoustin 2015's ballistic single support, eqs. (7)-(8) with Gamma = 0: the stance foot flat
and fixed, both loops closed, one KKT solve ``[A, -C^T; C, 0] [xddot; lambda] = [-h; -Cdot
xdot]`` with C = [J_r1; J_1; J_2] (9 x 15), lambda = (r_1, m_1z, f_c1, f_c2); the plain
reference twin of :class:`exo_envs.gait.assist_compiled.CompiledAssist`."""

from __future__ import annotations

import numpy as np

from exo_envs.model.assist import AssistTree


class AssistSingleSupport:
    """Eqs. (7)-(8) with Gamma = 0 on stance foot 1."""

    def __init__(self, tree: AssistTree):
        self.tree = tree

    def constraints(self, x, xdot):
        """C = [J_r1; J_1; J_2] and C-dot xdot."""
        Jr, dr = self.tree.foot_constraint(x, xdot, 1)
        Jl, dl = self.tree.loop_constraints(x, xdot)
        return np.concatenate([Jr, Jl], -2), np.concatenate([dr, dl], -1)

    def solve(self, x, xdot):
        """xddot and lambda = (r_1x, r_1y, m_1z, f_c1, f_c2) of the KKT system."""
        A, h = self.tree.terms(x, xdot)
        C, drift = self.constraints(x, xdot)
        n = C.shape[-2]
        K = np.zeros(x.shape[:-1] + (15 + n, 15 + n), dtype=np.result_type(A, C))
        K[..., :15, :15], K[..., :15, 15:], K[..., 15:, :15] = A, -np.swapaxes(C, -1, -2), C
        sol = np.linalg.solve(K, np.concatenate([-h, -drift], -1)[..., None])[..., 0]
        return sol[..., :15], sol[..., 15:]

    def rate(self, t, s):
        x, xdot = s[..., :15], s[..., 15:]
        return np.concatenate([xdot, self.solve(x, xdot)[0]], -1)

    @staticmethod
    def zmp(lam):
        """The stance foot's zero moment point ahead of the sole point under the ankle:
        m_1z / r_1y (the couple of the ground wrench about that point over its normal force)."""
        return lam[..., 2] / lam[..., 1]
