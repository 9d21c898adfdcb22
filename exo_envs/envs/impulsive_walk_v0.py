"""ImpulsiveWalk-v0: walk the biped one ballistic step at a time with impulsive torques.

One env step is one gait step: the instantaneous double support (impulses I^-, passive
inelastic impact, impulses I^+; seed 000 eqs. 21-29, computed with the Pinocchio model at
the touchdown configuration) followed by one ballistic single support until touchdown, a
fall or a time limit, simulated by one of two engines:

- ``engine="exact"`` (default, :class:`exo_envs.sim.ExactEngine`): the BVP's own equations
  (11)-(18) and integrator, compiled; its flow is the reference solver's to round-off, so
  the solver's optimum is this env's optimum;
- ``engine="pybullet"`` (:class:`exo_envs.sim.BipedWorld`): the same URDF in PyBullet, a
  physics engine with its own contact and constraint solver, for realism checks.

Action space
    ``Box(-1, 1, (n,))``, the impulse magnitudes of sub-phases 1 and 3 in units of
    ``impulse_scale`` N m s. Biped alone (n = 8): ``[I1-, I2-, I3-, I4-, I1+, I2+, I3+, I4+]``
    (knee 1, hip 1, hip 2, knee 2; leg 1 is the hind leg that takes off). With the
    exoskeleton (n = 6): ``[I2-, I3-, I4-, I1+, I2+, I3+]``: the brakes (I1- before, I4+ after
    the impact) follow the lock constraints. With ``ankle_impulses="cop"`` (the paper's) the
    ankle impulses follow the COP rule (eqs. 22, 29) and are not actions; with ``"sole"`` or
    ``"free"`` they are two more actions, ``[..., I5-, I6+]`` (the hind ankle before, the front
    ankle after the impact), and under ``"sole"`` their centres of pressure must lie under
    the soles (checks). ``env.action_labels`` names them; ``env.impulses_from_action`` and
    ``env.action_from_impulses`` convert.

    ``action_mode="velocity"``: the action is ``[a_u, a_I]``. ``a_u`` (4 with the
    exoskeleton: dq1 = dq2, dq3, dq4, dq5; 5 alone) offsets the next single support's start
    joint rates from the periodic gait's by ``velocity_scale`` rad/s per unit; the env finds
    impulses of (21)-(29) that start it so, the point of that solution set whose impulses
    are nearest ``a_I * impulse_scale`` (the impulse layout above; zero action: the
    periodic gait's start with the least-norm impulses). The policy then chooses where the
    next step starts and how to pay for it, not the impulses' exact values.

    For ``device="actuated"`` the impulses at ``assisted_joints`` are
    the device's, the rest the human's.

Observation space
    ``Box(float32, (14,))``, the state just before double support in the stance leg's frame
    (paper coordinates, leg 1 = stance): ``q1..q5`` (rad), ``dq1..dq5`` (rad/s), hip velocity
    ``(dx, dy)`` (m/s), step progress ``k / max_steps``, and the last step's duration over
    ``step_period``. Values are clipped to the finite bounds (flag in ``info``).
    ``obs_mode="relative"``: ``Box(float32, (13,))``, the same state minus the periodic
    gait's pre-impact state, times ``relative_obs_scale`` (per rad, rad/s, m/s), and the
    duration minus 1, without the progress: zero on the gait, so an untrained network with
    zero biases acts zero there.

Admissibility
    ``info["admissible"]`` is the paper's a-posteriori checks (sections 3.3-3.4), nothing
    else: the step ends in a touchdown; vertical ground reaction r1y > 0 all through the
    single support; the swing sole over the ground (down to ``clearance_tolerance``); (43):
    I_r1y^-, I_r2y, I_r2y^+ >= 0, V_2y^- <= 0, V_1y >= 0; and, for the biped alone, (44):
    no knee velocity hyperextends through the double support. Each margin is in
    ``info["checks"]`` (>= 0 holds). The paper assumes no slip: the friction coefficient
    each impulsive reaction and the single support need is ``info["friction_required"]``;
    it is a constraint only if ``friction_coefficient`` is set. Knee hyperextension during
    the single support is reported (``info["knee_hyperextension"]``, rad), not judged.

    ``project_impulses=True`` makes the double support's checks hard instead of priced: the
    asked impulses (or, in the velocity mode, the impulse targets' point of the solution set)
    are replaced by the nearest ones whose double support meets (43), (44) (and the soles'
    COP under ``"sole"``); their margins are affine in the impulses, so this is a small QP.
    ``info["projection_distance"]`` (N m s) says how far it moved them,
    ``info["projection_feasible"]`` whether the checks could be met (if not, the asked
    impulses are used). The single support's checks stay graded penalties.

Reward
    ``-(W_ds + W_ss)`` of the step in joules, the human's energy (eqs. 31, 33, 41; for the
    actuated device the device's is ``info["W_device"]``), minus ``penalty_weight`` times the
    sum of the graded violations of exactly the checks above (each in ``info["penalties"]``):
    negative vertical reaction impulses (N s) or reaction in single support (kN), the feet's
    velocities of (43) (m/s), the knee velocities of (44) (rad/s), the sole below the
    tolerance (0.1 mm); the friction cone's excess if ``friction_coefficient`` is set; minus
    ``penalty_weight`` times the step length (cm) and period (10 ms) off target beyond their
    dead bands and the swing sole's height at touchdown (0.1 mm, no dead band) (the task:
    walk at (L, T) from the paper's x(T), both soles on the ground;
    ``info["reward_target"]``). Without the last term a policy lands up to
    ``ground_tolerance`` off the ground in a configuration that is not the paper's (PPO
    from scratch found one 0.9 mm low that costs 248 J instead of 302 J). A step that ends
    the episode by a fall or a blow-up pays ``fall_penalty`` J for each step it leaves
    unwalked (itself included), so that falling early never pays. Terms:
    ``info["reward_energy"]``, ``["reward_penalty"]``, ``["reward_target"]``,
    ``["reward_fall"]``.

Starting state
    The nominal pre-impact state of the periodic ballistic gait at (step_length,
    step_period), from the reference BVP, with the joint rates multiplied by
    ``1 + reset_noise_scale * N(0, 1)`` (seeded by ``reset(seed=...)``).

Episode end
    Terminated on a fall, a simulator blow-up (``info["reason"]``) or a single support that
    reaches ``max_step_time_factor * step_period`` without touchdown; truncated after
    ``max_steps`` gait steps.

Arguments
    {arguments}

    The table is made from :class:`ImpulsiveWalkConfig`, the frozen config behind the kwargs
    (``env.unwrapped.config``). Every argument is checked at ``make``: an unknown name is a
    ``TypeError``, a value out of range a ``ValueError`` naming the valid range.

Version history
    v0: initial version (PyBullet single support, friction cone and scuff in the admissible
    flag). Changed in place before any release: ``engine="exact"`` the default, the flag the
    paper's checks only (``friction_coefficient=None``, ``clearance_tolerance``),
    ``ankle_impulses`` and ``action_mode``; results of the PyBullet era are not comparable
    (README says which engine each number used).
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from exo_envs.gait import periodic_gait
from exo_envs.gait.bvp import start_rate_basis
from exo_envs.model.coordinates import D, relabel_legs
from exo_envs.model.double_support import I5, I6, IM, IP, DoubleSupportProblem
from exo_envs.model.energy import JOINT_GROUPS, device_joint_masks, human_joint_masks, impulse_work, split_work
from exo_envs.model.gait import check_step
from exo_envs.model.geometry import STICK_FIGURE_STYLES, joint_positions, stance_state, stick_figure_lines
from exo_envs.model.linear_equations import nearest_feasible
from exo_envs.model.impulses import (ANKLE_IMPULSES, COP_MARGIN_NAMES, KNEE_MARGIN_NAMES, MARGIN_NAMES,
                                    MARGIN_TOLERANCE, cop_margins, DoubleSupport, double_support,
                                    impulse_margins, reaction_frictions)
from exo_envs.model.parameters import DEVICES, INERTIA_READINGS, build_model
from exo_envs.model.pinocchio_model import PinocchioBiped
from exo_envs.sim import BipedWorld, ExactEngine

from .action_checks import checked_action
from .config import EnvConfig, arg
from .rendering import PolylineRenderer

ENGINES = ("exact", "pybullet")
ACTION_MODES = ("impulses", "velocity")
OBS_MODES = ("absolute", "relative")

OBS_LOW = np.array([-np.pi] * 5 + [-50.0] * 5 + [-10.0, -10.0, 0.0, 0.0], np.float32)
OBS_HIGH = np.array([np.pi] * 5 + [50.0] * 5 + [10.0, 10.0, 1.0, 5.0], np.float32)


def _positive(v, c):
    return v > 0


def _non_negative(v, c):
    return v >= 0


@dataclass(frozen=True)
class ImpulsiveWalkConfig(EnvConfig):
    """The kwargs of ImpulsiveWalk-v0 (all but ``render_mode``), checked."""

    ENV_NAME = "ImpulsiveWalk-v0"
    device: str = arg("passive", "", "'none', 'passive' (braked stance knee), 'actuated'", choices=DEVICES)
    assisted_joints: tuple = arg((), "", "subset of 'hip', 'knee', 'ankle' (actuated only)", choices=JOINT_GROUPS)
    payload_mass: float = arg(40.0, "kg", "on the trunk, 0.1 m above the hip", check=_non_negative, valid=">= 0 kg")
    step_length: float = arg(0.5, "m", "L of the task and of the start gait", check=_positive, valid="> 0 m")
    step_period: float = arg(0.5, "s", "T", check=_positive, valid="> 0 s")
    max_steps: int = arg(20, "", "gait steps per episode", check=lambda v, c: v >= 1 and float(v).is_integer(),
                         valid="a whole number >= 1")
    reset_noise_scale: float = arg(0.0, "", "relative noise on the start rates", check=lambda v, c: 0 <= v <= 1,
                                   valid="in [0, 1]")
    engine: str = arg("exact", "", "'exact' or 'pybullet'", choices=ENGINES)
    time_step: float = arg(5e-4, "s", "PyBullet's physics step", check=lambda v, c: 0 < v <= c.step_period / 50,
                           valid="in (0, step_period / 50]")
    impulse_scale: float = arg(50.0, "N m s", "impulse per action unit", check=_positive, valid="> 0 N m s")
    friction_coefficient: float | None = arg(None, "", "None: no slip (the paper); a number imposes the cone",
                                             check=_positive, valid="None or > 0", optional=True)
    penalty_weight: float = arg(100.0, "J", "per unit of graded violation", check=_non_negative, valid=">= 0")
    ground_tolerance: float = arg(1e-2, "m", "sole-ground distance at which a fully extended swing knee touches "
                                  "down", check=lambda v, c: 0 < v < 0.1, valid="in (0, 0.1) m")
    clearance_tolerance: float = arg(2e-3, "m", "how far the swing sole may dip before touchdown and pass (the "
                                     "nominal gaits dip 1.3-1.5 mm in their last 25 ms)",
                                     check=lambda v, c: 0 <= v < 0.1, valid="in [0, 0.1) m")
    step_length_tolerance: float = arg(0.01, "m", "dead band of the step-length term", check=_non_negative,
                                       valid=">= 0 m")
    step_period_tolerance: float = arg(0.02, "s", "dead band of the step-period term", check=_non_negative,
                                       valid=">= 0 s")
    max_step_time_factor: float = arg(2.0, "", "a single support times out at this x T",
                                      check=lambda v, c: 1 < v <= 10, valid="in (1, 10]")
    fall_penalty: float = arg(1000.0, "J", "per unwalked step", check=_non_negative, valid=">= 0 J")
    inertia_reading: str = arg("text", "", "'text' or 'centroidal' (Table 1)", choices=INERTIA_READINGS)
    ankle_impulses: str = arg("cop", "", "'cop', 'sole' or 'free' (see actions)", choices=ANKLE_IMPULSES)
    action_mode: str = arg("impulses", "", "'impulses' or 'velocity'", choices=ACTION_MODES)
    velocity_scale: float = arg(0.5, "rad/s", "per action unit (velocity mode)", check=_positive, valid="> 0 rad/s")
    obs_mode: str = arg("absolute", "", "'absolute' or 'relative'", choices=OBS_MODES)
    relative_obs_scale: float = arg(100.0, "", "gain of the relative observations", check=_positive, valid="> 0")
    project_impulses: bool = arg(False, "", "replace the asked impulses by the nearest that meet the double "
                                 "support's checks (43), (44) (see Admissibility)", choices=(False, True))

    def __post_init__(self):
        super().__post_init__()
        if self.assisted_joints and self.device != "actuated":
            raise ValueError("assisted_joints needs device='actuated'")


def _violation(margin: float, scale: float) -> float:
    """Graded violation of a check whose margin must be >= 0 (round-off forgiven)."""
    return scale * max(0.0, -margin - MARGIN_TOLERANCE) if np.isfinite(margin) else 0.0


class ImpulsiveWalkEnv(gym.Env):
    """See the module docstring."""

    metadata = {"render_modes": ["rgb_array", "rgb_array_list"], "render_fps": 30}

    def __init__(self, render_mode: str | None = None, **kwargs):
        self.config = c = ImpulsiveWalkConfig.for_env(self, render_mode, **kwargs)
        device, assisted, step_length, step_period = c.device, c.assisted_joints, c.step_length, c.step_period
        self.model = build_model(device, payload_mass=c.payload_mass, inertia_reading=c.inertia_reading)
        check_step(self.model, step_length, step_period)
        self.device, self.assisted = device, assisted
        self.step_length, self.step_period = float(step_length), float(step_period)
        self.max_steps, self.reset_noise_scale = int(c.max_steps), float(c.reset_noise_scale)
        self.render_mode, self.impulse_scale = render_mode, float(c.impulse_scale)
        self.friction_coefficient = None if c.friction_coefficient is None else float(c.friction_coefficient)
        self.penalty_weight = float(c.penalty_weight)
        self.clearance_tolerance = float(c.clearance_tolerance)
        self.max_step_time = c.max_step_time_factor * step_period
        self.fall_penalty = float(c.fall_penalty)
        self.step_length_tolerance, self.step_period_tolerance = c.step_length_tolerance, c.step_period_tolerance
        self.braked = self.model.has_exoskeleton
        self.human_masks = human_joint_masks(device if device != "actuated" else "passive", assisted)
        self.device_masks = device_joint_masks(self.braked, self.human_masks)
        # actions: indices into (I^-_1..4, I^+_1..4) that are not brakes
        self.ankle_impulses, self.action_mode = c.ankle_impulses, c.action_mode
        self.action_joints = [i for i in range(8) if not (self.braked and i in (0, 7))]
        n_impulses = len(self.action_joints) + (2 if c.ankle_impulses != "cop" else 0)
        # velocity mode: the next step's start rates dq = S (u_nominal + velocity_scale a_u)
        self.start_rates = start_rate_basis(self.braked)
        self.velocity_scale = float(c.velocity_scale)
        n_rates = self.start_rates.shape[1] if c.action_mode == "velocity" else 0
        self.action_space = gym.spaces.Box(-1.0, 1.0, (n_rates + n_impulses,), np.float32)
        self.obs_mode, self.relative_obs_scale = c.obs_mode, float(c.relative_obs_scale)
        self.project_impulses, self.last_projection = bool(c.project_impulses), (0.0, True)
        self.obs_low, self.obs_high = (OBS_LOW, OBS_HIGH) if c.obs_mode == "absolute" else (
            np.full(13, -1e3, np.float32), np.full(13, 1e3, np.float32))
        self.observation_space = gym.spaces.Box(self.obs_low, self.obs_high, dtype=np.float32)
        nominal = periodic_gait(self.model, self.step_length, self.step_period)
        self.nominal_x, self.nominal_xdot_b = nominal.x[-1].copy(), nominal.final_velocity.copy()
        self.nominal_xdot_a = nominal.initial_velocity.copy()
        self.nominal_start_rates = np.linalg.lstsq(self.start_rates, self.nominal_xdot_a[:5], rcond=None)[0]
        self.pin = PinocchioBiped(self.model)
        if c.engine == "exact":
            self.sim = ExactEngine(self.model, self.step_period, self.max_step_time, c.ground_tolerance)
            self.world = None
        else:
            self.world = BipedWorld(self.model, time_step=c.time_step, ground_tolerance=c.ground_tolerance)
        self.x = self.xdot = None
        self.stance_leg, self.k, self.last_duration = 1, 0, step_period
        self.last_trace = None

    # --- gymnasium API ----------------------------------------------------------------------
    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x = self.nominal_x.copy()
        xd = self.nominal_xdot_b.copy()
        if self.reset_noise_scale > 0:
            xd[:5] *= 1 + self.reset_noise_scale * self.np_random.standard_normal(5)
        self.xdot = self.pin.with_stance_foot_at_rest(self.x, xd)
        self.stance_leg, self.k, self.last_duration = 1, 0, self.step_period
        obs, clipped = self._observation()
        return obs, {"obs_clipped": clipped}

    def step(self, action):
        ds, x_next, xdot_next, clipped = self.begin_step(action)
        return self.end_step(ds, self._single_support(x_next, xdot_next), clipped)

    def begin_step(self, action):
        """The double support of :meth:`step`: the checked action's impulses (eqs. 21-29) and
        the next single support's start (legs relabelled). A vector env runs the single
        supports of many envs in one batch between this and :meth:`end_step`."""
        if self.x is None:
            raise RuntimeError("call reset() before step()")
        a, clipped = checked_action(action, self.action_space)
        if self.action_mode == "velocity":
            impulses = self.impulses_for_start(*self._split_velocity_action(a))
        elif self.project_impulses:
            impulses = self.admissible_impulses(a * self.impulse_scale)
        else:
            impulses = self.impulses_from_action(a)
        ds = self.double_support(*impulses)
        # the front leg becomes the stance leg: relabel, move the stance foot
        self.stance_leg = 3 - self.stance_leg
        return ds, relabel_legs(self.x), relabel_legs(ds.xdot_a), clipped

    def end_step(self, ds: DoubleSupport, ss, clipped: bool):
        """The rest of :meth:`step` once the single support ``ss`` is simulated: the new
        state, the energy, the checks, the reward and ``info``."""
        self.last_trace = ss.trace
        self.x, self.xdot, self.last_duration = ss.x, ss.xdot, ss.duration
        self.k += 1
        W_ds, W_device = self.energy(ds)
        W = W_ds + ss.W_ss
        checks = self.checks(ds, ss)
        penalties = {name: _violation(v, scale) for name, (v, scale) in checks.items()}
        touchdown = ss.event == "touchdown"
        friction = self._friction_required(ds, ss)
        if self.friction_coefficient is not None:
            penalties["friction_cone"] = max(0.0, max(friction.values()) - self.friction_coefficient)
        target = {
            "step_length_off": 100.0 * max(0.0, abs(ss.step_length - self.step_length) - self.step_length_tolerance),
            "step_period_off": 100.0 * max(0.0, abs(ss.duration - self.step_period) - self.step_period_tolerance),
            "touchdown_height_off": 1e4 * abs(self.touchdown_height(ss.x)),
        } if touchdown else dict.fromkeys(("step_length_off", "step_period_off", "touchdown_height_off"), 0.0)
        penalty = float(sum(penalties.values()))
        reward_penalty = -self.penalty_weight * penalty
        reward_target = -self.penalty_weight * float(sum(target.values()))
        terminated = not touchdown
        truncated = (not terminated) and self.k >= self.max_steps
        # a fall is charged the steps it leaves unwalked, so that falling never pays
        reward_fall = -self.fall_penalty * (self.max_steps - self.k + 1) if terminated else 0.0
        reward = -W + reward_penalty + reward_target + reward_fall
        obs, obs_clipped = self._observation()
        if not np.isfinite(reward):
            reward, terminated = -self.fall_penalty * (self.max_steps + 1), True
        info = {
            "W_ss": ss.W_ss, "W_ds": W_ds, "W": W, "W_device": W_device,
            "reward_energy": -W, "reward_penalty": reward_penalty, "reward_target": reward_target,
            "reward_fall": reward_fall, "penalties": {**penalties, **target},
            "checks": {name: v for name, (v, _) in checks.items()},
            "admissible": touchdown and all(v >= -MARGIN_TOLERANCE for v, _ in checks.values()),
            "friction_required": friction, "knee_hyperextension": ss.knee_hyperextension,
            "action_clipped": clipped, "obs_clipped": obs_clipped,
            "projection_distance": self.last_projection[0], "projection_feasible": self.last_projection[1],
            "event": ss.event, "reason": ss.reason, "step_duration": ss.duration, "step_length": ss.step_length,
            "impulses_minus": ds.impulses_minus, "impulses_plus": ds.impulses_plus,
            "reaction_impulses": {"I_r1^-": ds.reaction_minus, "I_r2": ds.reaction_impact, "I_r2^+": ds.reaction_plus},
            "stance_leg": self.stance_leg,
        }
        return obs, float(reward), terminated, truncated, info

    def _single_support(self, x, xdot):
        if self.world is None:
            return self.sim.single_support(x, xdot)
        self.world.set_state(x, xdot, self.stance_leg)
        return self.world.single_support(self.step_period, self.max_step_time, record_every=4)

    def render(self):
        """``"rgb_array"``: the biped at the current (pre-impact) state; ``"rgb_array_list"``:
        the frames of the last single support at ``render_fps`` (Gymnasium's RecordVideo
        then makes a real-time video of the walk)."""
        if self.render_mode == "rgb_array":
            return self.draw(self.x, f"step {self.k}")
        if self.render_mode == "rgb_array_list":
            return self.step_frames(self.metadata["render_fps"])
        return None

    def step_frames(self, fps: float = 30.0) -> list[np.ndarray]:
        """Frames of the last single support at ``fps`` (for a video of the walk; both
        engines record the trace it needs)."""
        trace = self.last_trace or {}
        if not len(trace.get("t", ())):
            return []
        t = np.asarray(trace["t"])
        picks = np.searchsorted(t, np.arange(0.0, t[-1], 1.0 / fps))
        return [self.draw(trace["x"][min(i, len(t) - 1)], f"step {self.k}, t = {t[min(i, len(t) - 1)]:.2f} s")
                for i in picks]

    def draw(self, x: np.ndarray, title: str = "") -> np.ndarray:
        """An RGB image of configuration ``x`` (paper coordinates, leg 1 the stance leg), the
        camera on the hip (:class:`exo_envs.envs.rendering.PolylineRenderer`)."""
        if getattr(self, "_renderer", None) is None:
            self._renderer = PolylineRenderer([dict(lw=2, **s) for s in STICK_FIGURE_STYLES])
        return self._renderer.frame(stick_figure_lines(self.model, x), float(x[5]), title)

    def close(self):
        if getattr(self, "world", None) is not None:
            self.world.close()
            self.world = None

    # --- public accessors for planners, recorders and tests -----------------------------------
    @property
    def pre_impact_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of x and xdot just before the next double support, in full precision (the
        observation is float32: too coarse for the biped alone's unstable step)."""
        return self.x.copy(), self.xdot.copy()

    def place(self, q: np.ndarray, dq: np.ndarray) -> None:
        """Put the env at the pre-impact joint state (q1..q5, dq1..dq5), the hip where the
        current stance foot puts it and moving with it at rest (for finite differences of a
        planner's action; the episode's counters are left as they are)."""
        stance_x = joint_positions(self.model, self.x)["ankle_1"][0]
        self.x, self.xdot = stance_state(self.model, np.asarray(q, float), np.asarray(dq, float), stance_x)

    # --- the action layout ------------------------------------------------------------------
    def impulses_from_action(self, action):
        """(I^-_1..4, I^+_1..4, ankle impulses (I5^-, I6^+) or None) in N m s of an action in
        [-1, 1]^n (brakes and, under ``ankle_impulses="cop"``, the ankles are not actions)."""
        a = np.asarray(action, dtype=np.float64) * self.impulse_scale
        impulses = np.zeros(8)
        impulses[self.action_joints] = a[:len(self.action_joints)]
        ankle = tuple(a[len(self.action_joints):]) if self.ankle_impulses != "cop" else None
        return impulses[:4], impulses[4:], ankle

    def action_from_impulses(self, impulses_minus, impulses_plus) -> np.ndarray:
        """The action (float64, clipped to [-1, 1]) of the impulses I^- and I^+ (6 each, N m s)."""
        both = np.concatenate([np.asarray(impulses_minus)[:4], np.asarray(impulses_plus)[:4]])
        a = both[self.action_joints]
        if self.ankle_impulses != "cop":
            a = np.concatenate([a, [impulses_minus[4], impulses_plus[5]]])
        return np.clip(a / self.impulse_scale, -1.0, 1.0)

    def _split_velocity_action(self, a):
        n = self.start_rates.shape[1]
        w = self.start_rates @ (self.nominal_start_rates + self.velocity_scale * np.asarray(a[:n]))
        return w, np.asarray(a[n:]) * self.impulse_scale

    def impulses_for_start(self, start_rates, impulse_target):
        """The impulses (as :meth:`impulses_from_action` returns them) that take the current
        pre-impact state to a next single support starting with joint rates ``start_rates``
        (dq1..dq5, next step's labels, the new stance foot at rest): of the solution set of
        (21)-(29), the point whose action impulses are nearest ``impulse_target`` (N m s;
        zero: the least-norm impulses; with ``project_impulses``, the nearest point that meets
        the double support's checks). Raises ``ValueError`` if no impulses reach it."""
        xdot_a = self.pin.with_stance_foot_at_rest(relabel_legs(self.x), np.r_[start_rates, 0.0, 0.0])
        problem = self.double_support_problem(xdot_a)
        u0, N, residual = problem.affine_solutions()
        if residual > 1e-6:
            raise ValueError(f"no impulses reach the asked start rates (residual {residual:.2e})")
        idx = self._impulse_unknowns
        t = np.asarray(impulse_target) - u0[idx]
        p = np.linalg.lstsq(N[idx], t, rcond=None)[0]
        if self.project_impulses:  # the nearest point of the solution set that meets the checks
            p_free, (p, feasible) = p, nearest_feasible(N[idx], t, lambda r: problem.constraints(u0 + N @ r))
            self.last_projection = (float(np.linalg.norm(N[idx] @ (p - p_free))), feasible)
        u = u0 + N @ p
        ankle = (float(u[I5][0]), float(u[I6][0])) if self.ankle_impulses != "cop" else None
        return u[IM].copy(), u[IP].copy(), ankle

    def admissible_impulses(self, asked: np.ndarray):
        """``project_impulses``: of the impulses (the action layout, N m s), those nearest
        ``asked`` whose double support meets (43), and (44) alone, and the soles' COP under
        ``"sole"`` (the margins are affine in the impulses: a small QP,
        :func:`exo_envs.model.linear_equations.nearest_feasible`); the asked ones when no
        impulses meet them. As :meth:`impulses_from_action` returns them; the distance (N m s)
        and whether the checks could be met go to ``info``."""
        z, feasible = nearest_feasible(np.eye(len(asked)), asked, lambda z: self.double_support_margins(
            self.double_support(*self.impulses_from_action(z / self.impulse_scale))))
        self.last_projection = (float(np.linalg.norm(z - asked)), feasible)
        return self.impulses_from_action(z / self.impulse_scale)

    def double_support_problem(self, xdot_a: np.ndarray, x=None, xdot=None, **options) -> DoubleSupportProblem:
        """Eqs. (21)-(29) from the pre-impact state (x, xdot) (default: the current one) to
        the next single support's start ``xdot_a`` (next step's labels), in this env's ankle
        reading; ``options``: more fields of the problem (e.g. ``friction_coefficient``)."""
        x, xdot = (self.x, self.xdot) if x is None else (x, xdot)
        J1, J2 = self.pin.ankle_jacobians(x)
        f = self.model.foot
        return DoubleSupportProblem(self.pin.mass_matrix(x), J1, J2, xdot, relabel_legs(xdot_a), self.braked,
                                    f.heel, f.toe, f.ankle_height, ankle_impulses=self.ankle_impulses, **options)

    @property
    def _impulse_unknowns(self) -> list[int]:
        """Indices in the double support's unknowns of the action impulses, in action order."""
        starts = [IM.start + i if i < 4 else IP.start + i - 4 for i in self.action_joints]
        return starts + ([I5.start, I6.start] if self.ankle_impulses != "cop" else [])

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

    # --- physics of the double support and admissibility ------------------------------------
    def double_support(self, I_minus_1to4, I_plus_1to4, ankle_impulses=None) -> DoubleSupport:
        """Sub-phases 1-3 (eqs. 21-29) at the current pre-impact state with the given joint
        impulses (and ankle impulses I5^-, I6^+ unless the COP rule gives them)."""
        x = self.x
        J1, J2 = self.pin.ankle_jacobians(x)
        return double_support(self.pin.mass_matrix(x), J1, J2, self.xdot, I_minus_1to4, I_plus_1to4, self.braked,
                              self.model.foot, ankle_impulses)

    def energy(self, ds: DoubleSupport) -> tuple[float, float]:
        """W_ds of the human (eq. 33 alone, 41 with the exoskeleton) and of the actuated
        device, for the double support ``ds`` from the current pre-impact velocity."""
        w1 = impulse_work(ds.impulses_minus, self.xdot @ D, ds.xdot_minus @ D)
        w3 = impulse_work(ds.impulses_plus, ds.xdot_plus @ D, ds.xdot_a @ D)
        return float(split_work(w1, w3, self.human_masks)), float(split_work(w1, w3, self.device_masks))

    def checks(self, ds: DoubleSupport, ss) -> dict[str, tuple[float, float]]:
        """The paper's a-posteriori checks of one gait step as (margin, unit scale): the
        check holds when the margin is >= 0; margin x scale is the graded violation."""
        names = MARGIN_NAMES + (KNEE_MARGIN_NAMES if not self.braked else ())
        names += COP_MARGIN_NAMES if self.ankle_impulses == "sole" else ()
        # N s, m/s, rad/s, and N m s for the centres of pressure under the soles
        out = {name: (float(v), 1.0) for name, v in zip(names, self.double_support_margins(ds))}
        out["r1y > 0 (single support)"] = (float(ss.min_vertical_reaction), 1e-3)  # kN
        out["swing sole over the ground"] = (self.clearance_tolerance - ss.scuff_depth, 1e4)  # 0.1 mm
        return out

    def double_support_margins(self, ds: DoubleSupport) -> np.ndarray:
        """The margins of the double support's checks: (43), (44) for the biped alone, the
        soles' centres of pressure under ``"sole"`` (>= 0 holds)."""
        margins = impulse_margins(ds.J1, ds.J2, ds.xdot_minus, ds.xdot_plus, ds.reaction_minus,
                                  ds.reaction_impact, ds.reaction_plus, knee_constraints=not self.braked)
        if self.ankle_impulses != "sole":
            return margins
        return np.r_[margins, cop_margins(ds.impulses_minus[4], ds.reaction_minus, ds.impulses_plus[5],
                                          ds.reaction_plus, self.model.foot)]

    def touchdown_height(self, x) -> float:
        """The swing sole's height above the ground in the configuration ``x`` (paper
        coordinates, stance leg 1), m: zero at the paper's x(T), where both soles are flat
        on the ground (section 3.1)."""
        return float(joint_positions(self.model, x)["ankle_2"][1] - self.model.foot.ankle_height)

    @staticmethod
    def _friction_required(ds: DoubleSupport, ss) -> dict[str, float]:
        """|I_x| / I_y of each impulsive reaction and max |r_x| / r_y of the single support."""
        out = reaction_frictions(ds.reaction_minus, ds.reaction_impact, ds.reaction_plus)
        out["single support"] = float(ss.max_friction_ratio)
        return out

    def _observation(self):
        state = np.concatenate([self.x[:5], self.xdot[:5], self.xdot[5:7]])
        if self.obs_mode == "absolute":
            obs = np.r_[state, self.k / self.max_steps, self.last_duration / self.step_period]
        else:
            nominal = np.concatenate([self.nominal_x[:5], self.nominal_xdot_b[:5], self.nominal_xdot_b[5:7]])
            obs = np.r_[self.relative_obs_scale * (state - nominal), self.last_duration / self.step_period - 1.0]
        obs = obs.astype(np.float32)
        low, high = self.obs_low, self.obs_high
        clipped = bool(np.any(obs < low) or np.any(obs > high) or not np.all(np.isfinite(obs)))
        obs = np.clip(np.nan_to_num(obs, nan=0.0, posinf=high.max(), neginf=low.min()), low, high)
        return obs, clipped


__doc__ = __doc__.replace("{arguments}", ImpulsiveWalkConfig.arguments_table(
    extra=(("render_mode", "str", "None", "", "None, 'rgb_array', 'rgb_array_list'"),)).replace("\n", "\n    "))
