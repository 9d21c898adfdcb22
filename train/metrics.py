"""Rollout summaries of a report: the per-step records of a policy's episodes and their
means (W per walked step split W_ss / W_ds, admissible-step rate, steps survived)."""

from __future__ import annotations

import sys

import numpy as np

from exo_envs.model.coordinates import joint_variables
from exo_envs.rollout import rollout
from exo_envs.task.reward import OFF_TASK_TERMS


def run_episodes(env, policy, episodes: int, seed: int, label: str, verbose: bool = True) -> dict:
    """Roll out; per step W_ss, W_ds, W, admissible, impulses; the first episode's trace."""
    trace = {"t": [], "theta": []}
    t_offset = 0.0

    def first_trace(k, env, info):
        nonlocal t_offset
        if k == 0 and getattr(env.unwrapped, "last_trace", None) is not None:
            tr = env.unwrapped.last_trace
            trace["t"] += list(t_offset + tr["t"])
            trace["theta"] += list(joint_variables(tr["x"]))
            t_offset += info["step_duration"]

    def progress(episode):
        if verbose:
            print(
                f"  {label}: episode {episode.seed - seed + 1}/{episodes}: {episode.length} steps",
                file=sys.stderr,
                flush=True,
            )

    done = rollout(env, policy, episodes, seed, first_trace, progress)
    steps = [
        _step_record(k, n, reward, info)
        for k, ep in enumerate(done)
        for n, (reward, info) in enumerate(zip(ep.rewards, ep.infos))
    ]
    return {"steps": steps, "survived": [ep.survived for ep in done], "trace": trace}


ENERGY_SPLIT = ("W_ss", "W_ds", "W_b", "W_ad")
"""The parts of W an env's info may carry: single and double support (ImpulsiveWalk-v0,
eq. 30), the human's and the device's (AssistWalk-v0, eqs. 17-18)."""


def _step_record(episode: int, index: int, reward: float, info: dict) -> dict:
    """One step of a report: its energy W (a gait step's, or ExoWalk3D's 10 ms control step's),
    admissibility and whether it was walked (a touchdown, or a control step without a fall);
    the energy's split (:data:`ENERGY_SPLIT`) and the impulses where the env reports them."""
    record = {
        "episode": episode,
        "index": index + 1,
        "W": info["W"],
        "admissible": info["admissible"],
        "reward": reward,
        "walked": info["event"] in ("touchdown", "step"),
        # the reward's graded violations and task terms in J (0 on the paper's task exactly)
        "off_task": -sum(info.get(term, 0.0) for term in OFF_TASK_TERMS),
        **{key: info.get(key, np.nan) for key in ENERGY_SPLIT},
    }
    if "impulses_minus" in info:
        record["impulses"] = np.concatenate([info["impulses_minus"][:4], info["impulses_plus"][:4]])
    return record


def summary(result: dict) -> dict:
    """Energies per walked step (a step that ends in a touchdown), and ``off_task``: the
    reward's penalty and target terms per walked step, J (a step off the task, e.g. a touchdown
    above the ground, can cost less W than the optimum); rates over all steps."""
    s = result["steps"]
    walked = [x for x in s if x["walked"]]

    def mean(key):
        return float(np.mean([x[key] for x in walked])) if walked else float("nan")

    first = [x["W"] for x in walked if x["index"] == 1]
    return {
        "W": mean("W"),
        **{key: mean(key) for key in ENERGY_SPLIT},
        "W_first": float(np.mean(first)) if first else float("nan"),
        "off_task": mean("off_task"),
        "admissible": float(np.mean([x["admissible"] for x in s])),
        "walked": len(walked),
        "steps": len(s),
        "survived": float(np.mean(result["survived"])),
    }
