"""The whole gait step of AssistWalk-v0 for N envs in one compiled, parallel kernel: the double
support (eqs. 9-14) from the action's impulses, the works (17)-(18), the sign constraints of
section 4, the ballistic single support on the exact engine
(:func:`exo_envs.sim.assist.single_support_kernel`) and its checks; then the graded violations,
the task's terms and the reward, as arrays over the envs
(:func:`exo_envs.task.reward.compose_rewards`).

The plain reference twin is :class:`exo_envs.task.AssistStep` with
:class:`exo_envs.sim.assist.AssistEngine` (``tests/task/test_assist_batch.py`` compares the
two); the single env and the vector env both step through :class:`AssistStepBatch`, so they
are bit-identical.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numba as nb
import numpy as np

from exo_envs.model.assist.compiled import (
    RELABEL,
    directions,
    double_support_into,
    height,
    sign_margins_into,
    works_into,
)
from exo_envs.model.assist.double_support import CONSTRAINT_NAMES, N_UNKNOWNS
from exo_envs.model.assist.parameters import Q7, Y_HIP
from exo_envs.model.impulses import MARGIN_TOLERANCE
from exo_envs.sim.assist import EVENTS, REASONS, AssistEngine, S, single_support_kernel

from .assist_step import CHECKS, TARGET_TERMS, AssistStep
from .reward import UNIT_SCALES, compose_named, dead_band, graded_violation

CHECK_SCALES = np.r_[np.ones(len(CONSTRAINT_NAMES)), [UNIT_SCALES[name] for name in CHECKS[len(CONSTRAINT_NAMES) :]]]
"""Their graded violations' units: N s or m/s (the double support's), then :data:`UNIT_SCALES`'."""
_STATS = int(S.SIZE)


class Out(IntEnum):
    """Where each result starts in a row of the kernel's output."""

    X = 0  # the next pre-impact state x (15)
    XD = 15  # its xdot (15)
    W_B = 30  # eq. (17), J
    W_AD = 31  # the device's, J
    EVENT = 32  # index into EVENTS
    STEP_LENGTH = 33  # m
    SOLE_HEIGHT = 34  # the swing sole under the ankle at T, m
    MIN_RY = 35  # N
    SCUFF = 36  # m
    ZMP_MARGIN = 37  # m
    FRICTION = 38  # max |r_1x| / r_1y
    MARGINS = 39  # the sign constraints of section 4 (5)
    IM = 44  # I^- over theta_1..theta_12 (12), N m s
    IP = 56  # I^+ (12)
    SIZE = 68


@nb.njit(cache=True)
def assist_step_kernel(x, xd, a, actuated, scale, tree, heel, toe, h, steps, hip_fall, states, lams, out):
    """One gait step of one env from the pre-impact state (x, xd) with the checked action a
    (:meth:`exo_envs.task.AssistStep.impulses_from_action`'s codec) into ``out`` (:class:`Out`);
    ``tree``: :attr:`exo_envs.model.assist.compiled.TreeArrays.kernel_args`."""
    Uc, Vc, m, rot, Us, Vs, Uw, Vw, Ul, Vl, g = tree
    n_a = len(actuated)
    I_minus, I_plus = np.zeros(12), np.zeros(12)
    for j in range(n_a):
        I_minus[actuated[j]], I_plus[actuated[j]] = scale * a[j], scale * a[n_a + j]
    out[Out.IM : Out.IM + 12], out[Out.IP : Out.IP + 12] = I_minus, I_plus
    u, xa = np.zeros(N_UNKNOWNS), np.empty(15)
    if not double_support_into(x, xd, I_minus, I_plus, Uc, Vc, m, rot, Us, Vs, Uw, Vw, Ul, Vl, g, u, xa):
        out[: Out.IM] = np.nan  # a singular double support: a blow-up, the state unchanged
        out[Out.X : Out.X + 15], out[Out.XD : Out.XD + 15], out[Out.EVENT] = x, xd, 2
        return
    xr = x[RELABEL]
    e, f = np.empty((13, 2)), np.empty((13, 2))
    directions(xr[:13], e, f)
    hip_min = hip_fall + height(Us, Vs, xr[Y_HIP], e, f)
    s0 = np.concatenate((xr, xa[RELABEL]))
    stats = np.empty(_STATS)
    single_support_kernel(
        s0, h, steps, hip_min, heel, toe, Uw, Vw, (Uc, Vc, m, rot, Us, Vs, Ul, Vl, g), states, lams, stats
    )
    end = states[int(stats[S.ROWS]) - 1]
    out[Out.X : Out.X + 15], out[Out.XD : Out.XD + 15] = end[:15], end[15:]
    works_into(u, xd, xa, out[Out.W_B : Out.W_B + 2])
    out[Out.EVENT], out[Out.STEP_LENGTH] = stats[S.EVENT], stats[S.STEP_LENGTH]
    directions(end[:13], e, f)
    out[Out.SOLE_HEIGHT] = height(Uw, Vw, end[Y_HIP], e, f)
    out[Out.MIN_RY], out[Out.SCUFF], out[Out.ZMP_MARGIN] = stats[S.MIN_RY], stats[S.SCUFF], stats[S.ZMP_MARGIN]
    out[Out.FRICTION] = stats[S.FRICTION]
    sign_margins_into(x, u, Us, Vs, Uw, Vw, out[Out.MARGINS : Out.MARGINS + 5])


