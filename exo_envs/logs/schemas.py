"""JSON schemas of the exo-gym MCAP channels (our own)."""

from __future__ import annotations

_NUM = {"type": "number"}
_VEC = {"type": "array", "items": _NUM}

_INT = {"type": "integer"}
_STATE = {"t": _NUM, "q": _VEC, "dq": _VEC, "theta": _VEC}
"""The walker's state in every state message: time (s), joint angles and rates, absolute angles."""
_REWARD = {"reward": _NUM, "penalties": {"type": "object"}}
"""The reward and its admissibility penalties by check, in every message that carries them."""


def _per_step(title: str, description: str, **properties) -> dict:
    """An object schema of one gait step's message (``episode`` and ``step`` indices first)."""
    return {
        "title": title,
        "description": description,
        "type": "object",
        "properties": {"episode": _INT, "step": _INT, **properties},
    }


JOINT_STATE = _per_step(
    "exo_gym.JointState",
    "Single-support state at a fixed rate (SI units, paper coordinates, leg 1 = stance)",
    **_STATE,
    dtheta=_VEC,
    hip=_VEC,
    ankle_torque=_NUM,
    brake_torque=_NUM,
    reaction=_VEC,
    stance_leg=_INT,
)
IMPULSES = _per_step(
    "exo_gym.Impulses",
    "Impulses of one double support (N m s) and the impulsive ground reactions (N s)",
    I_minus=_VEC,
    I_plus=_VEC,
    reaction_impulses={"type": "object"},
)
ENERGY = _per_step(
    "exo_gym.StepEnergy",
    "Energies (J), reward terms and admissibility penalties of one gait step",
    W_ss=_NUM,
    W_ds=_NUM,
    W=_NUM,
    W_device=_NUM,
    **_REWARD,
    reward_energy=_NUM,
    reward_penalty=_NUM,
    admissible={"type": "boolean"},
    event={"type": "string"},
)
CHANNELS = {
    "/exo/joint_states": JOINT_STATE,
    "/exo/impulses": IMPULSES,
    "/exo/energy": ENERGY,
}
"""Our JSON channels; ``/exo/scene`` is Foxglove's typed SceneUpdate (``foxglove-sdk``)."""

CONTROL_STEP = _per_step(
    "exo_gym.ControlStep",
    "One control step of BrakeWalk-v0 (SI units, paper coordinates, leg 1 = stance)",
    **_STATE,
    hip=_VEC,
    torques=_VEC,
    brake_modes=_VEC,
    brake_torque=_VEC,
    energy=_NUM,
    **_REWARD,
    stance_leg=_INT,
)
GAIT_STEP = _per_step(
    "exo_gym.GaitStep",
    "One walked gait step of BrakeWalk-v0: the human's energy (J), its length (m) and duration (s)",
    W=_NUM,
    step_length=_NUM,
    step_duration=_NUM,
    event={"type": "string"},
)
BRAKE_CHANNELS = {"/exo/control": CONTROL_STEP, "/exo/gait_steps": GAIT_STEP}
"""BrakeWalk-v0's JSON channels (:class:`exo_envs.wrappers.BrakeMcapRecorder`)."""
