"""JSON schemas of the exo-gym MCAP channels (our own) and of Foxglove's SceneUpdate."""

from __future__ import annotations

_NUM = {"type": "number"}
_VEC = {"type": "array", "items": _NUM}

_INT = {"type": "integer"}


def _per_step(title: str, description: str, **properties) -> dict:
    """An object schema of one gait step's message (``episode`` and ``step`` indices first)."""
    return {"title": title, "description": description, "type": "object",
            "properties": {"episode": _INT, "step": _INT, **properties}}


JOINT_STATE = _per_step(
    "exo_gym.JointState", "Single-support state at a fixed rate (SI units, paper coordinates, leg 1 = stance)",
    t=_NUM, q=_VEC, dq=_VEC, theta=_VEC, dtheta=_VEC, hip=_VEC, ankle_torque=_NUM, brake_torque=_NUM,
    reaction=_VEC, stance_leg=_INT,
)
IMPULSES = _per_step(
    "exo_gym.Impulses", "Impulses of one double support (N m s) and the impulsive ground reactions (N s)",
    I_minus=_VEC, I_plus=_VEC, reaction_impulses={"type": "object"},
)
ENERGY = _per_step(
    "exo_gym.StepEnergy", "Energies (J), reward terms and admissibility penalties of one gait step",
    W_ss=_NUM, W_ds=_NUM, W=_NUM, W_device=_NUM, reward=_NUM, reward_energy=_NUM, reward_penalty=_NUM,
    penalties={"type": "object"}, admissible={"type": "boolean"}, event={"type": "string"},
)
_XYZ = {"type": "object", "properties": {"x": _NUM, "y": _NUM, "z": _NUM}}
SCENE_UPDATE = {
    "title": "foxglove.SceneUpdate",
    "description": "An update to the entities displayed in a 3D scene (Foxglove well-known schema)",
    "type": "object",
    "properties": {
        "deletions": {"type": "array", "items": {"type": "object"}},
        "entities": {
            "type": "array",
            "items": {
                "type": "object",
                "properties": {
                    "timestamp": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
                    "frame_id": {"type": "string"}, "id": {"type": "string"},
                    "lifetime": {"type": "object"}, "frame_locked": {"type": "boolean"},
                    "lines": {"type": "array", "items": {"type": "object", "properties": {
                        "type": {"type": "integer"}, "pose": {"type": "object"}, "thickness": _NUM,
                        "scale_invariant": {"type": "boolean"}, "points": {"type": "array", "items": _XYZ},
                        "color": {"type": "object"}, "colors": {"type": "array"}, "indices": {"type": "array"}}}},
                    "spheres": {"type": "array"}, "arrows": {"type": "array"}, "cubes": {"type": "array"},
                    "cylinders": {"type": "array"}, "triangles": {"type": "array"}, "texts": {"type": "array"},
                    "models": {"type": "array"}, "metadata": {"type": "array"},
                },
            },
        },
    },
}
CHANNELS = {
    "/exo/joint_states": JOINT_STATE,
    "/exo/impulses": IMPULSES,
    "/exo/energy": ENERGY,
    "/exo/scene": SCENE_UPDATE,
}
