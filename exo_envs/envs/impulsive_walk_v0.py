"""ImpulsiveWalk-v0: walk the biped one ballistic step at a time with impulsive torques.

One env step is one gait step: the instantaneous double support (impulses I^-, passive
inelastic impact, impulses I^+; seed 000 eqs. 21-29, computed with the Pinocchio model at
the touchdown configuration) followed by one ballistic single support simulated in
PyBullet (:class:`exo_envs.sim.BipedWorld`) until touchdown, a fall or a time limit.

Action space
    ``Box(-1, 1, (n,))``, the impulse magnitudes of sub-phases 1 and 3 in units of
    ``impulse_scale`` N m s. Biped alone (n = 8): ``[I1-, I2-, I3-, I4-, I1+, I2+, I3+, I4+]``
    (knee 1, hip 1, hip 2, knee 2; leg 1 is the hind leg that takes off). With the
    exoskeleton (n = 6): ``[I2-, I3-, I4-, I1+, I2+, I3+]``: the brakes (I1- before, I4+ after
    the impact) follow the lock constraints. The ankle impulses follow the COP rule (eqs. 22,
    29) and are not actions. For ``device="actuated"`` the impulses at ``assisted_joints`` are
    the device's, the rest the human's.

Observation space
    ``Box(float32, (14,))``, the state just before double support in the stance leg's frame
    (paper coordinates, leg 1 = stance): ``q1..q5`` (rad), ``dq1..dq5`` (rad/s), hip velocity
    ``(dx, dy)`` (m/s), step progress ``k / max_steps``, and the last step's duration over
    ``step_period``. Values are clipped to the finite bounds (flag in ``info``).

Reward
    ``-(W_ds + W_ss)`` of the step in joules, the human's energy (eqs. 31, 33, 41; for the
    actuated device the device's is ``info["W_device"]``), minus ``penalty_weight`` times the
    sum of graded admissibility violations (each also in ``info["penalties"]``):
    negative vertical reaction impulses (N s) or reaction in single support (kN), swing
   foot moving up before impact / rear foot moving down after it (eq. 43, m/s), knee
    hyperextension (eq. 44, rad/s and rad), friction cone exceeded (coefficient above
    ``friction_coefficient``), scuffing (mm), step length (cm) and period (10 ms) off target
    beyond their tolerances; and a step that ends the episode by a fall or a blow-up pays
    ``fall_penalty`` J for each step it leaves unwalked (itself included), so that falling
    early never pays. Terms: ``info["reward_energy"]``, ``["reward_penalty"]``,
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
    ``device`` ("none", "passive", "actuated"), ``assisted_joints`` (subset of "hip", "knee",
    "ankle"; actuated only), ``payload_mass`` (kg), ``step_length`` (m), ``step_period`` (s),
    ``max_steps`` (20), ``reset_noise_scale`` (0), ``render_mode`` (None or "rgb_array"),
    ``time_step`` (PyBullet, 5e-4 s), ``impulse_scale`` (50 N m s), ``friction_coefficient``
    (0.8), ``penalty_weight`` (100 J per unit), ``ground_tolerance`` (1e-2 m: the swing sole's distance to the ground at which a fully
    extended swing knee touches down), ``step_length_tolerance`` (0.01 m) and
    ``step_period_tolerance`` (0.02 s) (dead bands of the step penalties),
    ``max_step_time_factor`` (2), ``fall_penalty`` (1000 J per unwalked step),
    ``inertia_reading`` ("text").

Version history
    v0: initial version.
"""

from __future__ import annotations

import functools
import inspect
import math
import numbers

import gymnasium as gym
import numpy as np

from exo_envs.model.coordinates import D, relabel_legs
from exo_envs.model.energy import JOINT_GROUPS, device_joint_masks, human_joint_masks, impulse_work
from exo_envs.model.gait import check_step
from exo_envs.model.impulses import passive_impact, sub_phase_1, sub_phase_3
from exo_envs.model.parameters import DEVICES, build_model
from exo_envs.model.pinocchio_model import PinocchioBiped
from exo_envs.sim import BipedWorld

