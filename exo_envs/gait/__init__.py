"""The periodic ballistic gait of seed 000 (section 3.3): single-support dynamics (eqs.
11-18), the fixed-step integrator and the boundary value problem that defines the gait.
It sits below the envs: their start state and the exact engine's physics come from here."""

from .bvp import BallisticBVP, BallisticMotion, Check, gait_checks, periodic_gait
from .single_support import SingleSupport

__all__ = ["BallisticBVP", "BallisticMotion", "Check", "SingleSupport", "gait_checks", "periodic_gait"]
