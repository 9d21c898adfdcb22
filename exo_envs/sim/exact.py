"""The exact engine: the ballistic single support (Aoustin & Formalskii 2017, eqs. 11-18) integrated with the
BVP's own dynamics and integrator (:mod:`exo_envs.gait.compiled`, the compiled twin of
:class:`exo_envs.gait.SingleSupport` on the same fixed-step Dormand-Prince 8 grid, step
``T / n_steps(T)``), so its flow is the solver's to round-off. W_ss (eq. 31) is integrated
with the motion.

Events, decided at the integration nodes and located exactly (regula falsi on single
Runge-Kutta sub-steps from the last node, so the event state lies on the flow):

- touchdown: after 0.3 T with the swing ankle ahead of the stance ankle, the swing knee
  reaching full extension (theta4 = 0, the end of the designed swing, as in x(T)) with the
  sole within ``ground_tolerance`` of the ground; or, for a foot that lands with its knee
  bent, the sole's first downward crossing once it is ``ground_tolerance`` deep (the rule
  of :mod:`exo_envs.sim.world`);
- fall: hip below ``FALL_HIP_HEIGHT`` leg lengths above the sole, or trunk past
  ``FALL_TRUNK_ANGLE``;
- blow-up: a singular KKT matrix, a non-finite state or a joint rate above
  ``BLOWUP_RATE``.

Along the step it records, on the nodes and at the Hermite midpoints between them, what
the a-posteriori checks need: the lowest vertical reaction, the friction the reaction
needs, the deepest swing sole below the ground before touchdown, knee hyperextension. The
compiled kernel is :mod:`exo_envs.sim.exact_kernel`.
"""

from __future__ import annotations

import numpy as np

from exo_envs.gait.compiled import STATE_SIZE
from exo_envs.gait.integrate import ballistic_step, n_steps
from exo_envs.model.geometry import joint_positions, stance_state
from exo_envs.model.parameters import BipedModel

from .exact_kernel import (
    EVENTS,
    REASONS,
    Stat,
    kernel_parameters,
    single_support_batch,
    single_support_kernel,
)
from .result import SingleSupportResult


class ExactEngine:
    """Single supports of one model and step period on the compiled kernel; batched."""

    def __init__(self, model: BipedModel, step_period: float, max_duration: float, ground_tolerance: float = 1e-2):
        self.model = model
        self.step_period = float(step_period)
        self.h = step_period / n_steps(step_period, ballistic_step(model.has_exoskeleton))  # the BVP's grid
        self.n_max = int(np.ceil(max_duration / self.h - 1e-9))
        self.P = kernel_parameters(model, step_period, ground_tolerance)

    def buffers(self, n):
        """The kernel's outputs for n single supports: times, states, auxes, stats."""
        return (
            np.zeros((n, self.n_max + 2)),
            np.zeros((n, self.n_max + 2, STATE_SIZE)),
            np.zeros((n, self.n_max + 2, 4)),
            np.zeros((n, Stat.SIZE)),
        )

    def single_support(
        self, x: np.ndarray, xdot: np.ndarray, stance_leg: int = 1, record: bool = True
    ) -> SingleSupportResult:
        """From paper state (x, xdot), leg 1 the stance leg with its foot at rest on the
        ground, to the event (the engine protocol's call; the planar model's legs are alike,
        so ``stance_leg`` changes nothing)."""
        return self.single_support_batch(x[None], xdot[None], record)[0]

    def close(self) -> None:
        """Nothing to free (the protocol's call)."""

    def single_support_batch(self, X: np.ndarray, XD: np.ndarray, record: bool = True) -> list[SingleSupportResult]:
        """:meth:`single_support` of each row of (X, XD), in one parallel batch."""
        return single_supports([self] * len(X), X, XD, record)

    def result(self, x0, times, states, auxes, stats, record) -> SingleSupportResult:
        """The single support the kernel recorded in (times, states, auxes, stats) from the
        paper state x0 (stance leg 1), in paper coordinates; its trace if ``record``."""
        event, rows = int(stats[Stat.EVENT]), int(stats[Stat.ROWS])  # blow-up: rows = the last good state
        stance_x = joint_positions(self.model, x0)["ankle_1"][0]
        sl = slice(0, rows + 1)
        x_hist, xd_hist = stance_state(self.model, states[sl, :5], states[sl, 5:10], stance_x)
        x, xd = x_hist[-1], (xd_hist[-1] if event != 3 else np.zeros(7))
        swing_ankle_x = joint_positions(self.model, x)["ankle_2"][0]
        trace = {}
        if record:
            trace = {
                "t": times[sl].copy(),
                "x": x_hist,
                "xdot": xd_hist,
                "reaction": auxes[sl, :2].copy(),
                "ankle_torque": auxes[sl, 3].copy(),
                "brake_torque": auxes[sl, 2].copy(),
            }
        return SingleSupportResult(
            event=EVENTS[event],
            duration=float(times[rows]),
            x=x,
            xdot=xd,
            W_ss=float(states[rows, 10]),
            step_length=float(swing_ankle_x - stance_x),
            scuff_depth=float(stats[Stat.SCUFF]),
            min_vertical_reaction=float(stats[Stat.MIN_RY]),
            max_friction_ratio=float(stats[Stat.FRICTION]),
            knee_hyperextension=float(stats[Stat.HYPER]),
            reason=REASONS[event],
            trace=trace,
        )


def single_supports(engines: list[ExactEngine], X: np.ndarray, XD: np.ndarray, record: bool = True):
    """The single support of each row of (X, XD) on its own engine (each its own model, as
    under model randomisation), in one parallel batch of the kernel: the engines must share
    the integration grid (step period and time limit)."""
    grids = {(e.h, e.n_max) for e in engines}
    if len(grids) != 1:
        raise ValueError(f"one batch needs one integration grid (h, n_max), got {sorted(grids)}")
    (h, n_max), first = grids.pop(), engines[0]
    X, XD = np.asarray(X, float), np.asarray(XD, float)
    S0 = np.ascontiguousarray(np.concatenate([X[:, :5], XD[:, :5]], axis=1))
    times, states, auxes, stats = first.buffers(len(X))
    if len(X) == 1:
        single_support_kernel(S0[0], first.P, h, n_max, times[0], states[0], auxes[0], stats[0])
    else:
        P = np.ascontiguousarray(np.stack([e.P for e in engines]))
        single_support_batch(S0, P, h, n_max, times, states, auxes, stats)
    return [e.result(X[i], times[i], states[i], auxes[i], stats[i], record) for i, e in enumerate(engines)]
