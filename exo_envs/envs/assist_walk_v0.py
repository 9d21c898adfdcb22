"""AssistWalk-v0: the biped in a wearable walking-assist device (seed 001) walks by
impulsive torques of its own joints and of the device's assisted joints at each
instantaneous double support; the single supports are ballistic (eqs. 7-8, Gamma = 0).

One env step is one gait step: the double support (sub-phases 1-3, eqs. 9-14) from the
action's impulses, then the next ballistic single support on the exact engine
(:class:`exo_envs.sim.assist.AssistEngine`) to the paper's step time T.

Action space
    ``Box(-1, 1, (2 n_a,), float64)``: the impulses (``impulse_scale`` N m s per unit) of the
    n_a actuated joints, first sub-phase 1 (I^-, before the impact) then sub-phase 3 (I^+,
    after it). The actuated joints are the six human ones theta_1..theta_6 (stance ankle,
    knee, hip, swing hip, knee, ankle) and the device's of ``assisted_joints``
    (:data:`exo_envs.model.assist.double_support.DISTRIBUTIONS`); :attr:`action_labels`
    names them. float64: the ballistic step is a knife edge (see ImpulsiveWalk-v0).

Observation space
    ``Box(float32, (29,))``: the 13 absolute angles and 15 rates of the pre-impact state
    (paper coordinates, section 2.2: stance leg 1), and the step progress k / max_steps.

Reward
    ``-W^b`` (eq. 17, the human's energy; ``criterion="human"``) or ``-(W^b + W^ad)``
    (eq. 19; ``criterion="total"``), minus ``penalty_weight`` times the graded violations
    of the checks (``info["penalties"]``): the sign constraints of section 4 (N s, m/s),
    r_1y > 0 through the single support (kN), the swing sole under the ankle over the
    ground (0.1 mm), the ZMP inside the stance sole (cm); and of the task, both soles on
    the ground at T as in x(T): the swing sole's height (0.1 mm), its foot's angle (deg),
    the step length beyond a 1 cm dead band (cm); a fall pays ``fall_penalty`` J per step
    it leaves unwalked. Terms: ``info["reward_energy"]``, ``["reward_penalty"]``,
    ``["reward_target"]``, ``["reward_fall"]``.

Starting state
    The periodic step's pre-impact state, its rates times ``1 + reset_noise_scale N(0, 1)``
    and projected onto the constraints (stance foot and loops).

Episode end
    Terminated by a fall or a blow-up (``info["reason"]``); truncated after ``max_steps``.

Arguments
    {arguments}

    Made from :class:`AssistWalkConfig` (``env.unwrapped.config``); an unknown name is a
    ``TypeError``, a value out of range a ``ValueError`` naming the range.

Engines: ``"exact"`` (:class:`exo_envs.sim.assist.AssistEngine`, the BVP's own flow) and
``"pybullet"`` (:class:`exo_envs.sim.assist_world.AssistWorld`, the tree with its loops and
stance foot welded by ``createConstraint``; its first-order integration drifts:
``benchmarks/assist_agreement.py``). The ZMP check is the exact engine's only.

Version history
    v0: initial version.
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from exo_envs.gait.assist import periodic_assist_step
from exo_envs.model.assist import JOINT_NAMES, AssistParameters, AssistTree, relabel_legs
from exo_envs.model.assist.double_support import (CONSTRAINT_NAMES, DISTRIBUTIONS, FC, FM, IM, IP, N_UNKNOWNS, R2, RM,
                                                  RP, XM, XP, FP, AssistDoubleSupport, impulsive_response)
from exo_envs.model.assist.parameters import D, Q7
from exo_envs.sim.assist import AssistEngine
from exo_envs.sim.assist_world import AssistWorld

from .action_checks import checked_action
from .config import EnvConfig, arg
from .rendering import PolylineRenderer

CRITERIA = ("human", "total")
ENGINES = ("exact", "pybullet")


@dataclass(frozen=True)
class AssistWalkConfig(EnvConfig):
    """The kwargs of AssistWalk-v0 (all but ``render_mode``), checked."""

    ENV_NAME = "AssistWalk-v0"
    assisted_joints: str = arg("knees", "", "the distribution of the device's impulses", choices=tuple(DISTRIBUTIONS))
    criterion: str = arg("human", "", "'human': eq. (17); 'total': eq. (19)", choices=CRITERIA)
    step_length: float = arg(0.45, "m", "L of the periodic step", check=lambda v, c: v > 0, valid="> 0 m")
    step_period: float = arg(0.5, "s", "T, the single support's duration", check=lambda v, c: v > 0, valid="> 0 s")
    max_steps: int = arg(20, "", "gait steps per episode", check=lambda v, c: v >= 1 and float(v).is_integer(),
                         valid="a whole number >= 1")
    reset_noise_scale: float = arg(0.0, "", "relative noise on the start rates", check=lambda v, c: 0 <= v <= 1,
                                   valid="in [0, 1]")
    impulse_scale: float = arg(20.0, "N m s", "impulse per action unit", check=lambda v, c: v > 0, valid="> 0 N m s")
    penalty_weight: float = arg(100.0, "J", "per unit of graded violation", check=lambda v, c: v >= 0, valid=">= 0 J")
    fall_penalty: float = arg(1000.0, "J", "per unwalked step", check=lambda v, c: v >= 0, valid=">= 0 J")
    device_knee_flexion: float = arg(float(np.deg2rad(15.0)), "rad", "the device-leg reading (AssistParameters)",
                                     check=lambda v, c: 0 < v < np.pi / 2, valid="in (0, pi/2) rad")
    engine: str = arg("exact", "", "'exact' or 'pybullet' (the tree, welded loops)", choices=ENGINES)
    time_step: float = arg(5e-4, "s", "PyBullet's physics step", check=lambda v, c: 0 < v <= c.step_period / 50,
                           valid="in (0, step_period / 50]")


class AssistWalkEnv(gym.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, render_mode: str | None = None, **kwargs):
        self.config = c = AssistWalkConfig.for_env(self, render_mode, **kwargs)
        self.params = AssistParameters(device_knee_flexion=float(c.device_knee_flexion))
        self.tree = AssistTree.from_parameters(self.params)
        self.motion = periodic_assist_step(self.params, float(c.step_length), float(c.step_period))  # ValueError if none
        self.engine_name = c.engine
        self.engine = (AssistEngine(self.tree, float(c.step_period)) if c.engine == "exact"
                       else AssistWorld(self.tree, float(c.step_period), float(c.time_step)))
        self.assisted_joints, self.criterion = c.assisted_joints, c.criterion
        self.assisted = DISTRIBUTIONS[c.assisted_joints]
        self.actuated = tuple(range(6)) + tuple(self.assisted)
        self.step_length, self.max_steps = float(c.step_length), int(c.max_steps)
        self.reset_noise_scale, self.impulse_scale = float(c.reset_noise_scale), float(c.impulse_scale)
        self.penalty_weight, self.fall_penalty = float(c.penalty_weight), float(c.fall_penalty)
        self.render_mode = render_mode
        n = len(self.actuated)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (2 * n,), np.float64)
        high = np.r_[np.full(13, np.pi), np.full(15, 50.0), 1.0].astype(np.float32)
        self.observation_space = gym.spaces.Box(-high, high, dtype=np.float32)
        self.nominal_x, self.nominal_xdot = self.motion.x[-1].copy(), self.motion.final_velocity.copy()
        self.x = self.xdot = None
        self.k = 0

    # --- the action layout -------------------------------------------------------------------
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

    # --- Gymnasium API -----------------------------------------------------------------------
    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        x, xdot = self.nominal_x.copy(), self.nominal_xdot.copy()
        if self.reset_noise_scale > 0:
            xdot = xdot * (1 + self.reset_noise_scale * self.np_random.standard_normal(15))
            C, _ = self.engine.dynamics.constraints(x, xdot)
            _, _, Vt = np.linalg.svd(C)
            N = Vt[C.shape[0]:].T
            xdot = N @ (N.T @ xdot)  # back onto the stance foot's and the loops' constraints
        self.x, self.xdot, self.k = x, xdot, 0
        self._last_trace = None
        return self._observation(), {}

    def double_support(self, I_minus, I_plus) -> tuple[AssistDoubleSupport, np.ndarray]:
        """Sub-phases 1-3 (eqs. 9-14) from the current pre-impact state and the impulses:
        the problem at this state and the unknown vector u it solves."""
        x, xb = self.x, self.xdot
        A = self.tree.mass_matrix(x)
        Jr1, _ = self.tree.foot_constraint(x, xb, 1)
        Jr2, _ = self.tree.foot_constraint(x, xb, 2)
        Jl, _ = self.tree.loop_constraints(x, xb)
        xm, lam1 = impulsive_response(A, np.vstack([Jr1, Jl]), A @ xb + D @ I_minus)  # (9)-(10)
        xp, lam2 = impulsive_response(A, np.vstack([Jl, Jr2]), A @ xm)  # (11)-(13)
        xa, lam3 = impulsive_response(A, np.vstack([Jl, Jr2]), A @ xp + D @ I_plus)  # (14)
        u = np.zeros(N_UNKNOWNS)
        u[XM], u[IM], u[RM], u[FM] = xm, I_minus, lam1[:3], lam1[3:]
        u[XP], u[FC], u[R2] = xp, lam2[:6], lam2[6:]
        u[IP], u[FP], u[RP] = I_plus, lam3[:6], lam3[6:]
        return AssistDoubleSupport(A, Jr1, Jr2, Jl, xb, xa, self.assisted), u

    def step(self, action):
        if self.x is None:
            raise RuntimeError("call reset() before step()")
        a, clipped = checked_action(action, self.action_space)
        problem, u = self.double_support(*self.impulses_from_action(a))
        W_b, W_ad = (float(w) for w in problem.works(u))
        ss = self.engine.single_support(relabel_legs(self.x), relabel_legs(problem.xdot_after))
        self._last_trace = ss.trace
        self.x, self.xdot, self.k = ss.x, ss.xdot, self.k + 1
        checks = self.checks(problem, u, ss)
        penalties = {name: max(0.0, -v) * scale for name, (v, scale) in checks.items()}
        walked = ss.event == "touchdown"
        target = {
            "touchdown_height_off": 1e4 * abs(self.tree.point(ss.x, "swing_sole")[1]),  # 0.1 mm
            "foot_angle_off": float(np.rad2deg(abs(ss.x[Q7]))),  # deg
            "step_length_off": 100.0 * max(0.0, abs(ss.step_length - self.step_length) - 0.01),  # cm
        } if walked else dict.fromkeys(("touchdown_height_off", "foot_angle_off", "step_length_off"), 0.0)
        cost = W_b + (W_ad if self.criterion == "total" else 0.0)
        terminated = not walked
        truncated = walked and self.k >= self.max_steps
        reward_penalty = -self.penalty_weight * float(sum(penalties.values()))
        reward_target = -self.penalty_weight * float(sum(target.values()))
        reward_fall = -self.fall_penalty * (self.max_steps - self.k + 1) if terminated else 0.0
        reward = -cost + reward_penalty + reward_target + reward_fall
        if not np.isfinite(reward):
            reward, terminated = -self.fall_penalty * (self.max_steps + 1), True
        info = {
            "W_b": W_b, "W_ad": W_ad, "W": W_b + W_ad, "reward_energy": -cost, "reward_penalty": reward_penalty,
            "reward_target": reward_target, "reward_fall": reward_fall, "penalties": {**penalties, **target},
            "checks": {name: v for name, (v, _) in checks.items()},
            "admissible": walked and all(v >= -1e-9 for v, _ in checks.values()),
            "event": ss.event, "reason": ss.reason, "step_length": ss.step_length, "action_clipped": clipped,
            "impulses_minus": u[IM].copy(), "impulses_plus": u[IP].copy(),
        }
        return self._observation(), float(reward), terminated, truncated, info

    def checks(self, problem: AssistDoubleSupport, u: np.ndarray, ss) -> dict[str, tuple[float, float]]:
        """Margins (>= 0 holds) and the scale of their graded violation."""
        out = {name: (float(v), 1.0) for name, v in zip(CONSTRAINT_NAMES, problem.constraints(u))}
        out["r1y > 0 (single support)"] = (ss.min_vertical_reaction, 1e-3)  # kN
        out["swing sole over the ground"] = (-ss.scuff_depth, 1e4)  # 0.1 mm
        if "zmp_margin" in ss.trace:  # the exact engine's (PyBullet's foot wrench is not read)
            out["ZMP inside the stance sole"] = (ss.trace["zmp_margin"], 100.0)  # cm
        return out

    def close(self):
        if isinstance(self.engine, AssistWorld):
            self.engine.close()

    def _observation(self) -> np.ndarray:
        obs = np.r_[self.x[:13], self.xdot, self.k / self.max_steps].astype(np.float32)
        obs = np.nan_to_num(obs, nan=0.0)
        return np.clip(obs, self.observation_space.low, self.observation_space.high)

    def render(self):
        """``"rgb_array"``: the human legs (black) and the device legs (blue) at the current
        (pre-impact) state, the camera on the hip."""
        if self.render_mode != "rgb_array" or self.x is None:
            return None
        if getattr(self, "_renderer", None) is None:
            self._renderer = PolylineRenderer([dict(ls=ls, color=color, lw=lw) for ls in ("-", "--")
                                               for color, lw in (("k", 2), ("tab:blue", 3))] + [dict(color="k", lw=3)],
                                              ylim=(-0.1, 1.7))
        pt = {n: self.tree.point(self.x, n) for n in self.tree.landmarks}
        lines = [np.array([pt[f"{side}_{n}"] for n in names] + ([pt["hip"]] if human else []))
                 for side in ("stance", "swing")
                 for human, names in ((True, ("toe", "heel", "ankle", "knee")), (False, ("ankle", "device_knee", "seat_joint")))]
        lines.append(np.array([pt["stance_seat_joint"], pt["head"]]))
        return self._renderer.frame(lines, float(pt["hip"][0]), f"step {self.k}")

__doc__ = __doc__.replace("{arguments}", AssistWalkConfig.arguments_table(
    extra=(("render_mode", "str", "None", "", "None or 'rgb_array'"),)).replace("\n", "\n    "))
