"""MCAP logs: channels, counts, monotone log times, and a file whose writer was killed."""

import json
import os
import subprocess
import sys

import gymnasium as gym
import numpy as np
from mcap.reader import make_reader

from exo_envs import IMPULSIVE_WALK as ID
from exo_envs.logs.summary import read_log, summarize
from exo_envs.wrappers import McapRecorder

ACTION = np.array([0.0, -0.4, 0.0, 0.0, 0.1, 0.6], np.float32)


def test_recorder_file_reads_back(tmp_path):
    path = tmp_path / "ep.mcap"
    env = McapRecorder(gym.make(ID, device="passive", max_steps=2), path)
    n_steps = 0
    for ep in range(2):
        env.reset(seed=ep)
        while True:
            _, _, term, trunc, _ = env.step(ACTION)
            n_steps += 1
            if term or trunc:
                break
    env.close()
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        topics = {c.topic for c in summary.channels.values()}
        assert topics == {"/exo/joint_states", "/exo/impulses", "/exo/energy", "/exo/scene"}
        schemas = {s.name: s.encoding for s in summary.schemas.values()}
        assert schemas["foxglove.SceneUpdate"] == "protobuf"  # Foxglove's own well-known schema
        per_topic, times, scenes = {}, {}, []
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if channel.topic == "/exo/scene":
                scenes.append(_decode_protobuf(schema, message.data))
            else:
                assert isinstance(json.loads(message.data), dict)  # our channels are JSON
            per_topic[channel.topic] = per_topic.get(channel.topic, 0) + 1
            times.setdefault(channel.topic, []).append(message.log_time)
    assert per_topic["/exo/energy"] == per_topic["/exo/impulses"] == n_steps
    assert per_topic["/exo/joint_states"] > 10 * n_steps
    assert per_topic["/exo/scene"] == per_topic["/exo/joint_states"] + 2  # one pose per reset too
    for topic, t in times.items():
        assert np.all(np.diff(t) >= 0), topic  # monotone simulation time (ns)
    assert "episode 1" in summarize(str(path))
    entity = scenes[-1].entities[0]  # the stick figure: trunk and two legs, in the sagittal (x, z) plane
    assert entity.id == "biped" and [len(line.points) for line in entity.lines] == [2, 3, 3]
    assert all(abs(p.y) == 0.0 for line in entity.lines for p in line.points)
    assert 0.9 < entity.lines[0].points[0].z < 1.1  # the hip, about a leg length up


def _decode_protobuf(schema, data: bytes):
    """A message decoded by the protobuf runtime from the FileDescriptorSet the file carries (what
    Foxglove does), not by the writer's own classes."""
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    files = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
    pool = descriptor_pool.DescriptorPool()
    for f in files.file:
        pool.Add(f)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name)).FromString(data)


KILLER = """
import os, sys, numpy as np, gymnasium as gym
from exo_envs import IMPULSIVE_WALK as ID
from exo_envs.wrappers import McapRecorder
env = McapRecorder(gym.make(ID, device="passive", max_steps=5), sys.argv[1])
env.reset(seed=0)
env.step(np.array([0.0, -0.4, 0.0, 0.0, 0.1, 0.6], np.float32))
os._exit(1)  # the writer dies mid-episode, without close()
"""


def test_killed_writer_leaves_a_readable_file(tmp_path):
    path = tmp_path / "killed.mcap"
    subprocess.run([sys.executable, "-c", KILLER, str(path)], timeout=300, capture_output=True)
    assert os.path.getsize(path) > 0
    log = read_log(str(path))
    assert log["truncated"]
    topics = [t for t, _, _ in log["messages"]]
    assert topics.count("/exo/energy") == 1 and topics.count("/exo/joint_states") > 10
    out = subprocess.run([sys.executable, "-m", "exo_envs.logs.summary", str(path)], capture_output=True, text=True)
    assert out.returncode == 0 and "truncated" in out.stdout
