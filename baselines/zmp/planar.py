"""Planar cross-check of Aoustin & Formalskii 2017 and Soliman et al.: Soliman et al.'s sagittal
ZMP gait (eqs. 13 and 15, the x equations) drives Aoustin & Formalskii 2017's planar biped,
fully actuated with continuous torques, at that paper's (L, T); its energy per step by eq.
(31)'s integrand, sum |Gamma_i thetadot_i| dt, beside the ballistic gait's W (alone and with the
exoskeleton).

The step: single support t_s = T - t_d, then a double support of t_d (both ankles fixed), so a
step lasts T as the ballistic one does; v_m is solved so that the generator's step k_x t_d is
L; the COM height is constant, ``COM_DROP`` below the ballistic boundary configuration's
(straight legs at x(0)), the trunk at the ballistic gait's angle, the swing ankle on the generator's quintic
with its lift. Joint angles by Newton on those 4 conditions, rates and accelerations by
central differences (1 ms), torques by inverse dynamics: A xddot + h = J_r1^T r1 + D Gamma
(eq. 2) in single support, least-norm torques with both reactions in double support.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.optimize import brentq

from exo_envs.gait.zmp import ZMPGait
from exo_envs.model.chain import PlanarChain
from exo_envs.model.coordinates import D, joint_variables, to_pinocchio
from exo_envs.model.gait import TRUNK_ANGLE, boundary_configurations
from exo_envs.model.geometry import joint_positions, stance_state
from exo_envs.model.parameters import build_model
from exo_envs.model.pinocchio_model import PinocchioBiped

DOUBLE_SUPPORT = 0.05
"""s: t_d of the planar ZMP gait (the ballistic gait's double support is instantaneous)."""
SAMPLE = 1e-3
"""s between samples of the joint trajectories."""
STEP = 2
"""The generator's step whose single and double support are measured (steady state)."""
COM_DROP = 0.05
"""m the COM is kept below its height at the ballistic x(0): at the LIPM's speed the COM
starts a single support further behind the stance ankle (v_m t_s / 2) than straight legs
reach at x(0)'s height."""


@dataclass
class PlanarZMPStep:
    """One step of the ZMP gait on the planar biped."""

    device: str
    t: np.ndarray
    x: np.ndarray  # (n, 7) paper coordinates
    torques: np.ndarray  # (n, 6) Gamma_1..Gamma_6 (N m)
    reactions: np.ndarray  # (n, 2) stance ankle's ground reaction (N)
    W: float  # J: integral of sum |Gamma_i thetadot_i|
    W_by_joint: np.ndarray  # (6,)
    W_double_support: float  # J: the part of W in the double support
    cop: (
        np.ndarray
    )  # (n,) m: the stance foot's centre of pressure ahead of the ankle in single support, l_x of eq. (17)
    v_m: float

    def cop_outside(self, model) -> float:
        """Share of the single support whose centre of pressure is off the sole (heel to toe)."""
        c = self.cop[np.isfinite(self.cop)]
        return float(np.mean((c < -model.foot.heel) | (c > model.foot.toe)))


def _com(pin_biped: PinocchioBiped, x: np.ndarray) -> np.ndarray:
    c = pin.centerOfMass(pin_biped.pin_model, pin_biped.data, to_pinocchio(x))
    return np.array([c[0], c[2]])


def planar_zmp_step(device: str, step_length: float = 0.5, step_period: float = 0.5) -> PlanarZMPStep:
    """The torques and energy of one steady step (see the module docstring)."""
    model = build_model(device)
    pin_biped, chain = PinocchioBiped(model), PlanarChain.from_model(model)
    x0, _ = boundary_configurations(model, step_length)
    z_b = _com(pin_biped, x0)[1] - COM_DROP
    t_s = step_period - DOUBLE_SUPPORT

    def gait_for(v_m):
        return ZMPGait(v_m=v_m, t_s=t_s, t_d=DOUBLE_SUPPORT, z_b=z_b, swing_height=0.05, gravity=model.gravity)

    v_m = brentq(lambda v: gait_for(v).step_length - step_length, 1e-3, 5.0, xtol=1e-12)
    gait = gait_for(v_m)
    ly = model.foot.ankle_height
    t0 = STEP * gait.period
    t = t0 + np.arange(0.0, step_period + SAMPLE / 2, SAMPLE)
    stance_x = gait.foothold(STEP)[0]
    # phases and targets inside the step: its last sample belongs to the double support
    tq = np.clip(t, t0 + 1e-9, t0 + step_period - 1e-9)
    single = np.array([gait.phase(tk)[1] for tk in tq])
    q = x0[:4] + np.array([0.05, -0.05, 0.05, -0.05])  # knees a little bent: off the singular straight legs
    xs = []
    for tk in tq:
        swing_side = "right" if gait.stance_side(tk) == "left" else "left"
        swing = gait.feet(tk)[swing_side][0]
        target = np.array([gait.com(tk)[0, 0] - stance_x, z_b, swing[0] - stance_x, ly + swing[2]])

        def residual(qq):
            x, _ = stance_state(model, np.r_[qq, TRUNK_ANGLE], np.zeros(5))
            return np.r_[_com(pin_biped, x), joint_positions(model, x)["ankle_2"]] - target

        for _ in range(200):  # Levenberg-Marquardt: the straight legs of x(0) are singular
            r = residual(q)
            if np.abs(r).max() < 1e-11:
                break
            J = np.stack([(residual(q + e) - residual(q - e)) / 2e-7 for e in np.eye(4) * 1e-7], axis=1)
            step = np.linalg.solve(J.T @ J + 1e-10 * np.eye(4), J.T @ r)
            q = q - step * min(1.0, 0.1 / np.abs(step).max())
        else:
            raise RuntimeError(
                f"the planar ZMP gait's kinematics did not converge at t = {tk:.3f} s "
                f"(residual {np.abs(r).max():.1e} m): the COM height or the step is out of reach"
            )
        xs.append(stance_state(model, np.r_[q, TRUNK_ANGLE], np.zeros(5))[0])
    x = np.array(xs)
    xd, xdd = np.gradient(x, SAMPLE, axis=0), np.gradient(np.gradient(x, SAMPLE, axis=0), SAMPLE, axis=0)
    terms = chain.terms(x, xd)
    b = np.einsum("nij,nj->ni", terms.A, xdd) + terms.h
    torques, reactions = np.zeros((len(t), 6)), np.zeros((len(t), 2))
    for i in range(len(t)):
        if single[i]:  # [J1^T, D_1..5] [r1; Gamma_1..5] = A xddot + h
            sol = np.linalg.solve(np.hstack([terms.J1[i].T, D[:, :5]]), b[i])
            reactions[i], torques[i, :5] = sol[:2], sol[2:]
        else:  # least-norm torques, both reactions free
            K = np.hstack([terms.J1[i].T, terms.J2[i].T, D])
            W = np.diag(np.r_[np.full(4, 1e-8), np.ones(6)])  # reactions cost (almost) nothing
            sol = W @ K.T @ np.linalg.solve(K @ W @ K.T, b[i])
            reactions[i], torques[i] = sol[:2], sol[4:]
    power = np.abs(torques * joint_variables(xd))
    W_by_joint = np.trapezoid(power, t, axis=0)
    W_ds = float(np.trapezoid(power[~single].sum(axis=1), t[~single]))
    cop = np.where(single, (torques[:, 4] - ly * reactions[:, 0]) / reactions[:, 1], np.nan)  # eq. (17) for l_x
    return PlanarZMPStep(device, t - t0, x, torques, reactions, float(W_by_joint.sum()), W_by_joint, W_ds, cop, v_m)
