"""The rollout units of the training layer's studies (:mod:`train.study`, the noise curve, the
assist study): a policy under a condition, a run's checkpoint chosen on validation, each a unit
of :func:`baselines.studies.units.run_units`, serially or on Ray, resumable; and their results grouped
by condition or policy."""

from __future__ import annotations

from pathlib import Path

from baselines.studies.units import run_units

from .common import ENV_ID
from .manifest import model_digest
from .metrics import run_episodes, summary
from .policies import RunPolicy, make_policy
from .select import SELECTIONS, choose

BASELINES = ("expert", "adaptive_expert", "linear_expert", "zero", "random")


def rollout_unit(unit: dict) -> dict:
    """One rollout of a study, a unit of :func:`baselines.studies.units.run_units`: a PPO run (``run``,
    at ``checkpoint``; None: its final model; its own env) or a baseline ``policy`` (on
    ``env``, ImpulsiveWalk-v0 if not given), ``episodes`` episodes of the env with the
    condition's ``kwargs``; their :func:`train.metrics.summary`."""
    import gymnasium as gym

    if "run" in unit:
        pol = RunPolicy(Path(unit["run"]), None if unit["checkpoint"] is None else Path(unit["checkpoint"]))
        env = pol.wrap(gym.make(pol.config["env_id"], **{**pol.task_kwargs, **unit["kwargs"]}))
    else:
        env = gym.make(unit.get("env", ENV_ID), **unit["kwargs"])
        pol = make_policy(unit["policy"], env)
    try:
        return summary(run_episodes(env, pol, unit["episodes"], unit["seed"], unit.get("policy", ""), verbose=False))
    finally:
        env.close()


def select_unit(unit: dict) -> dict:
    """The checkpoint of the run ``select`` that :func:`train.select.choose` ranks first on the
    conditions ``on`` (with its validation scores), a unit of :func:`baselines.studies.units.run_units`."""
    best = choose(Path(unit["select"]), SELECTIONS[unit["on"]], unit["episodes"])[0]
    return {
        "checkpoint": None if best["checkpoint"] is None else str(best["checkpoint"]),
        **{key: best[key] for key in ("env_steps", "survived", "cost")},
    }


def run_rollouts(units: list[dict], out: Path, backend: str = "serial", address=None, progress=print) -> list[dict]:
    """The summaries of the rollout units, serially or on Ray, each stored in ``out`` as it
    ends (a rerun into ``out`` rolls out only the missing ones)."""

    def said(done, total, unit, s):
        name = Path(unit["run"]).name if "run" in unit else unit["policy"]
        at = f" at {Path(unit['checkpoint']).stem}" if unit.get("checkpoint") else ""
        progress(f"  [{done}/{total}] {name}{at} {unit['condition']}: W {s['W']:.1f} J, survived {s['survived']:.1f}")

    return run_units(rollout_unit, units, out, backend, address, said)


def run_units_of(runs: list[Path], episodes: int, conditions: dict, seed: int = 0, checkpoints=None) -> list[dict]:
    """The rollout units of each run (at its checkpoint; None: its final model) under each
    condition, run by run."""
    return [
        {"run": str(run), "checkpoint": None if ck is None else str(ck), "condition": c, "kwargs": extra}
        | {"episodes": episodes, "seed": seed, "model": model_digest(run, ck)}
        for run, ck in zip(runs, checkpoints or [None] * len(runs))
        for c, extra in conditions.items()
    ]


def baseline_units_of(device: str, episodes: int, conditions: dict, seed: int = 0, names=BASELINES) -> list[dict]:
    """The rollout units of the experts, zero and random (impulse actions) under each condition
    (zero and random on the exact task only, 3 episodes; the linear expert not on PyBullet: it
    linearises the exact engine's flow)."""
    return [
        {"policy": name, "condition": c, "kwargs": {"device": device, **extra}, "seed": seed}
        | {"episodes": episodes if name not in ("zero", "random") else 3}
        for name in names
        for c, extra in conditions.items()
        if not (name in ("zero", "random") and c != "exact")
        and not (name == "linear_expert" and extra.get("engine") == "pybullet")
    ]


def by_condition(units: list[dict], results: list[dict], conditions) -> dict:
    """{condition: [summary per run, in the units' order]}."""
    out = {c: [] for c in conditions}
    for unit, result in zip(units, results):
        out[unit["condition"]].append(result)
    return out


def by_policy(units: list[dict], results: list[dict]) -> dict:
    """{policy: {condition: summary}} of baseline units."""
    out = {}
    for unit, result in zip(units, results):
        out.setdefault(unit["policy"], {})[unit["condition"]] = result
    return out
