"""A run folder's identity: one typed ``run.json``, written by :func:`write_manifest` and read
by :func:`read_manifest` (``config.yaml`` beside it keeps the hyper-parameters used).

    python -m train.manifest migrate RUN [RUN ...]   # old folders: run.json from config.yaml, once

Fields: the kind (:data:`KINDS`), the env id and kwargs, the preset, the seed, the env steps
trained on (PPO) or labelled (imitation), the model's digest (:func:`model_digest`) and the
parent run a fine-tuning started from.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import sys
from pathlib import Path

import yaml

from baselines.cli import OneLineParser

KINDS = ("ppo", "imitation", "dagger", "finetune")
"""``ppo``: PPO from scratch (train.ppo); ``imitation``: one fit to the expert's labels
(train.imitate, one iteration); ``dagger``: DAgger's iterations (train.imitate); ``finetune``:
PPO from another run's weights (train.ppo --init)."""
MANIFEST = "run.json"


def model_digest(run: Path, checkpoint=None) -> str | None:
    """The first 16 hex digits of the SHA-256 of the run's model file (its ``checkpoint``, or
    ``model.zip``); None when there is no model file yet."""
    path = Path(checkpoint) if checkpoint is not None else Path(run) / "model.zip"
    return hashlib.sha256(path.read_bytes()).hexdigest()[:16] if path.is_file() else None


@dataclasses.dataclass(frozen=True)
class RunManifest:
    """See the module docstring."""

    kind: str
    env_id: str
    env_kwargs: dict
    preset: str | None
    seed: int
    steps: int
    model_digest: str | None
    parent: str | None = None

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"unknown run kind {self.kind!r}; valid: {', '.join(KINDS)}")
        if (self.kind == "finetune") != (self.parent is not None):
            raise ValueError("a finetune run names its parent run, and only a finetune run does")

    @property
    def imitated(self) -> bool:
        """Trained on the expert's labels (no reward optimised)."""
        return self.kind in ("imitation", "dagger")


def write_manifest(run: Path, manifest: RunManifest) -> Path:
    path = Path(run) / MANIFEST
    path.write_text(json.dumps(dataclasses.asdict(manifest), indent=2) + "\n")
    return path


def read_manifest(run: Path) -> RunManifest:
    """The run's manifest; a clear error for a folder without one (migrate it) or a broken one."""
    path = Path(run) / MANIFEST
    if not path.is_file():
        raise FileNotFoundError(f"{run} has no {MANIFEST}: python -m train.manifest migrate {run}")
    try:
        fields = json.loads(path.read_text())
        return RunManifest(**fields)
    except (json.JSONDecodeError, TypeError) as exc:
        raise ValueError(f"{path} is not a run manifest ({exc})") from exc


def manifest_from_config(run: Path, config: dict, preset: str | None = None) -> RunManifest:
    """The manifest of a run folder from its ``config.yaml`` (what train.ppo and train.imitate
    write beside it; the one reader that looks at its keys, for :func:`migrate`)."""
    imitation = config.get("imitation")
    if imitation is not None:
        kind = "dagger" if imitation.get("iterations", 1) > 1 else "imitation"
    else:
        kind = "finetune" if config.get("init") else "ppo"
    return RunManifest(
        kind=kind,
        env_id=config["env_id"],
        env_kwargs=dict(config.get("env_kwargs", {})),
        preset=preset if preset is not None else config.get("preset"),
        seed=int(config["seed"]),
        steps=int(config.get("selected_checkpoint", {}).get("env_steps", config.get("timesteps", 0))),
        model_digest=model_digest(run),
        parent=config.get("init"),
    )


def migrate(run: Path) -> Path:
    """Write ``run.json`` for an old run folder from its ``config.yaml``."""
    config = yaml.safe_load((Path(run) / "config.yaml").read_text())
    return write_manifest(run, manifest_from_config(run, config))


def main(argv=None) -> int:
    ap = OneLineParser(prog="python -m train.manifest", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    m = sub.add_parser("migrate", help="write run.json for old run folders from their config.yaml")
    m.add_argument("runs", type=Path, nargs="+")
    args = ap.parse_args(argv)
    for run in args.runs:
        if not (run / "config.yaml").is_file():
            print(f"python -m train.manifest: error: {run} has no config.yaml", file=sys.stderr)
            return 2
        print(migrate(run))
    return 0


if __name__ == "__main__":
    sys.exit(main())