OBS_LOW = np.array([-np.pi] * 5 + [-50.0] * 5 + [-10.0, -10.0, 0.0, 0.0], np.float32)
OBS_HIGH = np.array([np.pi] * 5 + [50.0] * 5 + [10.0, 10.0, 1.0, 5.0], np.float32)


@functools.lru_cache(maxsize=32)
def nominal_pre_impact_state(device: str, payload_mass: float, step_length: float, step_period: float,
                             inertia_reading: str) -> tuple[tuple, tuple, tuple]:
    """x(T), xdot^b and xdot^a of the periodic ballistic gait (reference BVP)."""
    from baselines.ballistic.bvp import BallisticBVP  # the BVP is the gait's definition (DESIGN.md)

    model = build_model(device, payload_mass=payload_mass, inertia_reading=inertia_reading)
    motion = BallisticBVP(model, step_length, step_period).solve()
    if not motion.converged:
        raise ValueError(f"no periodic ballistic gait at L={step_length} m, T={step_period} s: {motion.message}")
    return tuple(motion.x[-1]), tuple(motion.final_velocity), tuple(motion.initial_velocity)


def _check_numbers(**values):
    """Every numeric kwarg must be a finite real number (a string such as '1e-4' is refused
    here rather than failing obscurely later)."""
    for name, value in values.items():
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
            raise ValueError(f"{name} must be a finite number, got {value!r}")


