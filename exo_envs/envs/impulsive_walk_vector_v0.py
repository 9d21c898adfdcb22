"""ImpulsiveWalk-v0 as a native vector env: N envs stepped by one compiled, parallel kernel
(:class:`exo_envs.task.batch.GaitStepBatch`: double support, checks, single support, the
engine's noise and drift, reward terms; each env its own model under model randomisation).

``gymnasium.make_vec("exo_envs/ImpulsiveWalk-v0", num_envs=N, vectorization_mode="vector_entry_point",
**kwargs)`` takes every kwarg of :class:`exo_envs.envs.impulsive_walk_v0.ImpulsiveWalkEnv`
(``engine`` must be ``"exact"``, ``project_impulses`` off). The single env steps through the
same kernel, so the vector env equals N single envs bit for bit (``tests/envs``). The state of
the N envs lives in arrays here; ``envs[i]`` (an ``ImpulsiveWalkEnv``) draws env i's resets,
models and noise from its own generator, so ``reset(seed=s)`` (sub-env i seeded s + i) gives
the single envs' trajectories.

Infos are arrays over the envs in Gymnasium's vector convention (``info[key]`` and its mask
``info["_" + key]``; dicts of terms as dicts of arrays), built once per step. Autoreset (kwarg
``autoreset_mode``): ``AutoresetMode.NEXT_STEP`` (Gymnasium's default: the step after a
sub-env's episode ends resets it and ignores its action) or ``SAME_STEP`` (it is reset in the
step that ends its episode; ``info["final_obs"]``, ``info["final_info"]``, as
``SyncVectorEnv`` does; what :class:`train.vec_env.SB3VecEnv` needs).
"""

from __future__ import annotations

import numbers

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from exo_envs.task.batch import GaitStepBatch, Out

from .impulsive_walk_v0 import ImpulsiveWalkEnv, observations


def _masked(values: dict, mask: np.ndarray, n: int, rows) -> dict:
    """Gymnasium's vector info of ``values`` (arrays over ``rows``): each entry an array over
    the n envs (zero where not set) with its mask ``"_" + key``; dicts likewise, nested."""
    info, everyone = {}, len(rows) == n
    for key, v in values.items():
        if isinstance(v, dict):
            info[key] = _masked(v, mask, n, rows)
        elif everyone:  # rows are 0..n-1 in order
            info[key] = v
        else:
            v = np.asarray(v)
            full = np.zeros((n,) + v.shape[1:], v.dtype)
            full[rows] = v
            info[key] = full
        info["_" + key] = mask
    return info


def _merge(into: dict, other: dict) -> dict:
    """Vector infos of two sets of envs in one (the later's entries where its masks hold)."""
    for key, v in other.items():
        if key.startswith("_") or key not in into:
            into[key] = v if key not in into else into[key] | v
        elif isinstance(v, dict):
            _merge(into[key], v)
        else:
            mask = other["_" + key]
            into[key] = np.where(mask.reshape((-1,) + (1,) * (v.ndim - 1)), v, into[key])
    return into


