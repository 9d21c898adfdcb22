"""One gait step as a domain object, under the envs: Aoustin & Formalskii 2017's :class:`BallisticStep` and
Aoustin 2015's :class:`AssistStep` (action codec, double support, checks, energy, target
terms), and the one reward composition they share (:mod:`exo_envs.task.reward`)."""

from .assist_step import AssistOutcome, AssistStep
from .ballistic_step import BallisticStep, Impulses, NominalGait, shared_step
from .reward import (
    TERMS,
    RewardWeights,
    admissible,
    compose_reward,
    dead_band,
    graded_violation,
    violations,
)
from .step_outcome import NO_PROJECTION, Projection, StepOutcome

__all__ = [
    "NO_PROJECTION",
    "TERMS",
    "AssistOutcome",
    "AssistStep",
    "BallisticStep",
    "Impulses",
    "NominalGait",
    "Projection",
    "RewardWeights",
    "StepOutcome",
    "admissible",
    "compose_reward",
    "dead_band",
    "graded_violation",
    "shared_step",
    "violations",
]
