"""BrakeWalk-v0: Aoustin & Formalskii 2017's biped, alone or in the passive exoskeleton with its 40 kg payload,
walks by joint torques at ``control_hz``, and decides (``brakes="learned"``) when each knee's
brake locks. The ballistic optimum of the same (L, T) is its energy reference.

One env step is one control step of 1 / ``control_hz`` s: the torques are held over
``substeps`` RK4 physics steps of the stance foot's dynamics (eqs. 2, 12, 14,
:mod:`exo_envs.sim.torque`); a touchdown of the swing foot is the paper's passive impact
(eqs. 25-26), after which the legs are relabelled (leg 1 the stance leg). ``engine="pybullet"``
simulates the same single support in PyBullet, the brakes as its motors
(:mod:`exo_envs.task.brake_bullet`; one world per env, no native vector env). The stance foot is
flat and fixed, so its contact never slips and the checks grade what it would need (friction, a
reaction that pushes); its ankle transmits a torque only while the centre of pressure stays
under the sole (eq. 17), a larger one is cut at the sole's edge. The compiled kernel is
:mod:`exo_envs.task.brake_batch`; the single env is its batch of one.

Action space
    ``Box(-1, 1, (5,))`` or ``(7,)`` with learned brakes, float32: the human's joint torques
    Gamma_1..Gamma_5 of eq. (2) (stance knee, stance hip, swing hip, swing knee, stance ankle;
    the swing foot is massless, so Gamma_6 acts on nothing), times ``torque_limits``; then,
    with ``brakes="learned"``, the commands of the stance knee's and the swing knee's brakes
    (> 0: locked). A locked brake holds its knee at no energy up to ``brake_torque`` and then
    slips (it never adds energy); an unlocked knee is free.

Observation space
    ``Box(float32, (17,))``: the joint angles theta_1..theta_5 (eq. 4) and the trunk's angle
    q5 (rad), their rates (rad/s), the contact flags of the two physical legs' feet, the
    brakes' states (stance knee, swing knee: 1 holding, 0.5 slipping, 0 free) and the phase,
    the time since the last touchdown over T.

Reward
    Per control step, in joules: ``progress_weight`` times the hip's advance (clipped to
    [0, L / T / ``control_hz``]: up to the gait's speed), minus the human's energy, the integral of
    sum_i |Gamma_i dtheta_i/dt| (eqs. 31-32: the joints are not regenerative), minus
    ``penalty_weight`` times the graded violations held over the step
    (:data:`exo_envs.task.brake_batch.PENALTY_TERMS`: the stance foot pulling or slipping, more
    ankle torque asked than its sole transmits, a knee hyperextended, a brake slipping, the
    swing sole under the ground, a bad impact); plus ``alive_bonus`` for each control step
    walked. A control step's cost counts at most ``step_cost_cap``, below the bonus (plus
    ``fall_penalty`` per control step a fall leaves unwalked, 0 by default): every step walked
    pays, so from any state walking on returns more than falling, under any discount.
    Terms: ``info["reward_alive"]``, ``["reward_progress"]``, ``["reward_energy"]``,
    ``["reward_penalty"]``, ``["reward_target"]`` (0), ``["reward_cap"]``, ``["reward_fall"]``.

Starting state
    The periodic ballistic gait's start (after its double support), or its state at a time
    drawn up to ``reset_phase_max`` T into the step, its rates times ``1 + reset_noise_scale
    N(0, 1)``, a locked stance knee brought to rest.

Episode end
    Terminated by a fall or a blow-up (``info["event"]``); truncated after ``max_gait_steps``
    step periods. ``info["step_energy"]`` gives the human's J of each walked gait step, at its
    touchdown; ``info["W"]`` the last one's (0 before the first), ``info["admissible"]`` no graded
    violation in the control step.

Arguments
    {arguments}

Version history
    v0: initial version.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from exo_envs.gait import periodic_gait
from exo_envs.gait.compiled import Param
from exo_envs.model.chain import PlanarChain
from exo_envs.model.coordinates import joint_variables
from exo_envs.model.geometry import stance_state
from exo_envs.model.parameters import build_model
from exo_envs.sim.torque import TorqueDynamics
from exo_envs.task import RewardWeights
from exo_envs.task.brake_batch import EVENTS, PENALTY_TERMS, BrakeBatch, Out, task_parameters
from exo_envs.task.reward import compose_rewards

from .action_checks import checked_action
from .brake_walk_config import ENGINES, BrakeWalkConfig
from .lifecycle import Lifecycle
from .rendering import StickFigureFrames

OBS_HIGH = np.r_[np.full(6, np.pi), np.full(6, 50.0), 1.0, 1.0, 1.0, 1.0, 3.0].astype(np.float32)
OBS_LOW = np.r_[-OBS_HIGH[:12], np.zeros(5)].astype(np.float32)
BRAKE_STATE = np.array([0.0, 1.0, 0.5])
"""Observed state of a brake in mode free, holding, slipping."""


class BrakeWalkEnv(gym.Env):
    CONFIG = BrakeWalkConfig  # its kwargs: ranges, units, randomisations
    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, render_mode: str | None = None, **kwargs):
        self.config = c = BrakeWalkConfig.for_env(self, render_mode, **kwargs)
        self.render_mode, self.lifecycle = render_mode, Lifecycle(c.ENV_NAME)
        self.model = build_model(
            c.device, payload_mass=c.payload_mass, inertia_reading=c.inertia_reading, link_mass_scale=c.link_mass_scale
        )
        self.gait = periodic_gait(self.model, c.step_length, c.step_period)
        self.dynamics = TorqueDynamics(PlanarChain.from_model(self.model))
        self.batch = ENGINES[c.engine](self.model, task_parameters(self.model, c.step_length, c.step_period, c), 1)
        self.reward_weights = RewardWeights(
            c.penalty_weight, c.fall_penalty, c.max_steps, c.step_cost_cap, c.alive_bonus
        )
        self.action_space = gym.spaces.Box(-1.0, 1.0, (c.action_size,), np.float32)
        self.observation_space = gym.spaces.Box(OBS_LOW, OBS_HIGH, dtype=np.float32)
        self.k = 0
        self.frames = StickFigureFrames(self.model)

    # --- Gymnasium API -----------------------------------------------------------------------
    def reset(self, *, seed=None, options=None):
        self.lifecycle.reset()
        info = self.start_episode(seed)
        return observations(self.batch, slice(None))[0][0], info

    def start_episode(self, seed=None) -> dict:
        """:meth:`reset` without the observation (the vector env's call): the start state into
        row 0 of :attr:`batch`."""
        super().reset(seed=seed)
        s, t0 = start_state(self, self.np_random)
        load_start(self.batch, 0, s, t0, brake_commands(self.config, None)[0])
        self.k = 0
        return {}

    def step(self, action):
        self.lifecycle.step()
        a, clipped = checked_action(action, self.action_space)
        reward, terminated, info = run_rows(self.batch, slice(None), a[None], np.array([self.k + 1]), self)
        self.k += 1
        truncated = (not terminated) and self.k >= self.config.max_steps
        self.lifecycle.end(bool(terminated[0]), truncated)
        info = {key: (v[0] if not isinstance(v, dict) else {n: x[0] for n, x in v.items()}) for key, v in info.items()}
        info["action_clipped"] = clipped
        return observations(self.batch, slice(None))[0][0], float(reward[0]), bool(terminated[0]), truncated, info

    def render(self):
        """``"rgb_array"``: the biped now, the camera on the hip."""
        self.lifecycle.render()
        if self.render_mode != "rgb_array":
            return None
        return self.frames.draw(self.configuration, f"t = {self.k / self.config.control_hz:.2f} s")

    def step_frames(self, fps: float = 30.0) -> list[np.ndarray]:
        """The frame of the last control step if it crossed one of ``fps``' frame times, else
        none (``train.video`` draws a walk from these; the camera on the hip)."""
        hz = self.config.control_hz
        if self.k == 0 or int(self.k * fps / hz) == int((self.k - 1) * fps / hz):
            return []
        return [self.frames.draw(self.configuration, f"t = {self.k / hz:.2f} s")]

    def close(self):
        self.lifecycle.close()
        if hasattr(self.batch, "close"):  # the PyBullet worlds
            self.batch.close()

    # --- public accessors for experts, recorders and tests ------------------------------------
    @property
    def configuration(self) -> np.ndarray:
        """x (paper coordinates, leg 1 the stance leg) in the world: the stance ankle where it stands."""
        S, env = self.batch.S[0], self.batch.ENV[0]
        return stance_state(self.model, S[:5], S[5:10], env[0])[0]

    @property
    def state(self) -> tuple[np.ndarray, float]:
        """s = (q1..q5, dq1..dq5) on the stance foot, full precision, and the time since the last touchdown (s)."""
        return self.batch.S[0, :10].copy(), float(self.batch.ENV[0, 1])

    @property
    def stance_leg(self) -> int:
        """The physical leg (1 or 2) on the ground."""
        return 1 + int(self.batch.ENV[0, 2])

    @property
    def brake_modes(self) -> np.ndarray:
        """The brakes of the stance and the swing knee: 0 free, 1 holding, 2 slipping."""
        return self.batch.MODE[0].copy()


def start_state(env: BrakeWalkEnv, rng: np.random.Generator) -> tuple[np.ndarray, float]:
    """The start s = (q, dq) of an episode and its time in the step: the periodic gait's at a time
    drawn in [0, ``reset_phase_max`` T] (reference state initialisation: Peng et al., DeepMimic,
    ACM TOG 37(4), 2018), rates with relative reset noise, a locked stance knee at rest."""
    c, gait = env.config, env.gait
    t0 = float(rng.uniform(0.0, c.reset_phase_max * c.step_period)) if c.reset_phase_max > 0 else 0.0
    i = int(np.searchsorted(gait.t, t0))
    q, dq = gait.x[i, :5].copy(), gait.xdot[i, :5].copy()
    if c.reset_noise_scale > 0:
        dq = dq * (1 + c.reset_noise_scale * rng.standard_normal(5))
    s = np.r_[q, dq]
    if c.brakes != "none":
        x, xd = env.dynamics.full_state(s)
        s[5:10] = env.dynamics.velocity_jump(x, xd, 1, (True, False))[0][:5]
    return s, float(gait.t[i])


def load_start(batch: BrakeBatch, row: int, s: np.ndarray, t0: float, commands: np.ndarray) -> None:
    """An episode's start into ``row`` of the batch: the stance ankle at x = 0, the step's clock
    at t0, physical leg 0 on the ground, the locked brakes holding."""
    batch.S[row, :10], batch.S[row, 10] = s, 0.0
    batch.ENV[row] = 0.0
    batch.ENV[row, 1] = t0
    batch.CMD[row] = commands
    batch.MODE[row] = commands  # a commanded brake holds a knee at rest
    batch.SIGMA[row] = 0.0
    batch.W[row] = 0.0


def brake_commands(config: BrakeWalkConfig, actions: np.ndarray | None) -> np.ndarray:
    """The brakes' commands (rows, 2) (stance knee, swing knee) of the actions (None: one row)."""
    n = 1 if actions is None else len(actions)
    if config.brakes == "rule":
        return np.tile([1, 0], (n, 1))
    if config.brakes == "learned" and actions is not None:
        return (actions[:, 5:7] > 0).astype(np.int64)
    if config.brakes == "learned":
        return np.tile([1, 0], (n, 1))  # an episode starts on the paper's rule
    return np.zeros((n, 2), np.int64)


def run_rows(batch: BrakeBatch, rows, actions: np.ndarray, steps: np.ndarray, env: BrakeWalkEnv):
    """One control step of the batch's ``rows`` with their clipped ``actions``: (rewards,
    terminated, info values as arrays over the rows)."""
    c = env.config
    gamma = actions[:, :5] * np.asarray(c.torque_limits)
    out = batch.run(rows, gamma, brake_commands(c, actions)).copy()
    dt = 1.0 / c.control_hz
    reach = c.speed * dt
    advance = np.clip(out[:, Out.PROGRESS], 0.0, reach)
    penalties = out[:, Out.PENALTIES :] * dt
    event = out[:, Out.EVENT].astype(int)
    reward, terms, terminated = compose_rewards(
        out[:, Out.ENERGY], penalties, np.zeros((len(out), 0)), env.reward_weights, event != 0, steps,
        gains={"progress": c.progress_weight * advance},
    )  # fmt: skip
    walked = out[:, Out.TOUCHDOWNS] > 0
    info = {
        **terms,
        "torques": gamma,
        "energy": out[:, Out.ENERGY],
        "advance": out[:, Out.PROGRESS],
        "penalties": dict(zip(PENALTY_TERMS, penalties.T)),
        "touchdown": walked,
        "step_energy": np.where(walked, out[:, Out.STEP_ENERGY], 0.0),
        "W": batch.W[rows].copy(),
        "admissible": ~np.any(penalties > 0, axis=1),
        "step_length": np.where(walked, out[:, Out.STEP_LENGTH], 0.0),
        "step_duration": np.where(walked, out[:, Out.STEP_DURATION], 0.0),
        "brake_torque": out[:, Out.BRAKE_TORQUE : Out.BRAKE_TORQUE + 2],
        "event": np.array([EVENTS[e] for e in event]),
    }
    return reward, terminated, info


def observations(batch: BrakeBatch, sel) -> tuple[np.ndarray, np.ndarray]:
    """The observations of the rows ``sel`` (:data:`OBS_HIGH`'s layout; NaN read as 0, clipped)
    and whether each was clipped."""
    S, env, mode = batch.S[sel], batch.ENV[sel], batch.MODE[sel]
    q, dq = S[:, :5], S[:, 5:10]

    leg = env[:, 2]
    period = batch.P[Param.T]
    pad = ((0, 0), (0, 2))  # the hip's coordinates: no joint variable involves them (eq. 4)
    theta, rates = joint_variables(np.pad(q, pad))[:, :5], joint_variables(np.pad(dq, pad))[:, :5]
    obs = np.column_stack([theta, q[:, 4], rates, dq[:, 4], leg == 0, leg == 1, BRAKE_STATE[mode], env[:, 1] / period])
    obs = np.nan_to_num(obs.astype(np.float32), nan=0.0)
    inside = np.clip(obs, OBS_LOW, OBS_HIGH)
    return inside, np.any(inside != obs, axis=1)


__doc__ = BrakeWalkConfig.document(__doc__, "None or 'rgb_array'")
