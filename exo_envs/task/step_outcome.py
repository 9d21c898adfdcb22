"""What a simulated gait step of Aoustin & Formalskii 2017 gives (:class:`StepOutcome`): its
energy [AF17, eqs. 31-41], the paper's a-posteriori checks [AF17, sec. 3.3-3.4, eqs. 43-44],
the friction each reaction needs and the task's target terms, computed by :class:`StepChecks`,
the part of :class:`exo_envs.task.BallisticStep` that reads a step's double and single support."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from exo_envs.model.coordinates import D
from exo_envs.model.energy import impulse_work, split_work
from exo_envs.model.geometry import joint_positions
from exo_envs.model.impulses import (
    COP_MARGIN_NAMES,
    KNEE_MARGIN_NAMES,
    MARGIN_NAMES,
    DoubleSupport,
    cone_excess,
    reaction_frictions,
)
from exo_envs.sim import SingleSupportResult

from .reward import UNIT_SCALES, admissible, dead_band, violations


class Projection(NamedTuple):
    """How far ``project_impulses`` moved the asked impulses (N m s), and whether the double
    support's checks could be met."""

    distance: float
    feasible: bool


NO_PROJECTION = Projection(0.0, True)


@dataclass(frozen=True)
class StepOutcome:
    """The energy, checks and target terms of one simulated gait step."""

    W_ds: float  # the human's, eq. (33) alone, (41) with the exoskeleton, J
    W_device: float  # the actuated device's, J
    W: float  # W_ds + W_ss
    checks: dict  # name -> (margin, scale): holds when margin >= 0; margin x scale is the violation
    penalties: dict  # graded violations of the checks (and the friction cone's excess)
    target: dict  # the task's terms: step length, period, touchdown height off target
    friction: dict  # the friction coefficient each reaction needs
    touchdown: bool
    double_support: DoubleSupport
    single_support: SingleSupportResult
    projection: Projection

    def info(self) -> dict:
        """The step's entries of the env's ``info`` (the env adds the reward's terms)."""
        ds, ss = self.double_support, self.single_support
        return {
            "W_ss": ss.W_ss,
            "W_ds": self.W_ds,
            "W": self.W,
            "W_device": self.W_device,
            "penalties": {**self.penalties, **self.target},
            "checks": {name: v for name, (v, _) in self.checks.items()},
            "admissible": self.touchdown and admissible(self.checks),
            "friction_required": self.friction,
            "knee_hyperextension": ss.knee_hyperextension,
            "projection_distance": self.projection.distance,
            "projection_feasible": self.projection.feasible,
            "event": ss.event,
            "reason": ss.reason,
            "step_duration": ss.duration,
            "step_length": ss.step_length,
            "impulses_minus": ds.impulses_minus,
            "impulses_plus": ds.impulses_plus,
            "reaction_impulses": {"I_r1^-": ds.reaction_minus, "I_r2": ds.reaction_impact, "I_r2^+": ds.reaction_plus},
        }


TARGET_TERMS = ("step_length_off", "step_period_off", "touchdown_height_off")
"""Target terms of the task: cm beyond the step length's dead band, 10 ms beyond the period's,
0.1 mm of the swing sole's height at touchdown (no dead band)."""


SINGLE_SUPPORT_CHECKS = ("r1y > 0 (single support)", "swing sole over the ground")
"""The single support's checks, after the double support's margins."""


