"""The native vector env of an impulsive env (ImpulsiveWalk-v0, AssistWalk-v0): N envs stepped
by one compiled, parallel kernel, their state in arrays, ``envs[i]`` (a single env) drawing
env i's resets from its own generator, so that ``reset(seed=s)`` (sub-env i seeded s + i) gives
the single envs' trajectories bit for bit.

Infos are arrays over the envs in Gymnasium's vector convention (``info[key]`` and its mask
``info["_" + key]``; dicts of terms as dicts of arrays), built once per step. Autoreset (kwarg
``autoreset_mode``): ``AutoresetMode.NEXT_STEP`` (Gymnasium's default: the step after a
sub-env's episode ends resets it and ignores its action) or ``SAME_STEP`` (it is reset in the
step that ends its episode; ``info["final_obs"]``, ``info["final_info"]``, as
``SyncVectorEnv`` does; what :class:`train.vec_env.SB3VecEnv` needs).

A subclass gives :meth:`_load` (row i from sub-env i after its reset), :meth:`_run` (the
kernel's step of some rows) and :meth:`_observations`.
"""

from __future__ import annotations

import numbers

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space


def masked(values: dict, mask: np.ndarray, n: int, rows) -> dict:
    """Gymnasium's vector info of ``values`` (arrays over ``rows``): each entry an array over
    the n envs (zero where not set) with its mask ``"_" + key``; dicts likewise, nested."""
    info, everyone = {}, len(rows) == n
    for key, v in values.items():
        if isinstance(v, dict):
            info[key] = masked(v, mask, n, rows)
        elif everyone:  # rows are 0..n-1 in order
            info[key] = v
        else:
            v = np.asarray(v)
            full = np.zeros((n,) + v.shape[1:], v.dtype)
            full[rows] = v
            info[key] = full
        info["_" + key] = mask
    return info


def merge(into: dict, other: dict) -> dict:
    """Vector infos of two sets of envs in one (the later's entries where its masks hold)."""
    for key, v in other.items():
        if key.startswith("_") or key not in into:
            into[key] = v if key not in into else into[key] | v
        elif isinstance(v, dict):
            merge(into[key], v)
        else:
            mask = other["_" + key]
            into[key] = np.where(mask.reshape((-1,) + (1,) * (v.ndim - 1)), v, into[key])
    return into


class BatchedVectorEnv(VectorEnv):
    """See the module docstring. ``env_class`` builds the sub-envs from ``kwargs``."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, env_class, num_envs: int, autoreset_mode, kwargs: dict):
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
        if kwargs.get("render_mode") is not None:
            raise ValueError("the vector env does not render; use a single env")
        kwargs = {k: v for k, v in kwargs.items() if k != "max_episode_steps"}  # the env truncates itself
        self.envs = [env_class(**kwargs) for _ in range(num_envs)]
        self.num_envs = n = int(num_envs)
        first = self.envs[0]
        self.config = first.config
        self.single_observation_space, self.single_action_space = first.observation_space, first.action_space
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)
        self.k = np.zeros(n, int)
        self._autoreset = np.zeros(n, bool)
        self._state = None  # "running" after reset(), "closed" after close()

    # --- what a subclass gives -------------------------------------------------------------
    def _load(self, i: int) -> None:
        """Row i from sub-env i just after its reset."""
        raise NotImplementedError

    def _run(self, rows: np.ndarray, actions: np.ndarray):
        """The kernel's gait step of ``rows`` with their clipped actions: (rewards, terminated,
        info values as arrays over the rows); advances their state and ``k``."""
        raise NotImplementedError

    def _observations(self, sel) -> tuple[np.ndarray, np.ndarray]:
        """The observations of the rows ``sel`` and whether each was clipped."""
        raise NotImplementedError

    # --- Gymnasium's vector API ------------------------------------------------------------
    def _reset_rows(self, rows, seeds=None) -> tuple[np.ndarray, dict]:
        """Reset the sub-envs ``rows`` (their draws: Python, once per episode); their
        observations and infos."""
        infos = []
        for j, i in enumerate(rows):
            infos.append(self.envs[i].start_episode(None if seeds is None else seeds[j]))
            self.k[i] = 0
            self._load(i)
        rows = np.asarray(rows, int)
        obs, clipped = self._observations(rows)
        values = {"obs_clipped": clipped}
        if infos and "model" in infos[0]:
            values["model"] = {key: np.array([info["model"][key] for info in infos]) for key in infos[0]["model"]}
        mask = np.zeros(self.num_envs, bool)
        mask[rows] = True
        return obs, masked(values, mask, self.num_envs, rows)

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
                f"{self.config.ENV_NAME} vector env: step() {'after close()' if self._state else 'before reset()'}"
            )
        n = self.num_envs
        rows = np.where(~self._autoreset)[0]
        sel = slice(None) if len(rows) == n else rows
        obs = np.zeros((n,) + self.single_observation_space.shape, np.float32)
        rewards, terminated, truncated = np.zeros(n), np.zeros(n, bool), np.zeros(n, bool)
        infos = {}
        if len(rows):
            rewards[sel], terminated[sel], values = self._run(rows, np.clip(actions[sel], -1.0, 1.0))
            truncated[sel] = ~terminated[sel] & (self.k[sel] >= self.config.max_steps)
            obs[sel], clipped = self._observations(sel)
            values = {**values, "action_clipped": np.any(np.abs(actions[sel]) > 1.0, axis=1), "obs_clipped": clipped}
            mask = np.zeros(n, bool)
            mask[rows] = True
            infos = masked(values, mask, n, rows)
        same_step = self.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
        ended = np.where(terminated | truncated)[0] if same_step else np.where(self._autoreset)[0]
        if len(ended):
            if same_step:
                ended_mask = terminated | truncated
                infos = {"final_obs": obs.copy(), "_final_obs": ended_mask, "final_info": infos,
                         "_final_info": ended_mask, **infos}  # fmt: skip
            o, reset_infos = self._reset_rows(ended)
            obs[ended] = o
            infos = merge(infos, reset_infos)
        # next-step autoreset: reset at the next call what ended now (same-step: already reset)
        self._autoreset = (terminated | truncated) & (not same_step)
        return obs, rewards, terminated, truncated, infos

    def close_extras(self, **kwargs):
        self._state = "closed"
        for env in self.envs:
            env.close()