class ImpulsiveWalkVectorEnv(VectorEnv):
    """See the module docstring."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP, **kwargs):
        mode = AutoresetMode(autoreset_mode)
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(f"autoreset_mode must be NEXT_STEP or SAME_STEP, got {mode}")
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        if not (isinstance(num_envs, (int, np.integer)) and num_envs >= 1):
            raise ValueError(f"num_envs must be a whole number >= 1, got {num_envs!r}")
        if kwargs.get("engine", "exact") != "exact":
            raise ValueError(
                "the vector env batches the exact engine: engine must be 'exact' "
                "(use gymnasium.make_vec(..., vectorization_mode='sync') for PyBullet)"
            )
        if kwargs.get("project_impulses"):
            raise ValueError("the vector env does not batch project_impulses (a QP per env); use 'sync'")
        if kwargs.get("render_mode") is not None:
            raise ValueError("the vector env does not render; use a single env")
        kwargs.pop("max_episode_steps", None)  # the env truncates itself at max_steps
        self.envs = [ImpulsiveWalkEnv(**kwargs) for _ in range(num_envs)]
        self.num_envs = n = int(num_envs)
        first = self.envs[0]
        self.config = first.config
        self.single_observation_space, self.single_action_space = first.observation_space, first.action_space
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)
        self.batch = GaitStepBatch(first.gait_step, first.engine, first.config, n)
        # the state of the N envs (each row as ImpulsiveWalkEnv's attributes of the same name)
        self.x, self.xdot = np.zeros((n, 7)), np.zeros((n, 7))
        self.k, self.last_duration, self.stance_leg = np.zeros(n, int), np.zeros(n), np.ones(n, int)
        self.drift = np.zeros((n, 10)) if self._drifts() else None
        self.reference = np.zeros((n, 12))
        self.model_observation = np.zeros((n, len(first.model_observation) if first.config.observe_model else 0))
        self._autoreset = np.zeros(n, bool)
        self._state = None  # "running" after reset(), "closed" after close()

    def _drifts(self) -> bool:
        c = self.config
        return c.step_bias_angle > 0 or c.step_bias_rate > 0 or c.step_offset is not None

    def _load(self, i: int) -> None:
        """Row i from sub-env i just after its reset."""
        env = self.envs[i]
        self.x[i], self.xdot[i], self.k[i], self.stance_leg[i] = env.x, env.xdot, 0, 1
        self.last_duration[i] = env.last_duration
        if self.drift is not None:
            self.drift[i] = env.drift_row()[0]
        self.reference[i] = env.reference_state
        if self.model_observation.shape[1]:
            self.model_observation[i] = env.model_observation
        if env.randomised_model:
            self.batch.set_model(i, env.gait_step, env.engine)

    def _reset_rows(self, rows, seeds=None) -> tuple[np.ndarray, dict]:
        """Reset the sub-envs ``rows`` (their draws: Python, once per episode); their
        observations and infos."""
        infos = []
        for j, i in enumerate(rows):
            infos.append(self.envs[i].start_episode(None if seeds is None else seeds[j]))
            self._load(i)
        rows = np.asarray(rows, int)
        obs, clipped = self._observations(rows)
        values = {"obs_clipped": clipped}
        if infos and "model" in infos[0]:
            values["model"] = {key: np.array([info["model"][key] for info in infos]) for key in infos[0]["model"]}
        mask = np.zeros(self.num_envs, bool)
        mask[rows] = True
        return obs, _masked(values, mask, self.num_envs, rows)

    def reset(self, *, seed=None, options=None):
        seeds = (
            [None] * self.num_envs
            if seed is None
            else ([int(seed) + i for i in range(self.num_envs)] if isinstance(seed, numbers.Integral) else list(seed))
        )
        if len(seeds) != self.num_envs:
            raise ValueError(f"expected {self.num_envs} seeds, got {len(seeds)}")
        super().reset(seed=seeds[0])  # the vector env's own generator (unused by the physics)
        obs, infos = self._reset_rows(range(self.num_envs), seeds)
        self._autoreset[:] = False
        self._state = "running"
        return obs, infos

    def step(self, actions):
        actions = np.asarray(actions)
        if actions.shape != self.action_space.shape:
            raise ValueError(f"actions must have shape {self.action_space.shape}, got {actions.shape}")
        if actions.dtype.kind not in "biuf":
            raise ValueError(f"actions must be real numbers, got dtype {actions.dtype}")
        actions = actions.astype(np.float64)
        if not np.all(np.isfinite(actions)):  # before any sub-env moves
            raise ValueError(
                f"actions contain NaN or inf in sub-env(s) {np.where(~np.isfinite(actions).all(1))[0].tolist()}"
            )
        if self._state != "running":
            raise RuntimeError(
                f"ImpulsiveWalk-v0 vector env: step() {'after close()' if self._state else 'before reset()'}"
            )
        n, c = self.num_envs, self.config
        rows = np.where(~self._autoreset)[0]
        everyone = len(rows) == n
        sel = slice(None) if everyone else rows
        obs = np.zeros((n,) + self.single_observation_space.shape, np.float32)
        rewards, terminated, truncated = np.zeros(n), np.zeros(n, bool), np.zeros(n, bool)
        infos = {}
        if len(rows):
            a = np.clip(actions[sel], -1.0, 1.0)
            Z = np.zeros((len(rows), 5))
            if c.step_noise_scale > 0:  # each env's draw from its own generator, as one env's
                for j, i in enumerate(rows):
                    Z[j] = self.envs[i].np_random.standard_normal(5)
            drift = None if self.drift is None else self.drift[sel]
            out = self.batch.run(
                self.x[sel], self.xdot[sel], a, Z, drift, self.k[sel] + 1, self.envs[0].reward_weights,
                rows=None if everyone else rows,
            )  # fmt: skip
            self.x[sel], self.xdot[sel] = out.x, out.xdot
            self.last_duration[sel] = out.out[:, Out.DURATION]
            self.k[sel] += 1
            self.stance_leg[sel] = 3 - self.stance_leg[sel]
            rewards[sel], terminated[sel] = out.reward, out.terminated
            truncated[sel] = ~out.terminated & (self.k[sel] >= c.max_steps)
            o, clipped = self._observations(sel)
            obs[sel] = o
            values = {
                **out.arrays(),
                "action_clipped": np.any(np.abs(actions[sel]) > 1.0, axis=1),
                "obs_clipped": clipped,
                "stance_leg": self.stance_leg[sel].copy(),
            }
            mask = np.zeros(n, bool)
            mask[rows] = True
            infos = _masked(values, mask, n, rows)
        same_step = self.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
        ended = np.where(terminated | truncated)[0] if same_step else np.where(self._autoreset)[0]
        if len(ended):
            if same_step:
                final = {"final_obs": obs.copy(), "final_info": infos}
                ended_mask = terminated | truncated
                infos = {"final_obs": final["final_obs"], "_final_obs": ended_mask, "final_info": infos,
                         "_final_info": ended_mask, **{k: v for k, v in infos.items()}}  # fmt: skip
            o, reset_infos = self._reset_rows(ended)
            obs[ended] = o
            infos = _merge(infos, reset_infos)
        # next-step autoreset: reset at the next call what ended now (same-step: already reset)
        self._autoreset = (terminated | truncated) & (not same_step)
        return obs, rewards, terminated, truncated, infos

    def _observations(self, sel):
        first = self.envs[0]
        return observations(
            self.config,
            self.x[sel],
            self.xdot[sel],
            self.k[sel],
            self.last_duration[sel],
            self.reference[sel],
            self.model_observation[sel],
            first.obs_low,
            first.obs_high,
        )

    def close_extras(self, **kwargs):
        self._state = "closed"
        for env in self.envs:
            env.close()
