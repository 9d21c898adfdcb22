"""Gymnasium wrappers of exo-gym."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np

from exo_envs.logs.schemas import BRAKE_CHANNELS, CHANNELS
from exo_envs.model.coordinates import joint_variables
from exo_envs.model.geometry import joint_positions
from exo_envs.optional import require

_LEG_COLORS = {1: (0.12, 0.47, 0.71), 2: (1.0, 0.5, 0.05)}


class _McapWriter(gym.Wrapper):
    """An MCAP file written by the Foxglove SDK (``foxglove-sdk``) beside an env: our JSON
    channels ``channels`` (topic -> JSON schema, :mod:`exo_envs.logs.schemas`) and
    ``/exo/scene``, the stick figure as Foxglove's typed ``foxglove.SceneUpdate`` (protobuf) for
    the 3-D panel. Log times are simulation time in nanoseconds since the first reset."""

    def __init__(self, env: gym.Env, path: str, channels: dict):
        foxglove = require("foxglove")  # the 'logs' extra
        SceneUpdateChannel = require("foxglove.channels").SceneUpdateChannel

        super().__init__(env)
        self.path = str(path)
        self.context = foxglove.Context()  # this file's channels only
        try:
            self.writer = foxglove.open_mcap(self.path, allow_overwrite=True, context=self.context)
        except Exception as exc:  # foxglove's own error ("os error 2") names no path
            raise OSError(f"cannot write the MCAP log {self.path}: {exc}") from exc
        self.channels = {
            topic: foxglove.Channel(
                topic,
                schema=foxglove.Schema(name=schema["title"], encoding="jsonschema", data=json.dumps(schema).encode()),
                message_encoding="json",
                context=self.context,
            )
            for topic, schema in channels.items()
        }
        self.scene = SceneUpdateChannel("/exo/scene", context=self.context)
        self.episode, self.step_index, self.time_ns = -1, 0, 0

    def _write(self, topic: str, t_ns: int, data: dict):
        self.channels[topic].log(json.dumps(data, default=_to_json).encode(), log_time=t_ns)

    def _flush(self):
        """Flush the step to disk; a full disk or a vanished file is an ``OSError`` naming the log
        (what was flushed before stays readable: :mod:`exo_envs.logs.summary`)."""
        try:
            self.writer.flush()
        except Exception as exc:
            raise OSError(f"cannot write the MCAP log {self.path}: {exc}") from exc

    def _model(self):
        """The biped's model (its link lengths draw the scene)."""
        return self.env.unwrapped.model

    def _write_scene(self, t_ns: int, x, stance_leg: int):
        self.scene.log(scene_update(self._model(), x, stance_leg, t_ns), log_time=t_ns)

    def close(self):
        if self.writer is not None:
            self.writer.close()
            self.writer = None
        super().close()


class McapRecorder(_McapWriter):
    """Record every episode of an ImpulsiveWalk env to one MCAP file.

    Channels: ``/exo/joint_states`` (single support every ``state_stride`` recorded samples: 20
    ms on the exact engine), ``/exo/impulses`` and ``/exo/energy`` (one per gait step), and
    ``/exo/scene`` (:class:`_McapWriter`). The writer is flushed after every gait step, so a crash
    loses at most the step in flight; ``close()`` finalises the file.
    ``benchmarks/mcap_scene.py`` compares this with a hand-written JSON SceneUpdate.
    """

    def __init__(self, env: gym.Env, path: str, state_stride: int = 2):
        super().__init__(env, path, CHANNELS)
        self.stride = int(state_stride)

    def _model(self):
        return self.env.unwrapped.gait_step.model  # model randomisation swaps it per episode

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.episode += 1
        self.step_index = 0
        self._write_scene(self.time_ns, self.env.unwrapped.pre_impact_state[0], self.env.unwrapped.stance_leg)
        self._flush()
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        env = self.env.unwrapped
        base = {"episode": self.episode, "step": self.step_index}
        self._write(
            "/exo/impulses",
            self.time_ns,
            {
                **base,
                "I_minus": info["impulses_minus"],
                "I_plus": info["impulses_plus"],
                "reaction_impulses": info["reaction_impulses"],
            },
        )
        trace = env.last_trace or {}
        t0 = self.time_ns
        for i in range(0, len(trace.get("t", [])), self.stride):
            t_ns = t0 + int(round(trace["t"][i] * 1e9))
            x, xd = trace["x"][i], trace["xdot"][i]
            self._write(
                "/exo/joint_states",
                t_ns,
                {
                    **base,
                    "t": trace["t"][i],
                    "q": x[:5],
                    "dq": xd[:5],
                    "theta": joint_variables(x),
                    "dtheta": joint_variables(xd),
                    "hip": x[5:7],
                    "ankle_torque": trace["ankle_torque"][i],
                    "brake_torque": trace["brake_torque"][i],
                    "reaction": trace["reaction"][i],
                    "stance_leg": env.stance_leg,
                },
            )
            self._write_scene(t_ns, x, env.stance_leg)
        self.time_ns = t0 + int(round(info["step_duration"] * 1e9))
        self._write(
            "/exo/energy",
            self.time_ns,
            {
                **base,
                "W_ss": info["W_ss"],
                "W_ds": info["W_ds"],
                "W": info["W"],
                "W_device": info["W_device"],
                "reward": reward,
                "reward_energy": info["reward_energy"],
                "reward_penalty": info["reward_penalty"],
                "penalties": info["penalties"],
                "admissible": info["admissible"],
                "event": info["event"],
            },
        )
        self._flush()  # close the chunk: a crash loses at most the next step
        self.step_index += 1
        return obs, reward, terminated, truncated, info


