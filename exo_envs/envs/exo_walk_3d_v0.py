"""ExoWalk3D-v0: Soliman et al.'s lumped human + exoskeleton (123 kg, 4 joints per leg) walking in
PyBullet at 100 Hz around the ZMP gait + task-prioritised IK plan, balanced by default.

Each env step is one control period of 10 ms (the IK's sampling period T of Table I): the
action sets the 8 joints' position targets, held for ``physics_rate / 100`` physics steps.
The references come from :class:`exo_envs.task.zmp_walk.ZMPWalker`: the plan read on a gait
clock whose rate the balance feedback sets once per step (step timing by the capture point,
``step_timing_gain``; 0 reads the plan at the wall clock). ``servo="torque"`` drives the
joints by a PD around the plan's inverse-dynamics torques; ``"position"`` by PyBullet's stiff
position motors (the paper's open-loop tracking with ``step_timing_gain=0, zmp_passes=0``).
The plan's COM is corrected for the multibody ZMP (``zmp_passes``).

Action space
    ``Box(-1, 1, (8,))``, joints in the Pinocchio model's order (left hip F/E, hip A/A, knee,
    ankle, then right). ``action_mode="residual"``: target = the walker's reference +
    ``action_scale`` x action (rad); action 0 is the balanced expert. ``"absolute"``: the
    action spans each joint's range linearly. A NaN, an inf or a wrong shape raises
    ``ValueError``; an action outside [-1, 1] is clipped (``info["action_clipped"]``).

Disturbances (for training; default off)
    ``target_noise``: white Gaussian noise (rad) on every joint target, fresh every step.
    ``push_max`` > 0: pelvis pushes of 0.1 s, uniform in [``push_min``, ``push_max``] N s, in a
    uniformly random horizontal direction, every U(0.5, 1.5) x ``push_interval`` s
    (``info["push"]``, N s, world x and y, on the step a push begins).

Observation space
    ``Box(35,)`` float32: joint angles (8, rad) and rates (8, rad/s); torso roll, pitch, yaw
    (3, rad); the pelvis's angular (3, rad/s) and linear (3, m/s) velocity in the world; the
    COM minus the plan's COM at this time (3, m); the measured ZMP minus the COM (2, m; 0 in
    the air) and its margin inside the support polygon (1, m; 0 in the air); the gait phase:
    sin and cos of the stride's phase, 1 in single support (else 0), +1 left / -1 right
    stance (4). Each entry is clipped to physical bounds (``OBS_HIGH``: pi rad, 50 rad/s,
    10 m/s, 2 m, ...; ``info["obs_clipped"]``), which a walk stays far within.

Rewards
    Per step: ``exp(-(dx / 0.05 m)^2)`` for the COM's forward position dx off the plan's
    (``info["reward_progress"]``), minus ``energy_weight`` x the actuators' energy of the step,
    sum |tau qdot| dt, J (non-regenerative, as in Aoustin & Formalskii 2017 and Aoustin 2015; ``info["energy"]``), minus
    ``zmp_weight`` x the ZMP's distance outside the support polygon (m), minus ``roll_weight``
    x the torso roll beyond ``roll_tolerance`` (deg), minus ``fall_penalty`` on a fall. Each
    term is in ``info`` (``reward_progress``, ``reward_energy``, ``reward_zmp``, ``reward_roll``,
    ``reward_fall``; composed by :func:`exo_envs.task.reward.compose_rewards`, whose
    ``reward_penalty``, ``reward_target`` and ``reward_cap`` are 0 here).

Starting state
    The plan at mid single support (``exo_envs.gait.zmp_plan.START`` = 0.5 s: the COM at rest
    sideways), its configuration and rates; with ``reset_noise_scale`` the joint angles get
    ``N(0, reset_noise_scale)`` rad.

Episode end
    Terminated on a fall (pelvis below 0.5 m or |roll| above 45 deg); truncated after
    ``duration`` s of walking.

Arguments
    {arguments}

    Made from :class:`ExoWalk3DConfig` (``env.unwrapped.config``); an unknown name is a
    ``TypeError``, a value out of range a ``ValueError`` naming the range.

Version history
    v0: initial version; 2026-12-21: the torque servo, the plan's feedforward and the step
    timing by default (``servo="position", step_timing_gain=0`` is the earlier walk), and the
    disturbance kwargs; 2026-12-22: the multibody ZMP correction of the plan and the step
    timing's dead band by default (``zmp_passes=0, step_timing_dead_band=0`` is the earlier
    walk), and the ``single_support`` kwarg.
"""

