"""exo-gym: ballistic walking of a planar biped with an exoskeleton.

``import exo_envs`` registers the environments: ``gymnasium.make("exo_envs/ImpulsiveWalk-v0")``.
"""

import gymnasium

gymnasium.register(
    id="exo_envs/ImpulsiveWalk-v0",
    entry_point="exo_envs.envs.impulsive_walk_v0:ImpulsiveWalkEnv",
    max_episode_steps=None,
)
