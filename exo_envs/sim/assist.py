"""The exact engine of seed 001's single support: eqs. (7)-(8) with Gamma = 0 integrated on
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

import numpy as np

from exo_envs.gait.assist import AssistSingleSupport
from exo_envs.gait.assist_compiled import CompiledAssist
from exo_envs.gait.integrate import MAX_STEP, n_steps
from exo_envs.model.assist import AssistTree
from exo_envs.model.assist.parameters import Q5, Y_HIP

from .result import BLOWUP_RATE, FALL_HIP_HEIGHT, FALL_TRUNK_ANGLE, SingleSupportResult


class AssistEngine:
    """One ballistic single support of duration T from a pre-impact-relabelled state."""

    def __init__(self, tree: AssistTree, step_period: float, max_step: float = MAX_STEP):
        self.tree = tree
        self.dynamics = AssistSingleSupport(tree)
        self.compiled = CompiledAssist(tree)
        self.T = step_period
        self.steps = n_steps(step_period, max_step)

    def close(self) -> None:
        """Nothing to free (the engine protocol's call)."""

    def single_support(self, x: np.ndarray, xdot: np.ndarray, stance_leg: int = 1) -> SingleSupportResult:
        """From (x, xdot) for T (or to a fall or a blow-up); ``stance_leg`` changes nothing
        (the engine protocol's call)."""
        h = self.T / self.steps
        s = np.concatenate([x, xdot])
        p = self.tree.params
        hip_min = FALL_HIP_HEIGHT * p.leg_length + p.foot.ankle_height + self.tree.point(x, "stance_sole")[1]
        ts, states = [0.0], [s]
        event, reason = "touchdown", ""
        for i in range(self.steps):
            s = self.compiled.step(s, h)
            if not np.all(np.isfinite(s)) or np.abs(s[15:]).max() > BLOWUP_RATE:
                event, reason = "blowup", "singular dynamics, state not finite or a rate too high"
                break
            ts.append((i + 1) * h)
            states.append(s)
            if s[Y_HIP] < hip_min or abs(s[Q5]) > FALL_TRUNK_ANGLE:  # the stance sole does not move
                event, reason = "fall", "hip too low or trunk past the fall angle"
                break
        S = np.array(states)
        X, Xd = S[:, :15], S[:, 15:]
        with np.errstate(all="ignore"):
            _, lam = self.dynamics.solve(X, Xd)
        zmp = self.dynamics.zmp(lam)
        sole = self.tree.point(X[1:-1], "swing_sole")[:, 1] if len(X) > 2 else np.zeros(1)
        foot = p.foot
        end = X[-1]
        return SingleSupportResult(
            event=event,
            duration=float(ts[-1]),
            x=end,
            xdot=Xd[-1],
            W_ss=0.0,
            step_length=float(self.tree.point(end, "swing_sole")[0] - self.tree.point(end, "stance_sole")[0]),
            scuff_depth=float(max(0.0, -sole.min())),
            min_vertical_reaction=float(lam[:, 1].min()),
            max_friction_ratio=float(np.max(np.abs(lam[:, 0]) / np.maximum(lam[:, 1], 1e-9))),
            knee_hyperextension=0.0,
            reason=reason,
            trace={
                "t": np.array(ts),
                "x": X,
                "xdot": Xd,
                "reaction": lam,
                "zmp": zmp,
                "zmp_margin": float(min((zmp + foot.heel).min(), (foot.toe - zmp).min())),
            },
        )