class ImpulsiveWalkEnv(gym.Env):
    """See the module docstring."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        device: str = "passive",
        assisted_joints: tuple[str, ...] | list[str] = (),
        payload_mass: float = 40.0,
        step_length: float = 0.5,
        step_period: float = 0.5,
        max_steps: int = 20,
        reset_noise_scale: float = 0.0,
        render_mode: str | None = None,
        time_step: float = 5e-4,
        impulse_scale: float = 50.0,
        friction_coefficient: float = 0.8,
        penalty_weight: float = 100.0,
        ground_tolerance: float = 1e-2,
        step_length_tolerance: float = 0.01,
        step_period_tolerance: float = 0.02,
        max_step_time_factor: float = 2.0,
        fall_penalty: float = 1000.0,
        inertia_reading: str = "text",
        **unknown,
    ):
        if unknown:
            valid = [n for n in inspect.signature(type(self).__init__).parameters if n not in ("self", "unknown")]
            raise TypeError(f"unknown kwarg(s) {sorted(unknown)} for ImpulsiveWalk-v0; valid: {', '.join(valid)}")
        if device not in DEVICES:
            raise ValueError(f"unknown device {device!r}; valid: {', '.join(DEVICES)}")
        assisted = tuple(assisted_joints)
        bad = [j for j in assisted if j not in JOINT_GROUPS]
        if bad:
            raise ValueError(f"unknown joint(s) {bad}; valid: {', '.join(JOINT_GROUPS)}")
        if assisted and device != "actuated":
            raise ValueError("assisted_joints needs device='actuated'")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"unknown render_mode {render_mode!r}; valid: None, 'rgb_array'")
        _check_numbers(payload_mass=payload_mass, step_length=step_length, step_period=step_period,
                       max_steps=max_steps, reset_noise_scale=reset_noise_scale, time_step=time_step,
                       impulse_scale=impulse_scale, friction_coefficient=friction_coefficient,
                       penalty_weight=penalty_weight, ground_tolerance=ground_tolerance,
                       step_length_tolerance=step_length_tolerance, step_period_tolerance=step_period_tolerance,
                       max_step_time_factor=max_step_time_factor, fall_penalty=fall_penalty)
        self.model = build_model(device, payload_mass=payload_mass, inertia_reading=inertia_reading)
        check_step(self.model, step_length, step_period)
        for name, value in (("max_steps", max_steps), ("time_step", time_step), ("impulse_scale", impulse_scale)):
            if not value > 0:
                raise ValueError(f"{name} must be > 0, got {value}")
        self.device, self.assisted = device, assisted
        self.step_length, self.step_period = float(step_length), float(step_period)
        self.max_steps, self.reset_noise_scale = int(max_steps), float(reset_noise_scale)
        self.render_mode, self.impulse_scale = render_mode, float(impulse_scale)
        self.friction_coefficient, self.penalty_weight = float(friction_coefficient), float(penalty_weight)
        self.max_step_time = max_step_time_factor * step_period
        self.fall_penalty = float(fall_penalty)
        self.step_length_tolerance, self.step_period_tolerance = step_length_tolerance, step_period_tolerance
        self.braked = self.model.has_exoskeleton
        self.human_masks = human_joint_masks(device if device != "actuated" else "passive", assisted)
        self.device_masks = device_joint_masks(self.braked, self.human_masks)
        # actions: indices into (I^-_1..4, I^+_1..4) that are not brakes
        self.action_joints = [i for i in range(8) if not (self.braked and i in (0, 7))]
        self.action_space = gym.spaces.Box(-1.0, 1.0, (len(self.action_joints),), np.float32)
        self.observation_space = gym.spaces.Box(OBS_LOW, OBS_HIGH, dtype=np.float32)
        xT, xdb, xda = nominal_pre_impact_state(device, float(payload_mass), self.step_length, self.step_period,
                                                inertia_reading)
        self.nominal_x, self.nominal_xdot_b, self.nominal_xdot_a = map(np.array, (xT, xdb, xda))
        self.pin = PinocchioBiped(self.model)
        self.world = BipedWorld(self.model, time_step=time_step, ground_tolerance=ground_tolerance)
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
        if self.x is None:
            raise RuntimeError("call reset() before step()")
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action contains NaN or inf: {a}")
        clipped = bool(np.any(np.abs(a) > 1.0))
        a = np.clip(a, -1.0, 1.0)
        impulses = np.zeros(8)
        impulses[self.action_joints] = a * self.impulse_scale
        ds = self.double_support(impulses[:4], impulses[4:])
        # the front leg becomes the stance leg: relabel, move the stance foot
        x_next, xdot_next = relabel_legs(self.x), relabel_legs(ds["xdot_a"])
        self.stance_leg = 3 - self.stance_leg
        self.world.set_state(x_next, xdot_next, self.stance_leg)
        ss = self.world.single_support(self.step_period, self.max_step_time, record_every=4)
        self.last_trace = ss.trace
        self.x, self.xdot, self.last_duration = ss.x, ss.xdot, ss.duration
        self.k += 1
        penalties = self._penalties(ds, ss)
        W = ds["W_ds"] + ss.W_ss
        penalty = float(sum(penalties.values()))
        reward = -W - self.penalty_weight * penalty
        terminated = ss.event != "touchdown"
        truncated = (not terminated) and self.k >= self.max_steps
        # a fall is charged the steps it leaves unwalked, so that falling never pays
        reward_fall = -self.fall_penalty * (self.max_steps - self.k + 1) if terminated else 0.0
        reward += reward_fall
        obs, obs_clipped = self._observation()
        if not np.isfinite(reward):
            reward, terminated = -1e4, True
        info = {
            "W_ss": ss.W_ss, "W_ds": ds["W_ds"], "W": W, "W_device": ds["W_device"],
            "reward_energy": -W, "reward_penalty": -self.penalty_weight * penalty, "reward_fall": reward_fall,
            "penalties": penalties, "admissible": penalty == 0.0 and ss.event == "touchdown",
            "action_clipped": clipped, "obs_clipped": obs_clipped,
            "event": ss.event, "reason": ss.reason, "step_duration": ss.duration, "step_length": ss.step_length,
            "impulses_minus": ds["I_minus"], "impulses_plus": ds["I_plus"],
            "reaction_impulses": {"I_r1^-": ds["Ir1"], "I_r2": ds["Ir2"], "I_r2^+": ds["Ir2p"]},
            "stance_leg": self.stance_leg,
        }
        return obs, float(reward), terminated, truncated, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from exo_envs.model.geometry import draw_stick_figure

        fig, ax = plt.subplots(figsize=(4, 4), dpi=80)
        draw_stick_figure(ax, self.model, self.x)
        ax.axhline(0.0, color="0.4", lw=0.8)
        hip = self.x[5]
        ax.set_xlim(hip - 1.0, hip + 1.0)
        ax.set_ylim(-0.1, 1.9)
        ax.set_aspect("equal")
        ax.set_title(f"step {self.k}")
        fig.canvas.draw()
        image = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
        plt.close(fig)
        return image

    def close(self):
        if getattr(self, "world", None) is not None:
            self.world.close()
            self.world = None

    # --- physics of the double support and admissibility ------------------------------------
    def double_support(self, I_minus_1to4, I_plus_1to4) -> dict:
        """Sub-phases 1-3 at the current configuration with the given joint impulses."""
        x, f = self.x, self.model.foot
        A = self.pin.mass_matrix(x)
        J1, J2 = self.pin.ankle_jacobians(x)
        xm, Im, Ir1 = sub_phase_1(A, J1, self.xdot, I_minus_1to4, self.braked, f)
        xp, Ir2, I4 = passive_impact(A, J2, xm, self.braked)
        xa, Ip, Ir2p = sub_phase_3(A, J2, xp, I_plus_1to4, self.braked, f)
        w1 = impulse_work(Im, self.xdot @ D, xm @ D)
        w3 = impulse_work(Ip, xp @ D, xa @ D)
        h1, h3 = self.human_masks
        d1, d3 = self.device_masks
        return dict(
            xdot_minus=xm, xdot_plus=xp, xdot_a=xa, I_minus=Im, I_plus=Ip, I4=I4,
            Ir1=Ir1, Ir2=Ir2, Ir2p=Ir2p, J1=J1, J2=J2,
            W_ds=float((w1 * h1).sum() + (w3 * h3).sum()), W_device=float((w1 * d1).sum() + (w3 * d3).sum()),
        )

    def _penalties(self, ds, ss) -> dict[str, float]:
        """Graded violations (0 when admissible) of the step's admissibility conditions."""
        neg = lambda v: float(max(0.0, -v))  # noqa: E731
        mu = self.friction_coefficient

        def friction(r):
            return float(max(0.0, abs(r[0]) - mu * r[1])) if r[1] > 0 else float(abs(r[0]))

        p = {
            "reaction_impulse_negative": neg(ds["Ir1"][1]) + neg(ds["Ir2"][1]) + neg(ds["Ir2p"][1]),
            "lift_off": neg(ss.min_vertical_reaction) / 1000.0 if np.isfinite(ss.min_vertical_reaction) else 0.0,
            "swing_foot_up_before_impact": neg(-(ds["J2"][1] @ ds["xdot_minus"])),
            "rear_foot_down_after_impact": neg(ds["J1"][1] @ ds["xdot_plus"]),
            "knee_hyperextension": ss.knee_hyperextension,
            "friction_cone": (friction(ds["Ir1"]) + friction(ds["Ir2"]) + friction(ds["Ir2p"])) / 10.0
            + max(0.0, ss.max_friction_ratio - mu),
            "scuff": 1000.0 * ss.scuff_depth,
            "step_length_off": 100.0 * max(0.0, abs(ss.step_length - self.step_length) - self.step_length_tolerance)
            if ss.event == "touchdown" else 0.0,
            "step_period_off": 100.0 * max(0.0, abs(ss.duration - self.step_period) - self.step_period_tolerance)
            if ss.event == "touchdown" else 0.0,
        }
        if not self.braked:  # eq. (44) for the free knees
            th_m, th_p = ds["xdot_minus"] @ D, ds["xdot_plus"] @ D
            p["knee_hyperextension"] += neg(th_m[0]) + neg(th_m[3]) + neg(th_p[0]) + neg(th_p[3])
        return p

    def _observation(self):
        obs = np.concatenate([self.x[:5], self.xdot[:5], self.xdot[5:7],
                              [self.k / self.max_steps, self.last_duration / self.step_period]]).astype(np.float32)
        clipped = bool(np.any(obs < OBS_LOW) or np.any(obs > OBS_HIGH) or not np.all(np.isfinite(obs)))
        obs = np.clip(np.nan_to_num(obs, nan=0.0, posinf=OBS_HIGH.max(), neginf=OBS_LOW.min()), OBS_LOW, OBS_HIGH)
        return obs, clipped