class BrakeMcapRecorder(_McapWriter):
    """Record every episode of a BrakeWalk env to one MCAP file: ``/exo/control`` (every
    ``stride``-th control step: the state, the torques the env applied (after any residual
    wrapper), the brakes, the energy and the reward's terms), ``/exo/gait_steps`` (one per touchdown) and
    ``/exo/scene``. Flushed after every gait step and at the episode's end."""

    def __init__(self, env: gym.Env, path: str, stride: int = 2):
        super().__init__(env, path, BRAKE_CHANNELS)
        self.stride = int(stride)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.episode += 1
        self.step_index = 0
        env = self.env.unwrapped
        self._write_scene(self.time_ns, env.configuration, env.stance_leg)
        self._flush()
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        env = self.env.unwrapped
        self.time_ns += int(round(1e9 / env.config.control_hz))
        base = {"episode": self.episode, "step": self.step_index}
        x = env.configuration
        s, t = env.state
        if self.step_index % self.stride == 0:
            self._write(
                "/exo/control",
                self.time_ns,
                {
                    **base,
                    "t": t,
                    "q": s[:5],
                    "dq": s[5:10],
                    "theta": joint_variables(x),
                    "hip": x[5:7],
                    "torques": info["torques"],
                    "brake_modes": env.brake_modes,
                    "brake_torque": info["brake_torque"],
                    "energy": info["energy"],
                    "reward": reward,
                    **{k: v for k, v in info.items() if k.startswith("reward_")},
                    "penalties": info["penalties"],
                    "stance_leg": env.stance_leg,
                },
            )
            self._write_scene(self.time_ns, x, env.stance_leg)
        if info["touchdown"] or terminated or truncated:
            if info["touchdown"]:
                self._write(
                    "/exo/gait_steps",
                    self.time_ns,
                    {**base, "W": info["step_energy"], "step_length": info["step_length"],
                     "step_duration": info["step_duration"], "event": info["event"]},
                )  # fmt: skip
            self._flush()
        self.step_index += 1
        return obs, reward, terminated, truncated, info


def scene_update(model, x, stance_leg: int, t_ns: int):
    """The stick figure of configuration ``x`` as a typed ``foxglove.SceneUpdate`` (trunk, then
    the paper's legs 1 and 2 coloured by physical leg, in the world's x-z plane)."""
    from foxglove.messages import (
        Color,
        LinePrimitive,
        LinePrimitiveLineType,
        Point3,
        SceneEntity,
        SceneUpdate,
        Timestamp,
    )

    p = joint_positions(model, x)
    physical = {1: stance_leg, 2: 3 - stance_leg}  # paper leg -> physical leg (colour)

    def line(points, rgb):
        return LinePrimitive(
            type=LinePrimitiveLineType.LineStrip,
            thickness=0.03,
            color=Color(r=rgb[0], g=rgb[1], b=rgb[2], a=1.0),
            points=[Point3(x=float(q[0]), y=0.0, z=float(q[1])) for q in points],
        )

    lines = [line([p["hip"], p["head"]], (0.1, 0.1, 0.1))]
    lines += [line([p[f"ankle_{leg}"], p[f"knee_{leg}"], p["hip"]], _LEG_COLORS[physical[leg]]) for leg in (1, 2)]
    sec, nsec = divmod(t_ns, 1_000_000_000)
    return SceneUpdate(
        entities=[SceneEntity(timestamp=Timestamp(sec=sec, nsec=nsec), frame_id="world", id="biped", lines=lines)]
    )


def _to_json(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value)}")
