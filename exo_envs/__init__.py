"""exo-gym: ballistic walking of a planar biped with an exoskeleton.

Docstrings cite the papers by these tags, e.g. ``[AF17, eq. 21]``:

- [AF17] Aoustin & Formalskii, Walking of biped with passive exoskeleton: evaluation of
  energy consumption, Multibody System Dynamics, 2017 (the planar biped, Aoustin & Formalskii 2017);
- [A15] Aoustin, Walking gait of a biped with a wearable walking assist device, Int. J.
  Humanoid Robotics, 2015 (the actuated device, Aoustin 2015);
- [SSU] Soliman, Sendur & Ugurlu, 3-D dynamic walking trajectory generation for a bipedal
  exoskeleton with underactuated legs (the 3-D ZMP walk, Soliman et al.).

``import exo_envs`` registers the environments: ``gymnasium.make("exo_envs/ImpulsiveWalk-v0")``, and
its batched twin ``gymnasium.make_vec("exo_envs/ImpulsiveWalk-v0", num_envs=64,
vectorization_mode="vector_entry_point")``.
"""

import gymnasium

from .optional import installed

if installed("torch"):
    # torch before pinocchio (exo_envs' models import it): pinocchio loads libgomp, and torch
    # loaded after it runs its small MKL ops (a policy's tanh) through OpenMP regions, PPO 7x
    # slower (1 050 against 7 050 steps/s here, benchmarks/bench_ppo.py after `import pinocchio`)
    import torch  # noqa: F401

IMPULSIVE_WALK = "exo_envs/ImpulsiveWalk-v0"
"""The id of the impulsive-walk env (Aoustin & Formalskii 2017)."""

gymnasium.register(
    id=IMPULSIVE_WALK,
    entry_point="exo_envs.envs.impulsive_walk_v0:ImpulsiveWalkEnv",
    vector_entry_point="exo_envs.envs.impulsive_walk_vector_v0:ImpulsiveWalkVectorEnv",
    max_episode_steps=None,
)

ASSIST_WALK = "exo_envs/AssistWalk-v0"
"""The id of the assist-device env (Aoustin 2015)."""

gymnasium.register(
    id=ASSIST_WALK,
    entry_point="exo_envs.envs.assist_walk_v0:AssistWalkEnv",
    vector_entry_point="exo_envs.envs.assist_walk_vector_v0:AssistWalkVectorEnv",
    max_episode_steps=None,
)

EXO_WALK_3D = "exo_envs/ExoWalk3D-v0"
"""The id of the 3-D exoskeleton env (Soliman et al.)."""

gymnasium.register(id=EXO_WALK_3D, entry_point="exo_envs.envs.exo_walk_3d_v0:ExoWalk3DEnv", max_episode_steps=None)

BRAKE_WALK = "exo_envs/BrakeWalk-v0"
"""The id of the torque-level env with brake-lock knees (Aoustin & Formalskii 2017's biped)."""

gymnasium.register(
    id=BRAKE_WALK,
    entry_point="exo_envs.envs.brake_walk_v0:BrakeWalkEnv",
    vector_entry_point="exo_envs.envs.brake_walk_vector_v0:BrakeWalkVectorEnv",
    max_episode_steps=None,
)

ENV_IDS = (IMPULSIVE_WALK, ASSIST_WALK, EXO_WALK_3D, BRAKE_WALK)
"""Every env this package registers."""


def config_class(env_id: str):
    """The config class of one of :data:`ENV_IDS` (its kwargs' ranges, units and, by
    ``randomisations()``, the kwargs that set domain randomisation)."""
    from gymnasium.envs.registration import load_env_creator

    if env_id not in ENV_IDS:
        raise ValueError(f"unknown env id {env_id!r}; valid: {', '.join(ENV_IDS)}")
    return load_env_creator(gymnasium.spec(env_id).entry_point).CONFIG
