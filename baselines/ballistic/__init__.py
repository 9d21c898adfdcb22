"""Reference solver of Aoustin & Formalskii 2017: the ballistic single-support BVP and the optimal impulses
of the instantaneous double support. ``python -m baselines.ballistic --help``."""

from exo_envs.gait.bvp import BallisticBVP, BallisticMotion
from exo_envs.model.double_support import DoubleSupportProblem

from .double_support import DoubleSupportSolution, solve_double_support
from .solver import GaitSolution, double_support_problem, solve_gait

__all__ = [
    "BallisticBVP",
    "BallisticMotion",
    "DoubleSupportProblem",
    "DoubleSupportSolution",
    "GaitSolution",
    "double_support_problem",
    "solve_double_support",
    "solve_gait",
]
