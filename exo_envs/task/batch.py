"""The whole gait step of ImpulsiveWalk-v0 for N envs in one compiled, parallel kernel:
the double support (eqs. 21-29; velocity actions solved for their impulses), the energy
(33, 41), the margins of the checks (43, 44), the single support on the exact engine
(:func:`exo_envs.sim.exact_kernel.single_support_kernel`), its end state, and an engine's noise and
drift after it; then the graded violations, the task's terms and the reward, as arrays over
the envs (:func:`exo_envs.task.reward.compose_rewards`).

The plain reference twin is :class:`exo_envs.task.BallisticStep` with
:class:`exo_envs.sim.ExactEngine` (``tests/task`` compare the two); the single env and the
vector env both step through :class:`GaitStepBatch`, so they are bit-identical.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from exo_envs.model.compiled_double_support import ANKLE_CODES, DS
from exo_envs.model.coordinates import relabel_legs
from exo_envs.model.impulses import MARGIN_TOLERANCE, friction_required
from exo_envs.sim.exact import ExactEngine
from exo_envs.sim.exact_kernel import EVENTS, REASONS

from .batch_kernel import Flag, Out, gait_step_batch, gait_step_kernel
from .reward import UNIT_SCALES, compose_named, dead_band, graded_violation
from .step_outcome import TARGET_TERMS

__all__ = ["BatchOutcome", "GaitStepBatch", "Out"]


REACTIONS = ("I_r1^-", "I_r2", "I_r2^+")


@dataclass
class BatchOutcome:
    """One gait step of N envs, as arrays over the envs (the fields of
    :class:`exo_envs.task.StepOutcome`, the reward and its terms)."""

    out: np.ndarray  # (n, Out.SIZE), the kernel's rows
    check_names: tuple
    checks: np.ndarray  # (n, checks) margins, >= 0 holds
    penalties: dict  # name -> (n,) graded violations and target terms
    friction: dict  # name -> (n,) the friction coefficient each reaction needs
    admissible: np.ndarray
    touchdown: np.ndarray
    reward: np.ndarray
    terms: dict  # the reward's terms, name -> (n,)
    terminated: np.ndarray

    def column(self, start, size=None) -> np.ndarray:
        return self.out[:, start] if size is None else self.out[:, start : start + size]

    @property
    def x(self) -> np.ndarray:
        return self.column(Out.X, 7)

    @property
    def xdot(self) -> np.ndarray:
        return self.column(Out.XD, 7)

    @property
    def W(self) -> np.ndarray:
        return self.column(Out.W_DS) + self.column(Out.W_SS)

    @property
    def event(self) -> np.ndarray:
        return self.column(Out.EVENT).astype(int)

    def arrays(self) -> dict:
        """The step's info entries as arrays over the envs (Gymnasium's vector convention
        without the masks: every env has every entry)."""
        ds = Out.DOUBLE_SUPPORT
        return {
            "W_ss": self.column(Out.W_SS),
            "W_ds": self.column(Out.W_DS),
            "W": self.W,
            "W_device": self.column(Out.W_DEVICE),
            "penalties": self.penalties,
            "checks": dict(zip(self.check_names, self.checks.T)),
            "admissible": self.admissible,
            "friction_required": self.friction,
            "knee_hyperextension": self.column(Out.HYPER),
            "projection_distance": np.zeros(len(self.out)),
            "projection_feasible": np.ones(len(self.out), bool),
            "event": np.asarray(EVENTS)[self.event],
            "reason": np.asarray(REASONS)[self.event],
            "step_duration": self.column(Out.DURATION),
            "step_length": self.column(Out.STEP_LENGTH),
            "impulses_minus": self.column(ds + DS.IM, 6),
            "impulses_plus": self.column(ds + DS.IP, 6),
            "reaction_impulses": {
                name: self.column(ds + start, 2) for name, start in zip(REACTIONS, (DS.R1, DS.R2, DS.R2P))
            },
            **self.terms,
        }

    def info(self, i: int) -> dict:
        """Env i's info entries, as the single env gives them (floats, dicts of floats)."""
        ds, row, event = Out.DOUBLE_SUPPORT, self.out[i], int(self.out[i, Out.EVENT])
        return {
            "W_ss": float(row[Out.W_SS]),
            "W_ds": float(row[Out.W_DS]),
            "W": float(row[Out.W_DS] + row[Out.W_SS]),
            "W_device": float(row[Out.W_DEVICE]),
            "penalties": {k: float(v[i]) for k, v in self.penalties.items()},
            "checks": {k: float(v) for k, v in zip(self.check_names, self.checks[i])},
            "admissible": bool(self.admissible[i]),
            "friction_required": {k: float(v[i]) for k, v in self.friction.items()},
            "knee_hyperextension": float(row[Out.HYPER]),
            "projection_distance": 0.0,
            "projection_feasible": True,
            "event": EVENTS[event],
            "reason": REASONS[event],
            "step_duration": float(row[Out.DURATION]),
            "step_length": float(row[Out.STEP_LENGTH]),
            "impulses_minus": row[ds + DS.IM : ds + DS.IM + 6].copy(),
            "impulses_plus": row[ds + DS.IP : ds + DS.IP + 6].copy(),
            "reaction_impulses": {
                name: row[ds + s : ds + s + 2].copy() for name, s in zip(REACTIONS, (DS.R1, DS.R2, DS.R2P))
            },
            **{k: float(v[i]) for k, v in self.terms.items()},
        }


