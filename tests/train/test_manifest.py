"""The run manifest (train.manifest): one typed run.json per run folder."""

import json

import pytest

from train.manifest import RunManifest, manifest_from_config, read_manifest, write_manifest

ID = "exo_envs/ImpulsiveWalk-v0"


def test_a_manifest_round_trips_and_refuses_what_is_not_one(tmp_path):
    m = RunManifest("finetune", ID, {"device": "passive"}, "robust", 3, 1000, "abc", parent="runs/a")
    write_manifest(tmp_path, m)
    assert read_manifest(tmp_path) == m
    with pytest.raises(ValueError, match="unknown run kind"):
        RunManifest("bc", ID, {}, None, 0, 0, None)
    with pytest.raises(ValueError, match="parent"):
        RunManifest("ppo", ID, {}, None, 0, 0, None, parent="runs/a")
    (tmp_path / "run.json").write_text(json.dumps({"kind": "ppo"})[:-3])  # truncated
    with pytest.raises(ValueError, match="not a run manifest"):
        read_manifest(tmp_path)
    with pytest.raises(FileNotFoundError, match="migrate"):
        read_manifest(tmp_path / "nowhere")


@pytest.mark.parametrize(
    "extra,kind",
    [
        ({}, "ppo"),
        ({"init": "runs/first"}, "finetune"),
        ({"imitation": {"algorithm": "DAgger", "iterations": 5}}, "dagger"),
        ({"imitation": {"algorithm": "DAgger", "iterations": 1}}, "imitation"),
    ],
)
def test_old_config_yaml_migrates_to_its_kind(tmp_path, extra, kind):
    config = {"env_id": ID, "env_kwargs": {"device": "passive"}, "seed": 2, "timesteps": 640, **extra}
    m = manifest_from_config(tmp_path, config)
    assert (m.kind, m.seed, m.steps, m.model_digest) == (kind, 2, 640, None)
    shipped = {**config, "selected_checkpoint": {"env_steps": 320}}
    assert manifest_from_config(tmp_path, shipped).steps == 320
