"""The PyBullet world of the biped (single support) built from the model's URDF."""

from .world import BipedWorld, SingleSupportResult

__all__ = ["BipedWorld", "SingleSupportResult"]
