"""Soliman et al.: the lumped human + exoskeleton of Soliman, Sendur & Ugurlu in 3-D: a floating
pelvis-and-upper-body, 4 actuated joints per leg (hip F/E and A/A, knee F/E, ankle D/PF),
box feet."""

from .parameters import JOINTS, SEGMENTS, Exo3DParameters
from .urdf import exo3d_urdf

__all__ = ["Exo3DParameters", "JOINTS", "SEGMENTS", "exo3d_urdf"]
