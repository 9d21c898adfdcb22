"""One ballistic step of the periodic gait: BVP + optimal impulses, W = W_ss + W_ds (eq. 42)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from exo_envs.gait.bvp import BallisticBVP, BallisticMotion
from exo_envs.model.double_support import DoubleSupportProblem
from exo_envs.model.energy import human_joint_masks
from exo_envs.model.gait import TRUNK_ANGLE, check_step
from exo_envs.model.impulses import ANKLE_IMPULSES, MARGIN_TOLERANCE
from exo_envs.model.parameters import BipedModel, build_model
from exo_envs.model.pinocchio_model import PinocchioBiped

from .double_support import DoubleSupportSolution, solve_double_support


@dataclass
class GaitSolution:
    """The periodic ballistic gait at one (L, T) and its energy."""

    model: BipedModel
    step_length: float
    step_period: float
    motion: BallisticMotion
    impulses: DoubleSupportSolution | None
    constraint_names: tuple[str, ...] = ()
    ankle_impulses: str = "cop"

    @property
    def converged(self) -> bool:
        return self.motion.converged

    @property
    def W_ss(self) -> float:
        return self.motion.W_ss if self.converged else float("nan")

    @property
    def W_ds(self) -> float:
        return self.impulses.W_ds if self.impulses else float("nan")

    @property
    def W(self) -> float:
        """Eq. (42)."""
        return self.W_ss + self.W_ds

    def double_support_checks(self) -> dict[str, dict]:
        ds = self.impulses
        names = self.constraint_names
        return {n: {"ok": bool(v >= -MARGIN_TOLERANCE), "value": float(v)} for n, v in zip(names, ds.constraint_values)}

    @property
    def admissible(self) -> bool:
        """Every a-posteriori check of the motion and every constraint (43)/(44) holds."""
        if not self.converged or self.impulses is None:
            return False
        return all(c.ok for c in self.motion.checks.values()) and all(
            c["ok"] for c in self.double_support_checks().values()
        )

    def summary(self) -> dict:
        """JSON-ready summary (SI units)."""
        out = {
            "device": self.model.device,
            "inertia_reading": self.model.inertia_reading,
            "ankle_impulses": self.ankle_impulses,
            "payload_mass": self.model.payload.mass,
            "step_length": self.step_length,
            "step_period": self.step_period,
            "converged": self.converged,
            "bvp_residual": self.motion.residual,
            "bvp_iterations": self.motion.iterations,
            "W_ss": self.W_ss if self.converged else None,
            "W_ds": self.W_ds if self.converged else None,
            "W": self.W if self.converged else None,
            "admissible": self.admissible,
            "gait_checks": {k: c.as_dict() for k, c in self.motion.checks.items()},
            "initial_velocity": self.motion.initial_velocity.tolist(),
            "final_velocity": self.motion.final_velocity.tolist(),
        }
        if not self.converged:
            out["message"] = self.motion.message
        ds = self.impulses
        if ds is not None:
            out.update(
                W_device=ds.W_device,
                double_support_checks=self.double_support_checks(),
                impulses_minus=ds.impulses_minus.tolist(),
                impulses_plus=ds.impulses_plus.tolist(),
                impact_brake_impulse=ds.impact_brake,
                reaction_impulse_minus=ds.reaction_minus.tolist(),
                reaction_impulse_impact=ds.reaction_impact.tolist(),
                reaction_impulse_plus=ds.reaction_plus.tolist(),
                xdot_minus=ds.xdot_minus.tolist(),
                xdot_plus=ds.xdot_plus.tolist(),
                works_minus=ds.works_minus.tolist(),
                works_plus=ds.works_plus.tolist(),
                friction_needed=ds.friction_needed(),
                kinetic_energy=ds.kinetic_energy,
                impulse_equation_residual=ds.equation_residual,
            )
        return out


def double_support_problem(
    model: BipedModel, motion: BallisticMotion, pin_model: PinocchioBiped | None = None, **options
) -> DoubleSupportProblem:
    """Eqs. (21)-(29) at the end of ``motion``, towards the start of the same motion on the
    other leg (periodic gait); A, J_r1, J_r2 from Pinocchio. ``options``: the problem's
    ``knee_constraints``, ``friction_coefficient``, ``ankle_impulses``."""
    pin_model = pin_model or PinocchioBiped(model)
    return DoubleSupportProblem.at(
        model, pin_model, motion.x[-1], motion.final_velocity, motion.initial_velocity, **options
    )


def with_double_support(
    gait: GaitSolution, assisted_joints: tuple[str, ...] = (), starts=(), **options
) -> GaitSolution:
    """The same ballistic step with the optimal impulses of its double support under
    ``options`` (see :func:`double_support_problem`); the BVP is not solved again. The
    step's current optimum and ``starts`` (unknown vectors u) seed the optimiser: a
    relaxed reading's optimum is then never above the stricter one's."""
    if not gait.converged:
        return dataclasses.replace(gait, ankle_impulses=options.get("ankle_impulses", "cop"))
    problem = double_support_problem(gait.model, gait.motion, **options)
    starts = list(starts) + ([gait.impulses.u] if gait.impulses is not None else [])
    impulses = solve_double_support(problem, human_joint_masks(gait.model.device, assisted_joints), starts=starts)
    return dataclasses.replace(
        gait, impulses=impulses, constraint_names=problem.constraint_names(), ankle_impulses=problem.ankle_impulses
    )


def solve_gait(
    step_length: float,
    step_period: float,
    device: str = "none",
    payload_mass: float = 40.0,
    inertia_reading: str = "text",
    model: BipedModel | None = None,
    warm_start: BallisticMotion | None = None,
    assisted_joints: tuple[str, ...] = (),
    trunk_angle: float = TRUNK_ANGLE,
    knee_constraints: bool | None = None,
    friction_coefficient: float | None = None,
    ankle_impulses: str = "cop",
    shooting: str = "compiled",
) -> GaitSolution:
    """Solve the periodic ballistic gait at (L, T): BVP, then the optimal impulses.
    ``knee_constraints`` imposes (44) (None: as the paper, for the biped alone only);
    ``friction_coefficient`` bounds every impulsive reaction to its friction cone (None: as
    the paper, unbounded, the friction each needs is reported); ``ankle_impulses`` reads
    the ankle impulses by (22)/(29) (``"cop"``, the paper's), with the centre of pressure
    anywhere under the sole (``"sole"``) or free (``"free"``); ``shooting``: the BVP's flow,
    compiled or its numpy reference twin ``"complex_step"`` (the same root, tested)."""
    model = model or build_model(device, payload_mass=payload_mass, inertia_reading=inertia_reading)
    check_step(model, step_length, step_period)
    if ankle_impulses not in ANKLE_IMPULSES:  # before the BVP's seconds
        raise ValueError(f"unknown ankle_impulses {ankle_impulses!r}; valid: {', '.join(ANKLE_IMPULSES)}")
    bvp = BallisticBVP(model, step_length, step_period, trunk_angle=trunk_angle, shooting=shooting)
    motion = bvp.solve(warm_start=warm_start)
    return with_double_support(
        GaitSolution(model, step_length, step_period, motion, None),
        assisted_joints,
        knee_constraints=knee_constraints,
        friction_coefficient=friction_coefficient,
        ankle_impulses=ankle_impulses,
    )
