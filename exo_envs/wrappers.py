"""Gymnasium wrappers of exo-gym."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
from mcap.writer import Writer

from exo_envs.model.coordinates import joint_variables
from exo_envs.model.geometry import joint_positions
from exo_envs.logs.schemas import CHANNELS

_LEG_COLORS = {1: {"r": 0.12, "g": 0.47, "b": 0.71, "a": 1.0}, 2: {"r": 1.0, "g": 0.5, "b": 0.05, "a": 1.0}}


class McapRecorder(gym.Wrapper):
    """Record every episode of an ImpulsiveWalk env to one MCAP file (JSON channels).

    Channels: ``/exo/joint_states`` (single support every ``state_stride`` recorded samples),
    ``/exo/impulses`` and ``/exo/energy`` (one per gait step) and ``/exo/scene``
    (``foxglove.SceneUpdate`` stick figure for Foxglove's 3-D panel). Log times are simulation
    time in nanoseconds since the first reset. The current chunk is closed after every gait
    step, so a crash loses at most the step in flight; ``close()`` finalises the file.
    """

    def __init__(self, env: gym.Env, path: str, state_stride: int = 5):
        super().__init__(env)
        self.path, self.stride = str(path), int(state_stride)
        self._file = open(self.path, "wb")
        self.writer = Writer(self._file)
        self.writer.start(profile="", library="exo-gym")
        self.channels = {}
        for topic, schema in CHANNELS.items():
            sid = self.writer.register_schema(schema["title"], "jsonschema", json.dumps(schema).encode())
            self.channels[topic] = self.writer.register_channel(topic, "json", sid)
        self.episode, self.step_index, self.time_ns = -1, 0, 0

    def _write(self, topic: str, t_ns: int, data: dict):
        self.writer.add_message(self.channels[topic], log_time=t_ns, publish_time=t_ns,
                                data=json.dumps(data, default=_to_json).encode())

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.episode += 1
        self.step_index = 0
        self._write_scene(self.time_ns, self.env.unwrapped.pre_impact_state[0], self.env.unwrapped.stance_leg)
        self.writer.flush()
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        env = self.env.unwrapped
        base = {"episode": self.episode, "step": self.step_index}
        self._write("/exo/impulses", self.time_ns, {**base, "I_minus": info["impulses_minus"],
                                                    "I_plus": info["impulses_plus"],
                                                    "reaction_impulses": info["reaction_impulses"]})
        trace = env.last_trace or {}
        t0 = self.time_ns
        for i in range(0, len(trace.get("t", [])), self.stride):
            t_ns = t0 + int(round(trace["t"][i] * 1e9))
            x, xd = trace["x"][i], trace["xdot"][i]
            self._write("/exo/joint_states", t_ns, {
                **base, "t": trace["t"][i], "q": x[:5], "dq": xd[:5], "theta": joint_variables(x),
                "dtheta": joint_variables(xd), "hip": x[5:7], "ankle_torque": trace["ankle_torque"][i],
                "brake_torque": trace["brake_torque"][i], "reaction": trace["reaction"][i],
                "stance_leg": env.stance_leg})
            self._write_scene(t_ns, x, env.stance_leg)
        self.time_ns = t0 + int(round(info["step_duration"] * 1e9))
        self._write("/exo/energy", self.time_ns, {
            **base, "W_ss": info["W_ss"], "W_ds": info["W_ds"], "W": info["W"], "W_device": info["W_device"],
            "reward": reward, "reward_energy": info["reward_energy"], "reward_penalty": info["reward_penalty"],
            "penalties": info["penalties"], "admissible": info["admissible"], "event": info["event"]})
        self.writer.flush()  # close the chunk: a crash loses at most the next step
        self.step_index += 1
        return obs, reward, terminated, truncated, info

    def _write_scene(self, t_ns: int, x, stance_leg: int):
        model = self.env.unwrapped.model
        p = joint_positions(model, x)
        physical = {1: stance_leg, 2: 3 - stance_leg}  # paper leg -> physical leg (colour)

        def pt(v):
            return {"x": float(v[0]), "y": 0.0, "z": float(v[1])}

        def line(points, color):
            return {"type": 0, "pose": {"position": {"x": 0, "y": 0, "z": 0}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}},
                    "thickness": 0.03, "scale_invariant": False, "points": [pt(q) for q in points],
                    "color": color, "colors": [], "indices": []}

        lines = [line([p["hip"], p["head"]], {"r": 0.1, "g": 0.1, "b": 0.1, "a": 1.0})]
        for leg in (1, 2):
            lines.append(line([p[f"ankle_{leg}"], p[f"knee_{leg}"], p["hip"]], _LEG_COLORS[physical[leg]]))
        sec, nsec = divmod(t_ns, 1_000_000_000)
        entity = {"timestamp": {"sec": sec, "nsec": nsec}, "frame_id": "world", "id": "biped",
                  "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": False, "metadata": [], "lines": lines,
                  "spheres": [], "arrows": [], "cubes": [], "cylinders": [], "triangles": [], "texts": [], "models": []}
        self._write("/exo/scene", t_ns, {"deletions": [], "entities": [entity]})

    def close(self):
        if self.writer is not None:
            self.writer.finish()
            self._file.close()
            self.writer = None
        super().close()


def _to_json(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value)}")
