"""One gait step of Aoustin & Formalskii 2017 (ImpulsiveWalk-v0) as a domain object: the model and its
periodic gait, the action codec, the instantaneous double support [AF17, eqs. 21-29], the
a-posteriori checks [AF17, sec. 3.3-3.4, eqs. 43-44], the energy split [AF17, eqs. 31-41]
and the task's target terms (these three in :mod:`exo_envs.task.step_outcome`).

:class:`BallisticStep` holds no episode state: every method takes the pre-impact state
(x, xdot) it acts on (paper coordinates, stance leg 1). The env, its vector twin and the
experts share one instance (``env.unwrapped.gait_step``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from exo_envs.gait import periodic_gait
from exo_envs.gait.bvp import start_rate_basis
from exo_envs.model.coordinates import relabel_legs
from exo_envs.model.double_support import I5, I6, IM, IP, DoubleSupportProblem
from exo_envs.model.energy import device_joint_masks, human_joint_masks
from exo_envs.model.gait import check_step
from exo_envs.model.geometry import stance_state
from exo_envs.model.impulses import (
    DoubleSupport,
    cop_margins,
    double_support,
    impulse_margins,
)
from exo_envs.model.linear_equations import nearest_feasible
from exo_envs.model.parameters import build_model
from exo_envs.model.pinocchio_model import PinocchioBiped

from .step_outcome import NO_PROJECTION, Projection, StepChecks


class Impulses(NamedTuple):
    """The impulses of one double support: I^-_1..4 and I^+_1..4 (N m s; knee 1, hip 1, hip
    2, knee 2), and the ankle impulses (I5^-, I6^+), or None where the COP rule gives them."""

    minus: np.ndarray
    plus: np.ndarray
    ankle: tuple[float, float] | None


@dataclass(frozen=True)
class NominalGait:
    """The periodic ballistic gait at (L, T) from the reference BVP [AF17, sec. 3.3]."""

    x: np.ndarray  # x(T), the pre-impact configuration
    xdot_b: np.ndarray  # the pre-impact velocity
    xdot_a: np.ndarray  # the single support's start velocity
    start_rates: np.ndarray  # xdot_a's coordinates in the start-rate basis

    @property
    def observed(self) -> np.ndarray:
        """The pre-impact (q1..q5, dq1..dq5, hip rates) that relative observations subtract."""
        return np.concatenate([self.x[:5], self.xdot_b[:5], self.xdot_b[5:7]])


class BallisticStep(StepChecks):
    """One gait step of a :class:`~exo_envs.envs.impulsive_walk_config.ImpulsiveWalkConfig`: built
    once per env from its validated config (the fields are read by name)."""

    def __init__(self, config):
        c = config
        self.model = build_model(
            c.device, payload_mass=c.payload_mass, inertia_reading=c.inertia_reading, link_mass_scale=c.link_mass_scale
        )
        check_step(self.model, c.step_length, c.step_period)
        self.step_length, self.step_period = float(c.step_length), float(c.step_period)
        self.braked = self.model.has_exoskeleton
        self.human_masks = human_joint_masks(c.device if c.device != "actuated" else "passive", c.assisted_joints)
        self.device_masks = device_joint_masks(self.braked, self.human_masks)
        self.ankle_impulses, self.action_mode = c.ankle_impulses, c.action_mode
        self.impulse_scale, self.velocity_scale = float(c.impulse_scale), float(c.velocity_scale)
        self.project_impulses = bool(c.project_impulses)
        self.clearance_tolerance = float(c.clearance_tolerance)
        self.friction_coefficient = None if c.friction_coefficient is None else float(c.friction_coefficient)
        self.step_length_tolerance, self.step_period_tolerance = c.step_length_tolerance, c.step_period_tolerance
        # the action impulses: indices into (I^-_1..4, I^+_1..4) that are not brakes
        self.action_joints = [i for i in range(8) if not (self.braked and i in (0, 7))]
        # velocity mode: the next step's start rates dq = S (u_nominal + velocity_scale a_u)
        self.start_rate_basis = start_rate_basis(self.braked)
        gait = periodic_gait(self.model, self.step_length, self.step_period)
        xdot_a = gait.initial_velocity.copy()
        self.nominal = NominalGait(
            gait.x[-1].copy(),
            gait.final_velocity.copy(),
            xdot_a,
            np.linalg.lstsq(self.start_rate_basis, xdot_a[:5], rcond=None)[0],
        )
        self.pin = PinocchioBiped(self.model)

    def perturbed(self, x, xdot, scale: float, rng: np.random.Generator) -> np.ndarray:
        """``xdot`` with its joint rates times ``1 + scale * N(0, 1)`` (none if ``scale`` is 0),
        the stance foot then at rest (the start states of domain randomisation)."""
        xd = np.array(xdot, dtype=float)
        if scale > 0:
            xd[:5] *= 1 + scale * rng.standard_normal(5)
        return stance_state(self.model, x[:5], xd[:5])[1]

    def drifted(self, x, xdot, angle_offset: np.ndarray, rate_offset: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(x, xdot) with the link angles q1..q5 moved by ``angle_offset`` (rad) and their
        rates by ``rate_offset`` (rad/s), the stance ankle kept where it was and at rest (eq.
        12): an engine's systematic drift over one single support, as domain randomisation.
        PyBullet at 0.5 ms ends each nominal step about (3, 3, 3, 3, -7) mrad and (0.02, 0.02,
        0.02, 0.02, -0.05) rad/s off the exact engine (docs/training.md)."""
        q = x[:5] + angle_offset
        old_hip, _ = stance_state(self.model, x[:5], xdot[:5])
        new_hip, _ = stance_state(self.model, q, xdot[:5])
        xn = np.r_[q, x[5:] + new_hip[5:] - old_hip[5:]]
        return xn, stance_state(self.model, q, xdot[:5] + rate_offset)[1]

    # --- the action codec ---------------------------------------------------------------------
    @property
    def action_size(self) -> int:
        n_impulses = len(self.action_joints) + (2 if self.ankle_impulses != "cop" else 0)
        return n_impulses + (self.start_rate_basis.shape[1] if self.action_mode == "velocity" else 0)

    @property
    def action_labels(self) -> list[str]:
        """A name for each action entry, e.g. ``"I2- (hip 1)"``."""
        names = ["knee 1", "hip 1", "hip 2", "knee 2"]
        labels = [f"I{i % 4 + 1}{'-' if i < 4 else '+'} ({names[i % 4]})" for i in self.action_joints]
        labels += ["I5- (ankle 1)", "I6+ (ankle 2)"] if self.ankle_impulses != "cop" else []
        if self.action_mode == "velocity":
            rates = ["dq1=dq2", "dq3", "dq4", "dq5"] if self.braked else [f"dq{i}" for i in range(1, 6)]
            labels = [f"start {r} offset" for r in rates] + [f"{lab} target" for lab in labels]
        return labels

    def impulses(self, x, xdot, action) -> tuple[Impulses, Projection]:
        """The impulses of a checked action at the pre-impact state (x, xdot), in the action
        mode of the config, and how ``project_impulses`` moved them."""
        if self.action_mode == "velocity":
            n = self.start_rate_basis.shape[1]
            rates = self.start_rate_basis @ (self.nominal.start_rates + self.velocity_scale * np.asarray(action[:n]))
            return self.impulses_for_start(x, xdot, rates, np.asarray(action[n:]) * self.impulse_scale)
        if self.project_impulses:
            return self.admissible_impulses(x, xdot, action * self.impulse_scale)
        return self.impulses_from_action(action), NO_PROJECTION

    def impulses_from_action(self, action) -> Impulses:
        """The impulses (N m s) of an action in [-1, 1]^n of the impulses mode (brakes and,
        under ``ankle_impulses="cop"``, the ankles are not actions)."""
        a = np.asarray(action, dtype=np.float64) * self.impulse_scale
        both = np.zeros(8)
        both[self.action_joints] = a[: len(self.action_joints)]
        ankle = tuple(a[len(self.action_joints) :]) if self.ankle_impulses != "cop" else None
        return Impulses(both[:4], both[4:], ankle)

    def action_from_impulses(self, impulses_minus, impulses_plus, clip: bool = True) -> np.ndarray:
        """The impulses mode's action (float64, clipped to [-1, 1] unless ``clip`` is False) of
        I^- and I^+ (6 each, N m s)."""
        both = np.concatenate([np.asarray(impulses_minus)[:4], np.asarray(impulses_plus)[:4]])
        a = both[self.action_joints]
        if self.ankle_impulses != "cop":
            a = np.concatenate([a, [impulses_minus[4], impulses_plus[5]]])
        a = a / self.impulse_scale
        return np.clip(a, -1.0, 1.0) if clip else a

    def impulses_for_start(self, x, xdot, start_rates, impulse_target) -> tuple[Impulses, Projection]:
        """The impulses that take the pre-impact state (x, xdot) to a next single support
        starting with joint rates ``start_rates`` (dq1..dq5, next step's labels, the new stance
        foot at rest): of the solution set of (21)-(29), the point whose action impulses are
        nearest ``impulse_target`` (N m s; zero: the least-norm impulses; with
        ``project_impulses``, the nearest point that meets the double support's checks).
        Raises ``ValueError`` if no impulses reach it."""
        xdot_a = self.pin.with_stance_foot_at_rest(relabel_legs(x), np.r_[start_rates, 0.0, 0.0])
        problem = self.double_support_problem(xdot_a, x, xdot)
        u0, N, residual = problem.affine_solutions()
        if residual > 1e-6:
            raise ValueError(f"no impulses reach the asked start rates (residual {residual:.2e})")
        idx = self.impulse_unknowns
        t = np.asarray(impulse_target) - u0[idx]
        p = np.linalg.lstsq(N[idx], t, rcond=None)[0]
        projection = NO_PROJECTION
        if self.project_impulses:  # the nearest point of the solution set that meets the checks
            p_free, (p, feasible) = p, nearest_feasible(N[idx], t, lambda r: problem.constraints(u0 + N @ r))
            projection = Projection(float(np.linalg.norm(N[idx] @ (p - p_free))), feasible)
        u = u0 + N @ p
        ankle = (float(u[I5][0]), float(u[I6][0])) if self.ankle_impulses != "cop" else None
        return Impulses(u[IM].copy(), u[IP].copy(), ankle), projection

    def admissible_impulses(self, x, xdot, asked: np.ndarray) -> tuple[Impulses, Projection]:
        """Of the impulses (the action layout, N m s), those nearest ``asked`` whose double
        support meets (43), and (44) alone, and the soles' COP under ``"sole"`` (the margins are
        affine in the impulses: a small QP, :func:`exo_envs.model.linear_equations.nearest_feasible`);
        the asked ones when no impulses meet them."""
        z, feasible = nearest_feasible(
            np.eye(len(asked)),
            asked,
            lambda z: self.double_support_margins(
                self.double_support(x, xdot, self.impulses_from_action(z / self.impulse_scale))
            ),
        )
        return self.impulses_from_action(z / self.impulse_scale), Projection(float(np.linalg.norm(z - asked)), feasible)

    @property
    def impulse_unknowns(self) -> list[int]:
        """Indices in the double support's unknowns of the action impulses, in action order."""
        starts = [IM.start + i if i < 4 else IP.start + i - 4 for i in self.action_joints]
        return starts + ([I5.start, I6.start] if self.ankle_impulses != "cop" else [])

    # --- the double support -------------------------------------------------------------------
    def double_support(self, x, xdot, impulses: Impulses) -> DoubleSupport:
        """Sub-phases 1-3 (eqs. 21-29) at the pre-impact state (x, xdot) with the given joint
        impulses (and ankle impulses I5^-, I6^+ unless the COP rule gives them)."""
        J1, J2 = self.pin.ankle_jacobians(x)
        return double_support(
            self.pin.mass_matrix(x),
            J1,
            J2,
            xdot,
            impulses.minus,
            impulses.plus,
            self.braked,
            self.model.foot,
            impulses.ankle,
        )

    def double_support_problem(self, xdot_a: np.ndarray, x, xdot, **options) -> DoubleSupportProblem:
        """Eqs. (21)-(29) from the pre-impact state (x, xdot) to the next single support's
        start ``xdot_a`` (next step's labels), in this step's ankle reading; ``options``: more
        fields of the problem (e.g. ``friction_coefficient``)."""
        return DoubleSupportProblem.at(
            self.model, self.pin, x, xdot, xdot_a, **({"ankle_impulses": self.ankle_impulses} | options)
        )

    def double_support_margins(self, ds: DoubleSupport) -> np.ndarray:
        """The margins of the double support's checks: (43), (44) for the biped alone, the
        soles' centres of pressure under ``"sole"`` (>= 0 holds)."""
        margins = impulse_margins(
            ds.J1,
            ds.J2,
            ds.xdot_minus,
            ds.xdot_plus,
            ds.reaction_minus,
            ds.reaction_impact,
            ds.reaction_plus,
            knee_constraints=not self.braked,
        )
        if self.ankle_impulses != "sole":
            return margins
        return np.r_[
            margins,
            cop_margins(
                ds.impulses_minus[4], ds.reaction_minus, ds.impulses_plus[5], ds.reaction_plus, self.model.foot
            ),
        ]


@functools.lru_cache(maxsize=1024)
def shared_step(config) -> BallisticStep:
    """The gait step of a (hashable, frozen) config, built once per process and shared by
    every env of that config (it holds no episode state): a vector env's envs, and under model
    randomisation each drawn model, whose periodic gait is solved once."""
    return BallisticStep(config)