@nb.njit(cache=True, parallel=True)
def assist_step_batch(X, XD, ACT, actuated, scale, tree, heel, toe, h, steps, hip_fall, STATES, LAMS, OUT):
    """:func:`assist_step_kernel` for every row, in parallel."""
    for i in nb.prange(X.shape[0]):
        assist_step_kernel(
            X[i], XD[i], ACT[i], actuated, scale, tree, heel, toe, h, steps, hip_fall, STATES[i], LAMS[i], OUT[i]
        )


@dataclass
class AssistBatchOutcome:
    """One gait step of N envs, as arrays over the envs (:class:`exo_envs.task.AssistOutcome`'s
    fields, the reward and its terms)."""

    out: np.ndarray  # (n, Out.SIZE), the kernel's rows
    checks: np.ndarray  # (n, len(CHECKS)) margins, >= 0 holds
    penalties: dict  # name -> (n,) graded violations and target terms
    admissible: np.ndarray
    touchdown: np.ndarray
    reward: np.ndarray
    terms: dict  # the reward's terms, name -> (n,)
    terminated: np.ndarray

    @property
    def x(self) -> np.ndarray:
        return self.out[:, Out.X : Out.X + 15]

    @property
    def xdot(self) -> np.ndarray:
        return self.out[:, Out.XD : Out.XD + 15]

    def arrays(self) -> dict:
        """The step's info entries as arrays over the envs."""
        o = self.out
        event = o[:, Out.EVENT].astype(int)
        return {
            "W_b": o[:, Out.W_B],
            "W_ad": o[:, Out.W_AD],
            "W": o[:, Out.W_B] + o[:, Out.W_AD],
            **self.terms,
            "penalties": self.penalties,
            "checks": dict(zip(CHECKS, self.checks.T)),
            "admissible": self.admissible,
            "event": np.asarray(EVENTS)[event],
            "reason": np.asarray(REASONS)[event],
            "step_length": o[:, Out.STEP_LENGTH],
            "impulses_minus": o[:, Out.IM : Out.IM + 12],
            "impulses_plus": o[:, Out.IP : Out.IP + 12],
        }

    def info(self, i: int) -> dict:
        """Env i's info entries, as the single env gives them (floats, dicts of floats)."""
        info = {}
        for key, v in self.arrays().items():
            if isinstance(v, dict):
                info[key] = {k: float(w[i]) for k, w in v.items()}
            elif v.ndim == 2:
                info[key] = v[i].copy()
            else:
                info[key] = v[i].item()
        return info


class AssistStepBatch:
    """The compiled gait step of one AssistWalk-v0 config for N envs (one model)."""

    def __init__(self, step: AssistStep, engine: AssistEngine, num_envs: int):
        self.step, self.num_envs = step, int(num_envs)
        self.actuated = np.asarray(step.actuated, np.int64)
        self.tree = engine.compiled.arrays.kernel_args
        self.grid = (engine.h, engine.steps, engine.hip_fall)
        foot = step.tree.params.foot
        self.sole = (foot.heel, foot.toe)
        n = self.num_envs
        self.states, self.lams = np.empty((n, engine.steps + 1, 30)), np.empty((n, engine.steps + 1, 9))
        self.out = np.zeros((n, Out.SIZE))

    def run(self, X, XD, actions, steps_walked, weights) -> AssistBatchOutcome:
        """The gait step of the first len(X) envs from (X, XD) with checked actions;
        ``steps_walked`` counts this step."""
        n = len(X)
        out, states, lams = self.out[:n], self.states[:n], self.lams[:n]
        args = (self.actuated, self.step.impulse_scale, self.tree, *self.sole, *self.grid)
        if n == 1:
            assist_step_kernel(X[0], XD[0], actions[0], *args, states[0], lams[0], out[0])
        else:
            assist_step_batch(X, XD, actions, *args, states, lams, out)
        return self._outcome(out, steps_walked, weights)

    def _outcome(self, out, steps_walked, weights) -> AssistBatchOutcome:
        step = self.step
        touchdown = out[:, Out.EVENT] == 0
        margins = np.concatenate(
            [
                out[:, Out.MARGINS : Out.MARGINS + 5],
                out[:, [Out.MIN_RY]],
                -out[:, [Out.SCUFF]],
                out[:, [Out.ZMP_MARGIN]],
            ],
            axis=1,
        )
        penalties = dict(zip(CHECKS, graded_violation(margins, CHECK_SCALES).T))
        offsets = (  # AssistStep.target's terms
            UNIT_SCALES["touchdown_height_off"] * np.abs(out[:, Out.SOLE_HEIGHT]),
            UNIT_SCALES["foot_angle_off"] * np.abs(out[:, Out.X + Q7]),
            dead_band(
                out[:, Out.STEP_LENGTH], step.step_length, step.step_length_tolerance, UNIT_SCALES["step_length_off"]
            ),
        )
        target = {name: np.where(touchdown, v, 0.0) for name, v in zip(TARGET_TERMS, offsets)}
        cost = out[:, Out.W_B] + (out[:, Out.W_AD] if step.criterion == "total" else 0.0)
        reward, terms, terminated = compose_named(cost, penalties, target, weights, ~touchdown, steps_walked)
        with np.errstate(invalid="ignore"):
            admissible = touchdown & np.all(margins >= -MARGIN_TOLERANCE, axis=1)
        return AssistBatchOutcome(
            out, margins, {**penalties, **target}, admissible, touchdown, reward, terms, terminated
        )
