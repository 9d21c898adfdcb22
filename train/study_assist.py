"""PPO on AssistWalk-v0 (seed 001) against the replanning expert and the solver's optimum, for
each assistance and criterion its runs were trained on: W^b and W^ad per walked step, steps
survived, admissible.

    python -m train.study_assist --runs runs/assist/* [--episodes 3] [--out DIR]

The runs are grouped by their env kwargs ``assisted_joints`` and ``criterion`` ((17):
``human``, (19): ``total``); each group's rows: the solver's optimum
(:func:`baselines.assist.solver.solve_assist`), the expert (the env's, replanning every step),
and PPO as mean +- sd over the group's runs, each run's deterministic policy over
``--episodes`` episodes (seeds 0, 1, ...). Markdown, printed and written to ``--out``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym

from exo_envs import ASSIST_WALK
from exo_envs.cli import OneLineParser

from .aggregate import mean_sd
from .common import EPISODE_STEPS, publish
from .metrics import run_episodes, summary
from .policies import RunPolicy, make_policy

COLUMNS = (("W_b", "W^b (J)", 1, 2), ("W_ad", "W^ad (J)", 1, 2), ("W", "W (J)", 1, 2))
COLUMNS += (("survived", f"steps survived (of {EPISODE_STEPS})", 1, 1), ("admissible", "admissible (%)", 100, 0))
"""(summary key, header, scale, decimals) of the table's numeric columns."""


def main(argv=None) -> int:
    ap = OneLineParser(prog="python -m train.study_assist", description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=Path, nargs="+", required=True)
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    from baselines.assist.solver import solve_assist

    groups: dict[tuple[str, str], list[RunPolicy]] = {}
    try:
        for run in args.runs:
            policy = RunPolicy(run)
            policy.name = run.name
            if policy.config["env_id"] != ASSIST_WALK:
                raise ValueError(f"{run} is a run of {policy.config['env_id']}, not {ASSIST_WALK}")
            kw = policy.config["env_kwargs"]
            groups.setdefault((kw.get("assisted_joints", "knees"), kw.get("criterion", "human")), []).append(policy)
    except (ValueError, OSError) as exc:
        print(f"python -m train.study_assist: error: {exc}", file=sys.stderr)
        return 2
    lines = ["# PPO on AssistWalk-v0 against the replanning expert and the optimum (L = 0.45 m, T = 0.5 s)", ""]
    header = "| policy | runs | " + " | ".join(h for _, h, _, _ in COLUMNS) + " |"
    for (assist, criterion), policies in groups.items():
        optimum = solve_assist(assist, criterion)
        env_kwargs = policies[0].config["env_kwargs"]
        env = gym.make(ASSIST_WALK, **env_kwargs)
        expert = summary(run_episodes(env, make_policy("expert", env), args.episodes, 0, "expert", verbose=False))
        ppo = []
        for policy in policies:
            wrapped = policy.wrap(gym.make(ASSIST_WALK, **policy.config["env_kwargs"]))
            ppo.append(summary(run_episodes(wrapped, policy, args.episodes, 0, "ppo", verbose=False)))
        best = {"W_b": optimum.W_b, "W_ad": optimum.W_ad, "W": optimum.W_b + optimum.W_ad, "survived": EPISODE_STEPS}
        eq = "(17)" if criterion == "human" else "(19)"
        lines += [
            f"### `{assist}` assisted, criterion {eq} (`{criterion}`)",
            "",
            header,
            "| --- | ---: | " + " | ".join("---:" for _ in COLUMNS) + " |",
            "| solver's optimum | - | "
            + " | ".join(mean_sd([best], k, s, d) if k in best else "100" for k, _, s, d in COLUMNS)
            + " |",
        ]
        for name, rows in (("expert (replanning)", [expert]), ("PPO residual", ppo)):
            cells = " | ".join(mean_sd(rows, k, s, d) for k, _, s, d in COLUMNS)
            lines.append(f"| {name} | {len(rows)} | {cells} |")
        lines.append("")
    lines.append(f"Runs: {', '.join(p.name for ps in groups.values() for p in ps)}.")
    publish("\n".join(lines) + "\n", args.out, "study_assist.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
