"""The periodic ballistic gaits: Aoustin & Formalskii 2017's single-support dynamics (eqs. 11-18), the
fixed-step integrator and the boundary value problem that defines the gait, and Aoustin 2015's
(:mod:`exo_envs.gait.assist`, eqs. 7-8). It sits below the envs: their start state and the
exact engine's physics come from here."""

from .bvp import BallisticBVP, BallisticMotion, periodic_gait
from .checks import Check, gait_checks
from .single_support import SingleSupport

__all__ = ["BallisticBVP", "BallisticMotion", "Check", "SingleSupport", "gait_checks", "periodic_gait"]