from __future__ import annotations

import functools

import gymnasium as gym
import numpy as np

from exo_envs.gait.zmp_plan import START, cached_plan
from exo_envs.sim.exo3d_world import Exo3DWorld
from exo_envs.task.reward import RewardWeights, compose_reward
from exo_envs.task.zmp_walk import (
    CLOCK_MARGIN,
    PUSH_DURATION,
    ZMPWalker,
    push_force,
    push_wait,
    random_push,
)

from .action_checks import checked_action
from .exo_walk_3d_config import CONTROL_PERIOD, OBS_HIGH, PROGRESS_SCALE, ExoWalk3DConfig
from .lifecycle import Lifecycle


class ExoWalk3DEnv(gym.Env):
    """See the module docstring."""

    CONFIG = ExoWalk3DConfig  # its kwargs: ranges, units, randomisations

    metadata = {"render_modes": ["rgb_array"], "render_fps": 100}

    def __init__(self, render_mode: str | None = None, **kwargs):
        self.config = c = ExoWalk3DConfig.for_env(self, render_mode, **kwargs)
        self.render_mode, self.lifecycle = render_mode, Lifecycle(c.ENV_NAME)
        self.plan = cached_plan(
            float(c.hip_width),
            float(c.speed),
            float(c.duration + START + CLOCK_MARGIN),
            int(c.zmp_passes),
            float(c.single_support),
        )
        self.gait = self.plan.gait
        self.substeps = int(round(c.physics_rate * CONTROL_PERIOD))
        from exo_envs.gait.prioritised_ik import PrioritisedIK

        self.ik = PrioritisedIK(self.plan.params)
        self.world = Exo3DWorld(self.plan.params, self.ik.model, c.physics_rate, servo=c.servo)
        self.walker = ZMPWalker(self.plan, c.physics_rate, c.step_timing_gain, c.step_timing_dead_band)
        self.lo, self.hi = self.ik.lo, self.ik.hi
        self.action_space = gym.spaces.Box(-1.0, 1.0, (8,), np.float32)
        self.observation_space = gym.spaces.Box(-OBS_HIGH, OBS_HIGH, dtype=np.float32)
        self.obs_clipped = False
        self.reward_weights = RewardWeights(1.0, c.fall_penalty, 1, fall_charges_steps_left=False)
        self.k0 = int(round(START / CONTROL_PERIOD))
        self.tick = 0
        self.last = None
        self.next_push, self.push, self.push_at = np.inf, np.zeros(2), 0.0

    # --- the action layout ------------------------------------------------------------------
    @property
    def action_labels(self) -> list[str]:
        """The joint each action entry moves."""
        return list(self.world.joint_names)

    def targets_from_action(self, action, q_ref: np.ndarray, v_ref: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The joints' position and rate targets (rad, rad/s) of ``action`` about the walker's
        references ``q_ref``, ``v_ref``."""
        if self.config.action_mode == "residual":
            return q_ref + self.config.action_scale * action, v_ref
        return self.lo + 0.5 * (action + 1.0) * (self.hi - self.lo), np.zeros(8)

    def nominal_action(self) -> np.ndarray:
        """The action that commands the walker's references over the next step (the expert's)."""
        if self.config.action_mode == "residual":
            return np.zeros(8, np.float32)
        q_ref, _ = self.plan.targets(self.time + self.walker.rate * CONTROL_PERIOD)
        return np.clip(2 * (q_ref - self.lo) / (self.hi - self.lo) - 1, -1, 1).astype(np.float32)

    @property
    def time(self) -> float:
        """s: the walk's time on the gait clock (it starts at START)."""
        return self.walker.t

    def _plan_sample(self) -> int:
        """The plan's sample at :attr:`time`."""
        return min(int(round(self.time / CONTROL_PERIOD)), len(self.plan.t) - 1)

    # --- gymnasium API ----------------------------------------------------------------------
    def reset(self, *, seed=None, options=None):
        self.lifecycle.reset()
        super().reset(seed=seed)
        q, v = self.plan.q[self.k0].copy(), self.plan.v[self.k0].copy()
        if self.config.reset_noise_scale > 0:
            q[7:] = np.clip(q[7:] + self.config.reset_noise_scale * self.np_random.standard_normal(8), self.lo, self.hi)
        self.world.reset(q, v, self.plan.t[self.k0])
        self.walker.reset(self.plan.t[self.k0])
        self.tick, self.push, self.push_at = 0, np.zeros(2), 0.0
        self.next_push = push_wait(self.np_random, self.config.push_interval) if self.config.push_max > 0 else np.inf
        self.last = self.world.measure()
        obs = self._observation(self.last)
        return obs, {"obs_clipped": self.obs_clipped}

    def step(self, action):
        self.lifecycle.step()
        action, clipped = checked_action(action, self.action_space)
        c = self.config
        energy, pushed = 0.0, np.zeros(2)
        noise = c.target_noise * self.np_random.standard_normal(8) if c.target_noise else 0.0
        if self.tick * CONTROL_PERIOD >= self.next_push - 1e-9:  # a push begins on this step
            pushed = random_push(self.np_random, c.push_min, c.push_max)
            self.push, self.push_at = pushed, self.tick * self.substeps / c.physics_rate
            self.next_push += PUSH_DURATION + push_wait(self.np_random, c.push_interval)
        targets = functools.partial(self.targets_from_action, action)
        for j in range(self.substeps):  # the physics steps of baselines.zmp.walk.simulate, to the last bit
            force = push_force(self.push, self.push_at, (self.tick * self.substeps + j) / c.physics_rate)
            energy += self.walker.physics_step(self.world, self.lo, self.hi, noise, force, targets)[0]
        self.tick += 1
        m = self.last = self.world.measure()
        self.walker.update(m)
        roll = float(m["rpy"][0])
        fell = m["fell"]
        dx = float(m["com"][0] - self.plan.com_des[self._plan_sample(), 0, 0])
        margin = m["zmp_margin"]
        gains = {
            "progress": float(np.exp(-((dx / PROGRESS_SCALE) ** 2))),
            "zmp": -c.zmp_weight * (max(0.0, -margin) if np.isfinite(margin) else 0.0),
            "roll": -c.roll_weight * max(0.0, abs(roll) - c.roll_tolerance),
        }
        reward, terms, _ = compose_reward(c.energy_weight * energy, {}, {}, self.reward_weights, fell, 1, gains)
        out_of_plan = self.time >= self.plan.t[-1] - CONTROL_PERIOD  # the clock ran CLOCK_MARGIN ahead
        truncated = bool(not fell and (self.tick * CONTROL_PERIOD >= c.duration - 1e-9 or out_of_plan))
        info = {
            **terms,
            "energy": energy,
            "W": energy,
            "com_error_x": dx,
            "zmp": m["zmp"],
            "zmp_margin": margin,
            "torso_roll": roll,
            "torso_yaw": float(m["rpy"][2]),
            "fell": fell,
            "t": self.time,
            "clock_rate": self.walker.rate,
            "push": pushed,
            "admissible": bool(np.isfinite(margin) and margin >= 0 and abs(roll) <= c.roll_tolerance),
            "event": "fall" if fell else "step",
            "action_clipped": clipped,
        }
        self.lifecycle.end(fell, truncated)
        obs = self._observation(m)
        return obs, reward, fell, truncated, {**info, "obs_clipped": self.obs_clipped}

    def _observation(self, m: dict) -> np.ndarray:
        k, t = self._plan_sample(), self.time
        stride = 2 * self.gait.period
        phase = 2 * np.pi * (t % stride) / stride
        _, single, _ = self.gait.phase(t)
        zmp = m["zmp"] - m["com"][:2] if np.isfinite(m["zmp"]).all() else np.zeros(2)
        margin = m["zmp_margin"] if np.isfinite(m["zmp_margin"]) else 0.0
        obs = np.concatenate(
            [
                m["q"][7:],
                m["dq"],
                np.deg2rad(m["rpy"]),
                m["base_angular_velocity"],
                m["base_velocity"],
                m["com"] - self.plan.com_des[k, :, 0],
                zmp,
                [margin],
                [np.sin(phase), np.cos(phase), float(single), 1.0 if self.gait.stance_side(t) == "left" else -1.0],
            ]
        ).astype(np.float32)
        self.obs_clipped = bool(np.any(np.abs(obs) > OBS_HIGH) or not np.all(np.isfinite(obs)))
        return np.clip(np.nan_to_num(obs, nan=0.0), -OBS_HIGH, OBS_HIGH)

    def render(self):
        self.lifecycle.render()
        if self.render_mode == "rgb_array":
            return self.world.camera_image()
        return None

    def close(self):
        if getattr(self, "world", None) is not None:
            self.world.close()
            self.world = None
            self.lifecycle.close()


__doc__ = ExoWalk3DConfig.document(__doc__, "None or 'rgb_array' (PyBullet's TinyRenderer)")
