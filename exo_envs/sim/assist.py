"""The exact engine of Aoustin 2015's single support: eqs. (7)-(8) with Gamma = 0 integrated on
the BVP's own fixed DOP853 grid by the compiled twin of the dynamics
(:mod:`exo_envs.gait.assist_compiled`; the BVP's is the numpy one), so the periodic step is
reproduced to round-off.

The step ends at the paper's given time T (section 3.1: the double support happens at T),
whatever the configuration then; the env judges how far that is from x(T). A fall (hip
below ``FALL_HIP_HEIGHT`` leg lengths above the stance sole, or the trunk past
``FALL_TRUNK_ANGLE``) or a blow-up (singular KKT, non-finite state, a rate above
``BLOWUP_RATE``) ends it at the node where it is seen. Along the step it records the
a-posteriori checks: the lowest vertical reaction, the friction the reaction needs, the
deepest swing sole (under the ankle) below the ground, the ZMP's margin inside the sole.
"""

from __future__ import annotations

from enum import IntEnum

import numba as nb
import numpy as np

from exo_envs.gait.assist_compiled import TABLEAU_A, TABLEAU_B, CompiledAssist, rate_into, step_into
from exo_envs.gait.assist_single_support import AssistSingleSupport
from exo_envs.gait.integrate import MAX_STEP, n_steps
from exo_envs.model.assist import AssistTree
from exo_envs.model.assist.compiled import directions, height
from exo_envs.model.assist.parameters import Q5, X_HIP, Y_HIP

from .result import BLOWUP_RATE, FALL_HIP_HEIGHT, FALL_TRUNK_ANGLE, SingleSupportResult

EVENTS = ("touchdown", "fall", "blowup")
"""The events of :func:`single_support_kernel` by code; a step that reaches T is a touchdown."""
REASONS = ("", "hip too low or trunk past the fall angle", "singular dynamics, state not finite or a rate too high")


class S(IntEnum):
    """Where each statistic of :func:`single_support_kernel` sits in its ``stats`` row."""

    EVENT = 0  # index into EVENTS
    ROWS = 1  # recorded nodes
    MIN_RY = 2  # the least r_1y, N
    FRICTION = 3  # max |r_1x| / r_1y
    SCUFF = 4  # the deepest swing sole under the ankle for 0 < t < T, m (>= 0)
    ZMP_MARGIN = 5  # the ZMP's least distance inside the stance sole, m
    STEP_LENGTH = 6  # the swing sole ahead of the stance sole at the end, m
    SIZE = 7


@nb.njit(cache=True)
def _abscissa(U, V, x, e, f):
    """The horizontal position of the point H + sum U e + V f."""
    acc = x[X_HIP]
    for j in range(13):
        acc += U[j] * e[j, 0] + V[j] * f[j, 0]
    return acc