class GaitStepBatch:
    """The compiled gait step of one env config (:class:`exo_envs.task.BallisticStep`) for N
    envs, each with its own model (its engine's parameters) under model randomisation."""

    def __init__(self, step, engine: ExactEngine, config, num_envs: int):
        c = config
        self.step, self.engine, self.num_envs = step, engine, int(num_envs)
        braked = step.braked
        self.flags = np.zeros(Flag.SIZE, np.int64)
        self.flags[Flag.BRAKED] = int(braked)
        self.flags[Flag.ANKLE] = ANKLE_CODES[step.ankle_impulses]
        self.flags[Flag.VELOCITY] = int(step.action_mode == "velocity")
        self.flags[Flag.KNEE_CONSTRAINTS] = int(not braked)
        self.flags[Flag.NOISE] = int(c.step_noise_scale > 0)
        self.scales = np.array([step.impulse_scale, step.velocity_scale, float(c.step_noise_scale)])
        self.joints = np.asarray(step.action_joints, np.int64)
        self.unknowns = np.asarray(step.impulse_unknowns, np.int64)
        self.S = np.ascontiguousarray(step.start_rate_basis, float)
        self.masks = np.array([*step.human_masks, *step.device_masks], float)
        self.n_margins = len(step.margin_names)
        self.check_names = step.check_names
        self.clearance_tolerance = step.clearance_tolerance
        self.friction_coefficient = step.friction_coefficient
        self.tolerances = (float(c.step_length_tolerance), float(c.step_period_tolerance))
        self.step_period = step.step_period
        n = self.num_envs
        self.h, self.n_max = engine.h, engine.n_max
        self.buffers = engine.buffers(n)
        self.out = np.zeros((n, Out.SIZE))
        # the rows of each env's model: the engine's parameters, the gait's start rates, L
        self.P = np.tile(engine.P, (n, 1))
        self.start = np.tile(step.nominal.start_rates, (n, 1))
        self.step_length = np.full(n, step.step_length)

    def set_model(self, i: int, step, engine: ExactEngine) -> None:
        """Row i's model (model randomisation: the episode's drawn gait step and engine)."""
        if (engine.h, engine.n_max) != (self.h, self.n_max):
            raise ValueError("one batch needs one integration grid (h, n_max)")
        self.P[i], self.start[i], self.step_length[i] = engine.P, step.nominal.start_rates, step.step_length

    def run(self, X, XD, actions, Z, drift, steps_walked, weights, rows=None) -> BatchOutcome:
        """The gait step of the envs ``rows`` (all if None) from (X, XD) with checked actions,
        noise normals Z (n, 5) and drifts (n, 10) or None; ``steps_walked`` counts this step.
        Raises ``ValueError`` if a velocity action asks for start rates no impulses reach."""
        sel = slice(None) if rows is None else rows
        P, start = self.P[sel], self.start[sel]
        n = len(X)
        out, bufs = self.out[:n], tuple(b[:n] for b in self.buffers)  # a subset: the leading rows
        D = np.zeros((n, 0)) if drift is None else drift
        args = (self.S, self.joints, self.unknowns, self.flags, self.scales)
        if n == 1:
            gait_step_kernel(
                X[0], XD[0], actions[0], P[0], start[0], *args, Z[0], D[0], self.masks, self.h, self.n_max,
                tuple(b[0] for b in bufs), out[0],
            )  # fmt: skip
        else:
            gait_step_batch(X, XD, actions, P, start, *args, Z, D, self.masks, self.h, self.n_max, bufs, out)
        bad = out[:, Out.RESIDUAL] > 1e-6
        if np.any(bad):
            raise ValueError(
                f"no impulses reach the asked start rates in env(s) {np.where(bad)[0].tolist()} "
                f"(residual {out[bad, Out.RESIDUAL].max():.2e})"
            )
        return self._outcome(out, self.step_length[sel], steps_walked, weights)

    def trace(self, i: int, x0: np.ndarray) -> dict:
        """Row i's recorded single support in paper coordinates (the engine's trace), from the
        pre-impact state x0 it started from (before relabelling)."""
        return self.engine.result(relabel_legs(x0), *(b[i] for b in self.buffers), True).trace

    def _outcome(self, out, step_length, steps_walked, weights) -> BatchOutcome:
        m = self.n_margins
        event = out[:, Out.EVENT].astype(int)
        touchdown = event == 1
        margins = np.concatenate(
            [
                out[:, Out.MARGINS : Out.MARGINS + m],
                out[:, [Out.MIN_RY]],
                self.clearance_tolerance - out[:, [Out.SCUFF]],
            ],
            axis=1,
        )
        scales = np.r_[np.ones(m), [UNIT_SCALES[name] for name in self.check_names[m:]]]
        graded = graded_violation(margins, scales)
        penalties = dict(zip(self.check_names, graded.T))
        ds = Out.DOUBLE_SUPPORT
        reactions = [out[:, ds + s : ds + s + 2] for s in (DS.R1, DS.R2, DS.R2P)]
        friction = {name: friction_required(r) for name, r in zip(REACTIONS, reactions)}
        friction["single support"] = out[:, Out.FRICTION].copy()
        if self.friction_coefficient is not None:
            mu = self.friction_coefficient
            cone = sum(np.maximum(0.0, np.abs(r[:, 0]) - mu * r[:, 1]) for r in reactions)
            single = np.where(np.isfinite(out[:, Out.FRICTION]), out[:, Out.FRICTION] - mu, 0.0)
            penalties["friction_cone"] = cone + np.maximum(0.0, single)
        L_tol, T_tol = self.tolerances
        offsets = (  # BallisticStep.target's terms
            dead_band(out[:, Out.STEP_LENGTH], step_length, L_tol, UNIT_SCALES["step_length_off"]),
            dead_band(out[:, Out.DURATION], self.step_period, T_tol, UNIT_SCALES["step_period_off"]),
            UNIT_SCALES["touchdown_height_off"] * np.abs(out[:, Out.TOUCHDOWN_HEIGHT]),
        )
        target = {name: np.where(touchdown, v, 0.0) for name, v in zip(TARGET_TERMS, offsets)}
        admissible = touchdown & np.all(margins >= -MARGIN_TOLERANCE, axis=1)
        W = out[:, Out.W_DS] + out[:, Out.W_SS]
        reward, terms, terminated = compose_named(W, penalties, target, weights, ~touchdown, steps_walked)
        return BatchOutcome(
            out, self.check_names, margins, {**penalties, **target}, friction, admissible, touchdown, reward, terms,
            terminated,
        )  # fmt: skip