class StepChecks:
    """The checks, the energy and the target of a simulated step, for :class:`exo_envs.task.BallisticStep`
    (whose model, masks, tolerances and gait they read)."""

    def energy(self, xdot_b, ds: DoubleSupport) -> tuple[float, float]:
        """W_ds of the human (eq. 33 alone, 41 with the exoskeleton) and of the actuated
        device, for the double support ``ds`` from the pre-impact velocity ``xdot_b``."""
        w1 = impulse_work(ds.impulses_minus, xdot_b @ D, ds.xdot_minus @ D)
        w3 = impulse_work(ds.impulses_plus, ds.xdot_plus @ D, ds.xdot_a @ D)
        return float(split_work(w1, w3, self.human_masks)), float(split_work(w1, w3, self.device_masks))

    @property
    def margin_names(self) -> tuple[str, ...]:
        """The double support's checks, in the order of :meth:`double_support_margins`; the
        single support's two (:meth:`checks`) follow them."""
        names = MARGIN_NAMES + (KNEE_MARGIN_NAMES if not self.braked else ())
        return names + (COP_MARGIN_NAMES if self.ankle_impulses == "sole" else ())

    @property
    def check_names(self) -> tuple[str, ...]:
        """Every check of a step, in order: the double support's margins, the single support's."""
        return self.margin_names + SINGLE_SUPPORT_CHECKS

    @property
    def term_names(self) -> tuple[str, ...]:
        """The names of the reward's graded terms: the checks (the friction cone's if set), the
        target terms."""
        return self.check_names + (("friction_cone",) if self.friction_coefficient is not None else ()) + TARGET_TERMS

    def checks(self, ds: DoubleSupport, ss: SingleSupportResult) -> dict[str, tuple[float, float]]:
        """The paper's a-posteriori checks of one gait step as (margin, unit scale)."""
        # N s, m/s, rad/s, and N m s for the centres of pressure under the soles
        out = {name: (float(v), 1.0) for name, v in zip(self.margin_names, self.double_support_margins(ds))}
        margins = (float(ss.min_vertical_reaction), self.clearance_tolerance - ss.scuff_depth)
        out |= {name: (margin, UNIT_SCALES[name]) for name, margin in zip(SINGLE_SUPPORT_CHECKS, margins)}
        return out

    def touchdown_height(self, x) -> float:
        """The swing sole's height above the ground in the configuration ``x`` (stance leg 1),
        m: zero at the paper's x(T), where both soles are flat on the ground [AF17, sec. 3.1]."""
        return float(joint_positions(self.model, x)["ankle_2"][1] - self.model.foot.ankle_height)

    def target(self, ss: SingleSupportResult) -> dict[str, float]:
        """The task's terms (:data:`TARGET_TERMS`): walk at (L, T) to the paper's x(T)."""
        if ss.event != "touchdown":
            return dict.fromkeys(TARGET_TERMS, 0.0)
        return {
            "step_length_off": dead_band(
                ss.step_length, self.step_length, self.step_length_tolerance, UNIT_SCALES["step_length_off"]
            ),
            "step_period_off": dead_band(
                ss.duration, self.step_period, self.step_period_tolerance, UNIT_SCALES["step_period_off"]
            ),
            "touchdown_height_off": UNIT_SCALES["touchdown_height_off"] * abs(self.touchdown_height(ss.x)),
        }

    @staticmethod
    def friction_required(ds: DoubleSupport, ss: SingleSupportResult) -> dict[str, float]:
        """The friction coefficient each reaction needs: |I_x| / I_y of each impulsive reaction
        (0 if it vanishes, inf only where its vertical impulse I_y <= 0, a pull) and max |r_x|
        / r_y of the single support (over the instants where r_y > 0)."""
        out = reaction_frictions(ds.reaction_minus, ds.reaction_impact, ds.reaction_plus)
        out["single support"] = float(ss.max_friction_ratio)
        return out

    def friction_cone_excess(self, ds: DoubleSupport, ss: SingleSupportResult) -> float:
        """The graded violation of the friction cone ``friction_coefficient``: the impulsive
        reactions' excess in N s (:func:`exo_envs.model.impulses.cone_excess`) plus the single
        support's excess of max |r_x| / r_y over mu (finite: measured where r_y > 0)."""
        mu = self.friction_coefficient
        impulsive = sum(cone_excess(r, mu) for r in (ds.reaction_minus, ds.reaction_impact, ds.reaction_plus))
        single = float(ss.max_friction_ratio) - mu if np.isfinite(ss.max_friction_ratio) else 0.0
        return impulsive + max(0.0, single)

    def outcome(
        self, xdot_b, ds: DoubleSupport, ss: SingleSupportResult, projection: Projection = NO_PROJECTION
    ) -> StepOutcome:
        """Energy, checks, their graded violations and the target terms of the step that
        started at the pre-impact velocity ``xdot_b`` with the double support ``ds``."""
        W_ds, W_device = self.energy(xdot_b, ds)
        checks = self.checks(ds, ss)
        penalties = violations(checks)
        friction = self.friction_required(ds, ss)
        if self.friction_coefficient is not None:
            penalties["friction_cone"] = self.friction_cone_excess(ds, ss)
        return StepOutcome(
            W_ds,
            W_device,
            W_ds + ss.W_ss,
            checks,
            penalties,
            self.target(ss),
            friction,
            ss.event == "touchdown",
            ds,
            ss,
            projection,
        )