@nb.njit(cache=True)
def single_support_kernel(s0, h, steps, hip_min, heel, toe, Uw, Vw, args, states, lams, stats):
    """Eqs. (7)-(8) from s0 = (x, xdot) for ``steps`` steps of h on the BVP's DOP853 grid, or
    to a fall or a blow-up: the nodes into ``states`` (steps + 1, 30), their multipliers
    (r_1, m_1z, f_c1, f_c2) into ``lams`` (steps + 1, 9) and the checks into ``stats``
    (:class:`S`). ``args``: the rate's tree arrays. The twin of the plain loop with
    :meth:`exo_envs.gait.assist_single_support.AssistSingleSupport.solve` at each node."""
    Uc, Vc, m, rot, Us, Vs, Ul, Vl, g = args
    states[0] = s0
    event, rows = 0, steps + 1
    for i in range(steps):
        lams[i] = np.nan  # stays so if the step's first stage is singular
        step_into(states[i], h, TABLEAU_A, TABLEAU_B, Uc, Vc, m, rot, Us, Vs, Ul, Vl, g, states[i + 1], lams[i])
        s = states[i + 1]
        bad = False
        for k in range(30):
            if not np.isfinite(s[k]) or (k >= 15 and abs(s[k]) > BLOWUP_RATE):
                bad = True
        if bad:
            event, rows = 2, i + 1
            break
        if s[Y_HIP] < hip_min or abs(s[Q5]) > FALL_TRUNK_ANGLE:  # the stance sole does not move
            event, rows = 1, i + 2
            break
    if event != 2:  # the last node's multipliers (a blow-up's came with its failed step)
        if not rate_into(states[rows - 1], Uc, Vc, m, rot, Us, Vs, Ul, Vl, g, np.empty(30), lams[rows - 1]):
            lams[rows - 1] = np.nan
    min_ry, friction, zmp_margin, lowest = np.inf, 0.0, np.inf, np.inf
    nan = False
    e, f = np.empty((13, 2)), np.empty((13, 2))
    for r in range(rows):
        lam = lams[r]
        if not (np.isfinite(lam[0]) and np.isfinite(lam[1]) and np.isfinite(lam[2])):
            nan = True
            continue
        min_ry = min(min_ry, lam[1])
        friction = max(friction, abs(lam[0]) / max(lam[1], 1e-9))
        zmp = lam[2] / lam[1]
        zmp_margin = min(zmp_margin, zmp + heel, toe - zmp)
        if 0 < r < rows - 1:
            directions(states[r, :13], e, f)
            lowest = min(lowest, height(Uw, Vw, states[r, Y_HIP], e, f))
    end = states[rows - 1]
    directions(end[:13], e, f)
    stats[S.EVENT], stats[S.ROWS] = event, rows
    stats[S.MIN_RY] = np.nan if nan else min_ry
    stats[S.FRICTION] = np.nan if nan else friction
    stats[S.ZMP_MARGIN] = np.nan if nan else zmp_margin
    stats[S.SCUFF] = max(0.0, -lowest) if rows > 2 else 0.0
    stats[S.STEP_LENGTH] = _abscissa(Uw, Vw, end, e, f) - _abscissa(Us, Vs, end, e, f)


class AssistEngine:
    """One ballistic single support of duration T from a pre-impact-relabelled state."""

    def __init__(self, tree: AssistTree, step_period: float, max_step: float = MAX_STEP):
        self.tree = tree
        self.dynamics = AssistSingleSupport(tree)
        self.compiled = CompiledAssist(tree)
        self.T = step_period
        self.steps = n_steps(step_period, max_step)
        self.h = step_period / self.steps
        p = tree.params
        self.hip_fall = FALL_HIP_HEIGHT * p.leg_length + p.foot.ankle_height
        self.sole = (p.foot.heel, p.foot.toe, self.compiled.arrays.Uw, self.compiled.arrays.Vw)

    def close(self) -> None:
        """Nothing to free (the engine protocol's call)."""

    def hip_min(self, x: np.ndarray) -> float:
        """The fall's hip height above the stance sole of x."""
        return self.hip_fall + float(self.tree.point(x, "stance_sole")[1])

    def single_support(self, x: np.ndarray, xdot: np.ndarray, stance_leg: int = 1) -> SingleSupportResult:
        """From (x, xdot) for T (or to a fall or a blow-up); ``stance_leg`` changes nothing
        (the engine protocol's call)."""
        states, lams, stats = np.empty((self.steps + 1, 30)), np.empty((self.steps + 1, 9)), np.empty(S.SIZE)
        s0 = np.concatenate([x, xdot]).astype(np.float64)
        single_support_kernel(
            s0, self.h, self.steps, self.hip_min(x), *self.sole, self.compiled.args, states, lams, stats
        )
        rows, event = int(stats[S.ROWS]), int(stats[S.EVENT])
        X, Xd, lam = states[:rows, :15], states[:rows, 15:], lams[:rows]
        return SingleSupportResult(
            event=EVENTS[event],
            duration=float((rows - 1) * self.h),
            x=X[-1].copy(),
            xdot=Xd[-1].copy(),
            W_ss=0.0,
            step_length=float(stats[S.STEP_LENGTH]),
            scuff_depth=float(stats[S.SCUFF]),
            min_vertical_reaction=float(stats[S.MIN_RY]),
            max_friction_ratio=float(stats[S.FRICTION]),
            knee_hyperextension=0.0,
            reason=REASONS[event],
            trace={
                "t": np.arange(rows) * self.h,
                "x": X,
                "xdot": Xd,
                "reaction": lam,
                "zmp": self.dynamics.zmp(lam),
                "zmp_margin": float(stats[S.ZMP_MARGIN]),
            },
        )
