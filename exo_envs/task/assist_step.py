"""One gait step of Aoustin 2015 (AssistWalk-v0) as a domain object: the biped in the walking
assist device and its periodic step, the action codec over the actuated joints, the
instantaneous double support [A15, eqs. 9-14], the checks [A15, sec. 4], the energies W^b
and W^ad [A15, eqs. 17, 19] and the task's target terms.

:class:`AssistStep` holds no episode state: its methods take the pre-impact state (x, xdot)
they act on (paper coordinates, stance leg 1).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from exo_envs.gait.assist import periodic_assist_step
from exo_envs.gait.assist_single_support import AssistSingleSupport
from exo_envs.model.assist import JOINT_NAMES, AssistParameters, AssistTree
from exo_envs.model.assist.double_support import (
    CONSTRAINT_NAMES,
    DISTRIBUTIONS,
    FC,
    FM,
    FP,
    IM,
    IP,
    N_UNKNOWNS,
    R2,
    RM,
    RP,
    XM,
    XP,
    AssistDoubleSupport,
    impulsive_response,
)
from exo_envs.model.assist.parameters import Q7, D
from exo_envs.sim import SingleSupportResult

from .reward import UNIT_SCALES, dead_band, violations


@dataclass(frozen=True)
class AssistOutcome:
    """The energies, checks and target terms of one simulated gait step."""

    W_b: float  # the human's, eq. (17), J
    W_ad: float  # the device's, J
    cost: float  # W^b (criterion "human") or W^b + W^ad (eq. 19, "total")
    checks: dict  # name -> (margin, scale): holds when margin >= 0
    penalties: dict  # graded violations of the checks
    target: dict  # the task's terms
    touchdown: bool


CHECKS = (*CONSTRAINT_NAMES, "r1y > 0 (single support)", "swing sole over the ground", "ZMP inside the stance sole")
"""The checks of :meth:`AssistStep.checks` on the exact engine, in order (PyBullet's lack the ZMP's)."""
TARGET_TERMS = ("touchdown_height_off", "foot_angle_off", "step_length_off")
"""Target terms: the swing sole's height at T (0.1 mm), its foot's angle (deg), the step
length beyond its dead band (cm). The step lasts T by construction: no period term."""


class AssistStep:
    """One gait step of an :class:`~exo_envs.envs.assist_walk_v0.AssistWalkConfig` (its fields
    are read by name)."""

    def __init__(self, config):
        c = config
        self.params = AssistParameters(device_knee_flexion=float(c.device_knee_flexion))
        self.tree = AssistTree.from_parameters(self.params)
        self.step_length, self.step_period = float(c.step_length), float(c.step_period)
        self.step_length_tolerance = float(c.step_length_tolerance)
        self.branch = c.branch
        self.motion = periodic_assist_step(  # ValueError if none
            self.params, self.step_length, self.step_period, branch=self.branch
        )
        self.nominal_x, self.nominal_xdot = self.motion.x[-1].copy(), self.motion.final_velocity.copy()
        self.assisted_joints, self.criterion = c.assisted_joints, c.criterion
        self.actuated = tuple(range(6)) + tuple(DISTRIBUTIONS[c.assisted_joints])
        self.impulse_scale = float(c.impulse_scale)
        self._constraints = AssistSingleSupport(self.tree).constraints

    # --- the action codec ---------------------------------------------------------------------
    @property
    def action_size(self) -> int:
        return 2 * len(self.actuated)

    @property
    def action_labels(self) -> list[str]:
        """A name for each action entry."""
        return [f"{phase} theta_{j + 1} {JOINT_NAMES[j]}" for phase in ("I^-", "I^+") for j in self.actuated]

    def impulses_from_action(self, action) -> tuple[np.ndarray, np.ndarray]:
        """I^- and I^+ over theta_1..theta_12 (N m s; zero on the joints not actuated)."""
        a = self.impulse_scale * np.asarray(action, dtype=np.float64)
        n = len(self.actuated)
        I_minus, I_plus = np.zeros(12), np.zeros(12)
        I_minus[list(self.actuated)], I_plus[list(self.actuated)] = a[:n], a[n:]
        return I_minus, I_plus

    def action_from_impulses(self, I_minus, I_plus) -> np.ndarray:
        idx = list(self.actuated)
        return np.r_[np.asarray(I_minus)[idx], np.asarray(I_plus)[idx]] / self.impulse_scale

    # --- the state and the double support -----------------------------------------------------
    def onto_constraints(self, x, xdot) -> np.ndarray:
        """``xdot`` projected onto the null space of the stance foot's and the loops'
        velocity constraints at ``x`` [A15, eqs. 20-21]."""
        C, _ = self._constraints(x, xdot)
        _, _, Vt = np.linalg.svd(C)
        N = Vt[C.shape[0] :].T
        return N @ (N.T @ xdot)

    def double_support(self, x, xdot, I_minus, I_plus) -> tuple[AssistDoubleSupport, np.ndarray]:
        """Sub-phases 1-3 (eqs. 9-14) from the pre-impact state (x, xdot) and the impulses:
        the problem at this state and the unknown vector u it solves."""
        problem = self.problem_at(x, xdot, np.zeros(15))
        A, Jr1, Jr2, Jl = problem.A, problem.Jr1, problem.Jr2, problem.Jl
        xm, lam1 = impulsive_response(A, np.vstack([Jr1, Jl]), A @ xdot + D @ I_minus)  # (9)-(10)
        xp, lam2 = impulsive_response(A, np.vstack([Jl, Jr2]), A @ xm)  # (11)-(13)
        xa, lam3 = impulsive_response(A, np.vstack([Jl, Jr2]), A @ xp + D @ I_plus)  # (14)
        u = np.zeros(N_UNKNOWNS)
        u[XM], u[IM], u[RM], u[FM] = xm, I_minus, lam1[:3], lam1[3:]
        u[XP], u[FC], u[R2] = xp, lam2[:6], lam2[6:]
        u[IP], u[FP], u[RP] = I_plus, lam3[:6], lam3[6:]
        return dataclasses.replace(problem, xdot_after=xa), u

    def problem_at(self, x, xdot, xdot_after) -> AssistDoubleSupport:
        """Eqs. (9)-(14) at the pre-impact state (x, xdot) towards the next step's initial
        rates ``xdot_after`` (pre-impact labels), for this task's distribution."""
        return AssistDoubleSupport.at(self.tree, x, xdot, xdot_after, DISTRIBUTIONS[self.assisted_joints])

    # --- the checks, the energy and the target of a simulated step ----------------------------
    @property
    def term_names(self) -> tuple[str, ...]:
        """The names of the reward's graded terms: the checks, then the target terms."""
        return CHECKS + TARGET_TERMS

    def checks(self, problem: AssistDoubleSupport, u: np.ndarray, ss: SingleSupportResult) -> dict:
        """Margins (>= 0 holds) and the scale of their graded violation."""
        out = {name: (float(v), 1.0) for name, v in zip(CONSTRAINT_NAMES, problem.constraints(u))}
        margins = {"r1y > 0 (single support)": ss.min_vertical_reaction, "swing sole over the ground": -ss.scuff_depth}
        if "zmp_margin" in ss.trace:  # the exact engine's (PyBullet's foot wrench is not read)
            margins["ZMP inside the stance sole"] = ss.trace["zmp_margin"]
        out |= {name: (margin, UNIT_SCALES[name]) for name, margin in margins.items()}
        return out

    def target(self, ss: SingleSupportResult) -> dict[str, float]:
        """The task's terms (:data:`TARGET_TERMS`): both soles on the ground at T as in x(T)."""
        if ss.event != "touchdown":
            return dict.fromkeys(TARGET_TERMS, 0.0)
        return {
            "touchdown_height_off": UNIT_SCALES["touchdown_height_off"] * abs(self.tree.point(ss.x, "swing_sole")[1]),
            "foot_angle_off": UNIT_SCALES["foot_angle_off"] * abs(float(ss.x[Q7])),
            "step_length_off": dead_band(
                ss.step_length, self.step_length, self.step_length_tolerance, UNIT_SCALES["step_length_off"]
            ),
        }

    def outcome(self, problem: AssistDoubleSupport, u: np.ndarray, ss: SingleSupportResult) -> AssistOutcome:
        """Energies, checks, their graded violations and the target terms of one step."""
        W_b, W_ad = (float(w) for w in problem.works(u))
        checks = self.checks(problem, u, ss)
        cost = W_b + (W_ad if self.criterion == "total" else 0.0)
        return AssistOutcome(W_b, W_ad, cost, checks, violations(checks), self.target(ss), ss.event == "touchdown")
