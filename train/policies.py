"""The policies a report compares, by name: a saved PPO run (:class:`RunPolicy`), each env's
expert (:data:`EXPERTS`), ImpulsiveWalk-v0's expert with foot placement, the linearised
expert, and the zero and random baselines. Each has
SB3's ``predict(obs, deterministic=True) -> (action, state)``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from exo_envs import ASSIST_WALK, BRAKE_WALK, EXO_WALK_3D, config_class

from .common import ENV_ID, make_vec
from .residual import ResidualAction


def domain_randomisation(env_id: str) -> frozenset[str]:
    """The kwargs of ``env_id`` that randomise training (declared once, in its config: ``arg(...,
    randomises=...)``): an evaluation condition sets its own."""
    return frozenset(config_class(env_id).randomisations())


def checkpoint_statistics(checkpoint: Path) -> Path:
    """The VecNormalize file that SB3's CheckpointCallback saves beside ``checkpoint``
    (``rl_model_<n>_steps.zip`` -> ``rl_model_vecnormalize_<n>_steps.pkl``)."""
    prefix, steps = checkpoint.stem.rsplit("_", 2)[0], checkpoint.stem.rsplit("_", 2)[1]
    return checkpoint.with_name(f"{prefix}_vecnormalize_{steps}_steps.pkl")


class RunPolicy:
    """A saved PPO run: the model, its VecNormalize observation statistics, and
    :meth:`wrap`, which gives an env the run's action wrapper (residual runs).
    ``checkpoint``: one of the run's ``checkpoints/rl_model_<n>_steps.zip`` instead of its
    final model."""

    def __init__(self, run: Path, checkpoint: Path | None = None):
        from stable_baselines3 import PPO
        from stable_baselines3.common.vec_env import VecNormalize

        run = Path(run)
        if not (run / "config.yaml").is_file():
            raise FileNotFoundError(f"{run} is not a train.ppo run folder (no config.yaml)")
        self.config = yaml.safe_load((run / "config.yaml").read_text())
        model = run / "model.zip" if checkpoint is None else Path(checkpoint)
        statistics = run / "vecnormalize.pkl" if checkpoint is None else checkpoint_statistics(Path(checkpoint))
        self.model = PPO.load(model, device="cpu")
        self.norm = VecNormalize.load(str(statistics), make_vec(self.config["env_id"], self.task_kwargs))
        self.norm.training = False

    @property
    def task_kwargs(self) -> dict:
        """The run's env kwargs without its training randomisation (:func:`domain_randomisation`):
        the env an evaluation condition adds its kwargs to."""
        randomised = domain_randomisation(self.config["env_id"])
        return {k: v for k, v in self.config["env_kwargs"].items() if k not in randomised}

    def wrap(self, env):
        hyper = self.config["hyperparams"]
        if hyper.get("residual_scale") is None:
            return env
        return ResidualAction(env, hyper["residual_scale"], hyper.get("residual_base", "nominal"))

    def predict(self, obs, deterministic=True):
        return self.model.predict(self.norm.normalize_obs(obs), deterministic=deterministic)


POLICIES = ("expert", "adaptive_expert", "linear_expert", "zero", "random")


def add_policy_arguments(parser) -> None:
    """A command line's choice of what walks: ``--run`` (a run folder, which names its env) or
    ``--policy`` (one of :data:`POLICIES`) on ``--env``, with ``--env-kwargs`` and ``--seed``."""
    who = parser.add_mutually_exclusive_group(required=True)
    who.add_argument("--run", type=Path)
    who.add_argument("--policy", choices=POLICIES)
    parser.add_argument("--env", default=ENV_ID, help="the env of --policy (a run names its own)")
    parser.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V")
    parser.add_argument("--seed", type=int, default=0)


class ConstantPolicy:
    def __init__(self, env, kind: str, seed: int = 0):
        self.env, self.kind, self.rng = env, kind, np.random.default_rng(seed)

    def predict(self, obs, deterministic=True):
        shape = self.env.action_space.shape
        if self.kind == "zero":
            return np.zeros(shape, np.float32), None
        return self.rng.uniform(-1, 1, shape).astype(np.float32), None


def make_policy(name: str, env):
    """A compared policy for ``env``: ``expert`` is the env's own (:data:`EXPERTS`)."""
    env_id = env.spec.id if env.spec is not None else ENV_ID
    if name == "expert":
        if env_id not in EXPERTS:
            raise ValueError(f"no expert for {env_id}; the experts are of: {', '.join(EXPERTS)}")
        return EXPERTS[env_id](env)
    if name == "adaptive_expert":
        from baselines.expert import FOOT_PLACEMENT, BallisticExpert

        if env_id != ENV_ID:
            raise ValueError(f"adaptive_expert is ImpulsiveWalk-v0's expert with foot placement, not {env_id}'s")
        return BallisticExpert(env, step_lengths=FOOT_PLACEMENT)
    if name == "linear_expert":
        from baselines.linear_expert import LinearizedExpert

        return LinearizedExpert(env)
    if name in ("zero", "random"):
        return ConstantPolicy(env, name)
    raise ValueError(f"unknown policy {name!r}; valid: {', '.join(POLICIES)} (or --run)")


def _ballistic_expert(env):
    from baselines.expert import BallisticExpert

    return BallisticExpert(env)


def _zmp_tracker(env):
    from baselines.zmp.expert import ZMPTracker

    return ZMPTracker(env)


def _assist_expert(env):
    from baselines.assist.expert import AssistExpert

    return AssistExpert(env)


def _brake_expert(env):
    from baselines.brake_expert import BrakeExpert

    return BrakeExpert(env)


EXPERTS = {ENV_ID: _ballistic_expert, ASSIST_WALK: _assist_expert, EXO_WALK_3D: _zmp_tracker, BRAKE_WALK: _brake_expert}
"""Each env's expert: the ballistic solver's (ImpulsiveWalk-v0), the assist solver's
(AssistWalk-v0), the ZMP + IK tracker (ExoWalk3D-v0) or the virtual constraints on the
ballistic gait (BrakeWalk-v0)."""
