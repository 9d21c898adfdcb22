"""Reference solver of Aoustin 2015 (the biped in a wearable walking-assist device): the
ballistic BVP and the optimal impulse distributions of Figs. 11-12.
``python -m baselines.assist --help``."""

from .solver import CRITERIA, AssistSolution, double_support_problem, solve_assist, solve_histogram

__all__ = ["CRITERIA", "AssistSolution", "double_support_problem", "solve_assist", "solve_histogram"]
