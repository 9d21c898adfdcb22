"""ImpulsiveWalk-v0: walk the biped one ballistic step at a time with impulsive torques [AF17].

One env step is one gait step: the instantaneous double support (impulses I^-, passive
inelastic impact, impulses I^+; [AF17, eqs. 21-29]) and then one ballistic single support
until touchdown, a fall or a time limit, on one of two engines: ``"exact"`` (default,
:class:`exo_envs.sim.ExactEngine`, the BVP's own equations (11)-(18) and integrator, so the
solver's optimum is this env's) or ``"pybullet"`` (:class:`exo_envs.sim.BipedWorld`, the same
URDF in PyBullet, for realism checks). The gait step (action codec, double support, checks,
energy, target terms) is :class:`exo_envs.task.BallisticStep` (``env.unwrapped.gait_step``).

Action space
    ``Box(-1, 1, (n,))``, the impulses of sub-phases 1 and 3 in units of ``impulse_scale``
    N m s. Biped alone (n = 8): ``[I1-, I2-, I3-, I4-, I1+, I2+, I3+, I4+]`` (knee 1, hip 1,
    hip 2, knee 2; leg 1 is the hind leg that takes off). With the exoskeleton (n = 6):
    ``[I2-, I3-, I4-, I1+, I2+, I3+]``; the brakes (I1- before, I4+ after the impact) follow the
    lock constraints. ``ankle_impulses="cop"`` (the paper's): the ankle impulses follow the COP
    rule (eqs. 22, 29); ``"sole"`` or ``"free"``: two more actions ``[..., I5-, I6+]``, under
    ``"sole"`` with their centres of pressure under the soles. ``env.action_labels`` names them.
    For ``device="actuated"`` the impulses at ``assisted_joints`` are the device's.

    ``action_mode="velocity"``: ``[a_u, a_I]``. ``a_u`` (4 with the exoskeleton: dq1 = dq2, dq3,
    dq4, dq5; 5 alone) offsets the next single support's start rates from the periodic gait's
    by ``velocity_scale`` rad/s per unit; of the impulses of (21)-(29) that start it so, the env
    takes those nearest ``a_I * impulse_scale`` (zero: the least-norm impulses).

Observation space
    ``Box(float32, (14,))``: the pre-impact state (paper coordinates, leg 1 = stance) ``q1..q5``
    (rad), ``dq1..dq5`` (rad/s), the hip velocity (m/s), the progress ``k / max_steps`` and the
    last step's duration over ``step_period``, clipped to the bounds (flag in ``info``).
    ``obs_mode="relative"``: ``Box(float32, (13,))``, the state minus the periodic gait's times
    ``relative_obs_scale``, and the duration minus 1: zero on the gait. ``observe_model=True``
    appends three entries, the episode's model relative to the defaults: ``payload_mass / 40 -
    1``, ``link_mass_scale - 1``, ``step_length / 0.5 - 1`` (the drawn model under model
    randomisation; the relative observation alone cannot tell the models apart, as each is
    relative to its own gait).

Admissibility
    ``info["admissible"]``: the paper's a-posteriori checks [AF17, sec. 3.3-3.4] and nothing
    else: a touchdown; r1y > 0 through the single support; the swing sole over the ground (to
    ``clearance_tolerance``); (43): I_r1y^-, I_r2y, I_r2y^+ >= 0, V_2y^- <= 0, V_1y >= 0; and
    alone (44): no knee hyperextends through the double support. Margins (>= 0 holds) are in
    ``info["checks"]``; the friction coefficient each reaction needs in
    ``info["friction_required"]`` (a constraint only if ``friction_coefficient`` is set).
    ``project_impulses=True``: the nearest impulses that meet (43), (44) (and the soles' COP
    under ``"sole"``), a small QP; ``info["projection_distance"]``, ``["projection_feasible"]``.

Reward
    ``-(W_ds + W_ss)``, the human's energy of the step in J (eqs. 31, 33, 41; the device's:
    ``info["W_device"]``), minus ``penalty_weight`` times the graded violations of the checks
    (``info["penalties"]``: N s, kN, m/s, rad/s, 0.1 mm; the friction cone's excess if set) and
    of the task's terms: step length (cm) and period (10 ms) beyond their dead bands, the swing
    sole's height at touchdown (0.1 mm), minus ``fall_penalty`` J per step a fall leaves
    unwalked; ``penalty_weights`` multiplies one term's weight by its name. Terms:
    ``info["reward_*"]``. ``step_cost_cap`` c (< ``fall_penalty``; off by
    default) bounds a step's cost, so walking on pays more than falling (:mod:`exo_envs.task.reward`).

Starting state
    The periodic gait's pre-impact state from the reference BVP, its joint rates times ``1 + s
    N(0, 1)``, s = ``reset_noise_scale``. Domain randomisation (the kwargs marked so in the
    table below; off by default): the reset noise's level, an engine's noise and drift after
    every single support, each episode's model (``info["model"]`` of ``reset``):
    :mod:`exo_envs.envs.impulsive_walk_randomize`.

Episode end
    Terminated on a fall, a blow-up (``info["reason"]``) or no touchdown within
    ``max_step_time_factor * step_period``; truncated after ``max_steps`` gait steps. A step
    after the end, or after ``close()``, is a ``RuntimeError``: call ``reset()``.

Arguments
    {arguments}

    From :class:`ImpulsiveWalkConfig` (``env.unwrapped.config``): an unknown name is a
    ``TypeError``, a value out of range a ``ValueError`` naming the range and its reason.

Version history: v0, the initial version.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from exo_envs.model.coordinates import relabel_legs
from exo_envs.model.geometry import joint_positions, stance_state
from exo_envs.task import NO_PROJECTION, RewardWeights, compose_reward, shared_step
from exo_envs.task.batch import GaitStepBatch, Out

from .action_checks import checked_action
from .impulsive_walk_config import (
    ENGINES,
    MODEL_SPREADS,
    ImpulsiveWalkConfig,
    compiled_path,
    model_observation,
    observation_bounds,
    observations,
)
from .impulsive_walk_randomize import episode_drift, reset_noise_level, step_normals
from .lifecycle import Lifecycle
from .rendering import StickFigureFrames


class ImpulsiveWalkEnv(gym.Env):
    """See the module docstring."""

    CONFIG = ImpulsiveWalkConfig  # its kwargs: ranges, units, randomisations

    metadata = {"render_modes": ["rgb_array", "rgb_array_list"], "render_fps": 30}

    def __init__(self, render_mode: str | None = None, **kwargs):
        self.config = c = ImpulsiveWalkConfig.for_env(self, render_mode, **kwargs)
        self.render_mode, self.lifecycle = render_mode, Lifecycle(c.ENV_NAME)
        self.gait_step = step = shared_step(c)
        self.frames = StickFigureFrames(step.model)
        self.max_steps = int(c.max_steps)
        self.reward_weights = RewardWeights.of(c)
        self.reward_weights.check_names(step.term_names)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (step.action_size,), np.float32)
        self.obs_low, self.obs_high = observation_bounds(c)
        self.observation_space = gym.spaces.Box(self.obs_low, self.obs_high, dtype=np.float32)
        self.engine = ENGINES[c.engine](step, c)
        # the compiled gait step (exact engine), a batch of one; None: the reference path
        self.batch = GaitStepBatch(step, self.engine, c, 1) if compiled_path(c) else None
        self.randomised_model = any(getattr(c, f) for f in MODEL_SPREADS.values())
        self.model_variants: dict = {}  # model randomisation: (config, gait step, engine) of each draw
        self._set_model(c)
        self.x = self.xdot = self.drift = None
        self.stance_leg, self.k, self.last_duration = 1, 0, step.step_period
        self._trace, self._trace_start, self.last_projection = None, None, NO_PROJECTION

    def _draw_model(self) -> dict:
        """Model randomisation: this episode's gait step and engine; its model's parameters."""
        draw = self.config.model_draw(self.np_random)
        if draw not in self.model_variants:  # each drawn model's config, gait step and engine, built once
            variant = self.config.model_variant(draw)
            step = shared_step(variant)
            self.model_variants[draw] = (variant, step, ENGINES[self.config.engine](step, self.config))
        variant, self.gait_step, self.engine = self.model_variants[draw]
        if self.batch is not None:
            self.batch.set_model(0, self.gait_step, self.engine)
        self._set_model(variant)
        return dict(self.model_parameters)

    def _set_model(self, config) -> None:
        """This episode's model parameters and ``observe_model``'s entries of them, computed
        once per model rather than per step."""
        self.model_parameters = {name: float(getattr(config, name)) for name in MODEL_SPREADS}
        self.model_observation = model_observation(config)

    # --- gymnasium API ----------------------------------------------------------------------
    def reset(self, *, seed=None, options=None):
        info = self.start_episode(seed)
        obs, clipped = self._observation()
        return obs, {"obs_clipped": clipped, **info}

    def start_episode(self, seed=None) -> dict:
        """:meth:`reset` but the observation (a vector env computes its envs' at once): the
        episode's model, start state and drift, drawn from the env's generator. Returns the
        reset's info but ``obs_clipped``."""
        self.lifecycle.reset()
        super().reset(seed=seed)
        info = {"model": self._draw_model()} if self.randomised_model else {}
        c, nominal = self.config, self.gait_step.nominal
        self.x = nominal.x.copy()
        self.xdot = self.gait_step.perturbed(
            self.x, nominal.xdot_b, reset_noise_level(c, self.np_random), self.np_random
        )
        self.drift = episode_drift(c, self.np_random)
        self.stance_leg, self.k, self.last_duration = 1, 0, self.gait_step.step_period
        return info

    def step(self, action):
        if self.batch is None:  # PyBullet or project_impulses: the reference path
            ds, x_next, xdot_next, clipped = self.begin_step(action)
            return self.end_step(ds, self.engine.single_support(x_next, xdot_next, self.stance_leg), clipped)
        self.lifecycle.step()
        a, clipped = checked_action(action, self.action_space)
        out = self.batch.run(
            self.x[None],
            self.xdot[None],
            a[None],
            step_normals(self.config, [self.np_random]),
            None if self.drift is None else self.drift[None],
            self.k + 1,
            self.reward_weights,
        )
        self._trace, self._trace_start = None, self.x
        self.stance_leg = 3 - self.stance_leg
        self.x, self.xdot = out.x[0].copy(), out.xdot[0].copy()
        self.last_duration = float(out.out[0, Out.DURATION])
        self.k += 1
        terminated = bool(out.terminated[0])
        truncated = (not terminated) and self.k >= self.max_steps
        self.lifecycle.end(terminated, truncated)
        obs, obs_clipped = self._observation()
        info = {**out.info(0), "action_clipped": clipped, "obs_clipped": obs_clipped, "stance_leg": self.stance_leg}
        return obs, float(out.reward[0]), terminated, truncated, info

    @property
    def last_trace(self) -> dict | None:
        """The last single support's recorded trajectory (t, x, xdot, reaction, ankle and brake
        torques), built when first asked for."""
        if self._trace is None and self._trace_start is not None and self.batch is not None:
            self._trace = self.batch.trace(0, self._trace_start)
        return self._trace

    def begin_step(self, action):
        """The double support of :meth:`step`: the checked action's impulses (eqs. 21-29) and
        the next single support's start (legs relabelled). A vector env runs the single
        supports of many envs in one batch between this and :meth:`end_step`."""
        self.lifecycle.step()
        a, clipped = checked_action(action, self.action_space)
        impulses, self.last_projection = self.gait_step.impulses(self.x, self.xdot, a)
        ds = self.gait_step.double_support(self.x, self.xdot, impulses)
        self.stance_leg = 3 - self.stance_leg  # the front leg becomes the stance leg
        return ds, relabel_legs(self.x), relabel_legs(ds.xdot_a), clipped

    def end_step(self, ds, ss, clipped: bool):
        """The rest of :meth:`step` once the single support ``ss`` is simulated: the new
        state, the energy, the checks, the reward and ``info``."""
        out = self.gait_step.outcome(self.xdot, ds, ss, self.last_projection)  # from this step's xdot^b
        self._trace = ss.trace
        self.x, self.xdot, self.last_duration = ss.x, ss.xdot, ss.duration
        if self.config.step_noise_scale > 0:  # an engine's noise, as domain randomisation
            self.xdot = self.gait_step.perturbed(ss.x, ss.xdot, self.config.step_noise_scale, self.np_random)
        if self.drift is not None:
            self.x, self.xdot = self.gait_step.drifted(self.x, self.xdot, self.drift[:5], self.drift[5:])
        self.k += 1
        reward, terms, terminated = compose_reward(
            out.W, out.penalties, out.target, self.reward_weights, not out.touchdown, self.k
        )
        truncated = (not terminated) and self.k >= self.max_steps
        self.lifecycle.end(terminated, truncated)
        obs, obs_clipped = self._observation()
        info = {
            **out.info(),
            **terms,
            "action_clipped": clipped,
            "obs_clipped": obs_clipped,
            "stance_leg": self.stance_leg,
        }
        return obs, float(reward), terminated, truncated, info

    def render(self):
        """``"rgb_array"``: the biped at the current (pre-impact) state; ``"rgb_array_list"``:
        the frames of the last single support at ``render_fps`` (Gymnasium's RecordVideo
        then makes a real-time video of the walk)."""
        self.lifecycle.render()
        if self.render_mode == "rgb_array":
            return self.frames.draw(self.x, f"step {self.k}")
        if self.render_mode == "rgb_array_list":
            return self.step_frames(self.metadata["render_fps"])
        return None

    def step_frames(self, fps: float = 30.0) -> list[np.ndarray]:
        """Frames of the last single support at ``fps`` (for a video of the walk; both
        engines record the trace it needs)."""
        return self.frames.of_trace(self.last_trace, fps, f"step {self.k}")

    def close(self):
        if getattr(self, "engine", None) is not None:
            self.engine.close()
            self.lifecycle.close()

    # --- public accessors for planners, recorders and tests -----------------------------------
    @property
    def action_labels(self) -> list[str]:
        """A name for each action entry, e.g. ``"I2- (hip 1)"``."""
        return self.gait_step.action_labels

    @property
    def pre_impact_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of x and xdot just before the next double support, in full precision (the
        observation is float32: too coarse for the biped alone's unstable step)."""
        return self.x.copy(), self.xdot.copy()

    def place(self, q: np.ndarray, dq: np.ndarray) -> None:
        """Put the env at the pre-impact joint state (q1..q5, dq1..dq5), the hip where the
        current stance foot puts it and moving with it at rest (for finite differences of a
        planner's action; the episode's counters are left as they are)."""
        model = self.gait_step.model
        stance_x = joint_positions(model, self.x)["ankle_1"][0]
        self.x, self.xdot = stance_state(model, np.asarray(q, float), np.asarray(dq, float), stance_x)

    def _observation(self):
        obs, clipped = observations(
            self.config,
            self.x[None],
            self.xdot[None],
            np.array([self.k]),
            np.array([self.last_duration]),
            self.gait_step.nominal.observed[None],
            self.model_observation[None],
            self.obs_low,
            self.obs_high,
        )
        return obs[0], bool(clipped[0])


__doc__ = ImpulsiveWalkConfig.document(__doc__, "None, 'rgb_array', 'rgb_array_list'")
