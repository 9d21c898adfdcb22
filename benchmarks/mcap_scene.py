"""The scene channel of the MCAP logs: Foxglove SDK's typed ``foxglove.SceneUpdate``
(protobuf, what :class:`exo_envs.wrappers.McapRecorder` writes) against the hand-written JSON
SceneUpdate with its own JSON schema written by the ``mcap`` package (what it wrote before).

    python benchmarks/mcap_scene.py [--steps 10]

Prints, for the same stick figures (every recorded sample of ``--steps`` single supports),
the write time per message as a ratio to the JSON baseline measured in the same run, the file
sizes, and each file's schema and message encodings as Foxglove sees them.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time

import gymnasium as gym
import numpy as np

from exo_envs import IMPULSIVE_WALK as ID
from exo_envs.model.geometry import joint_positions
from exo_envs.wrappers import scene_update

JSON_SCENE_SCHEMA = {
    "title": "foxglove.SceneUpdate",
    "type": "object",
    "properties": {"deletions": {"type": "array"}, "entities": {"type": "array"}},
}


def json_scene(model, x, t_ns: int) -> bytes:
    """The same three lines as :func:`exo_envs.wrappers.scene_update`, as Foxglove's JSON form."""
    p = joint_positions(model, x)
    pose = {"position": {"x": 0, "y": 0, "z": 0}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}}

    def line(points, rgb):
        return {
            "type": 0,
            "pose": pose,
            "thickness": 0.03,
            "scale_invariant": False,
            "points": [{"x": float(q[0]), "y": 0.0, "z": float(q[1])} for q in points],
            "color": dict(zip("rgba", (*rgb, 1.0))),
            "colors": [],
            "indices": [],
        }

    lines = [line([p["hip"], p["head"]], (0.1, 0.1, 0.1))]
    lines += [line([p[f"ankle_{k}"], p[f"knee_{k}"], p["hip"]], (0.12, 0.47, 0.71)) for k in (1, 2)]
    sec, nsec = divmod(t_ns, 1_000_000_000)
    entity = {
        "timestamp": {"sec": sec, "nsec": nsec},
        "frame_id": "world",
        "id": "biped",
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": False,
        "metadata": [],
        "lines": lines,
        "spheres": [],
        "arrows": [],
        "cubes": [],
        "cylinders": [],
        "triangles": [],
        "texts": [],
        "models": [],
    }
    return json.dumps({"deletions": [], "entities": [entity]}).encode()


def write_json(path: str, model, states) -> None:
    from mcap.writer import Writer

    with open(path, "wb") as f:
        writer = Writer(f)
        writer.start(profile="", library="exo-gym")
        schema = writer.register_schema("foxglove.SceneUpdate", "jsonschema", json.dumps(JSON_SCENE_SCHEMA).encode())
        channel = writer.register_channel("/exo/scene", "json", schema)
        for k, x in enumerate(states):
            t = k * 2_000_000
            writer.add_message(channel, log_time=t, publish_time=t, data=json_scene(model, x, t))
        writer.finish()


def write_sdk(path: str, model, states) -> None:
    import foxglove
    from foxglove.channels import SceneUpdateChannel

    context = foxglove.Context()
    with foxglove.open_mcap(path, allow_overwrite=True, context=context):
        channel = SceneUpdateChannel("/exo/scene", context=context)
        for k, x in enumerate(states):
            t = k * 2_000_000
            channel.log(scene_update(model, x, 1, t), log_time=t)


def encodings(path: str) -> str:
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    return ", ".join(
        f"{summary.schemas[c.schema_id].name} ({summary.schemas[c.schema_id].encoding} schema, "
        f"{c.message_encoding} messages, {summary.statistics.message_count} messages)"
        for c in summary.channels.values()
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=10)
    args = ap.parse_args()
    env = gym.make(ID, action_mode="velocity", max_steps=args.steps)
    env.reset(seed=0)
    states = []
    for _ in range(args.steps):
        env.step(np.zeros(env.action_space.shape, np.float32))
        states += list(env.unwrapped.last_trace["x"])
    model = env.unwrapped.gait_step.model
    with tempfile.TemporaryDirectory() as tmp:
        rows = {}
        for name, write in (("JSON + mcap (baseline)", write_json), ("foxglove-sdk typed", write_sdk)):
            path = os.path.join(tmp, name.split()[0] + ".mcap")
            t0 = time.perf_counter()
            write(path, model, states)
            rows[name] = (time.perf_counter() - t0) / len(states), os.path.getsize(path), encodings(path)
    base_t, base_size, _ = rows["JSON + mcap (baseline)"]
    print(f"{len(states)} scene messages ({args.steps} single supports)")
    for name, (t, size, enc) in rows.items():
        print(
            f"  {name:24s} {1e6 * t:7.1f} us/message (x{base_t / t:4.1f} vs baseline)  "
            f"{size / 1024:7.1f} KiB ({100 * size / base_size:3.0f} %)  {enc}"
        )


if __name__ == "__main__":
    main()
