"""PPO on AssistWalk-v0 (Aoustin 2015) against the replanning expert and the solver's optimum, for
each assistance and criterion its runs were trained on: W^b and W^ad per walked step, steps
survived, admissible.

    python -m train.study_assist --runs runs/assist/* --out DIR [--episodes 3] [--backend ray]

The runs are grouped by their env kwargs ``assisted_joints`` and ``criterion`` ((17):
``human``, (19): ``total``); each group's rows: the solver's optimum
(:func:`baselines.assist.solver.solve_assist`), the expert (the env's, replanning every step),
and PPO as mean +- sd over the group's runs, each run's deterministic policy over
``--episodes`` episodes (seeds 0, 1, ...). Markdown, printed and written to ``--out``; each
rollout is a unit of :func:`baselines.studies.units.run_units` stored there, so a rerun resumes.
"""

from __future__ import annotations

import sys
from pathlib import Path

from baselines.cli import OneLineParser
from baselines.studies.aggregate import mean_sd
from baselines.studies.tables import publish
from baselines.studies.units import add_unit_arguments, unit_key
from exo_envs import ASSIST_WALK

from .common import EPISODE_STEPS
from .manifest import read_manifest
from .study_units import run_rollouts, run_units_of

COLUMNS = (("W_b", "W^b (J)", 1, 2), ("W_ad", "W^ad (J)", 1, 2), ("W", "W (J)", 1, 2))
COLUMNS += (("survived", f"steps survived (of {EPISODE_STEPS})", 1, 1), ("admissible", "admissible (%)", 100, 0))
"""(summary key, header, scale, decimals) of the table's numeric columns."""


def main(argv=None) -> int:
    ap = OneLineParser(prog="python -m train.study_assist", description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=Path, nargs="+", required=True)
    ap.add_argument("--episodes", type=int, default=3)
    add_unit_arguments(ap, "the rollouts")
    ap.add_argument("--out", type=Path, required=True, help="the table and each rollout (resumable)")
    args = ap.parse_args(argv)
    from baselines.assist.solver import solve_assist

    groups: dict[tuple[str, str], list[Path]] = {}
    try:
        for run in args.runs:
            manifest = read_manifest(run)
            if manifest.env_id != ASSIST_WALK:
                raise ValueError(f"{run} is a run of {manifest.env_id}, not {ASSIST_WALK}")
            kw = manifest.env_kwargs
            groups.setdefault((kw.get("assisted_joints", "knees"), kw.get("criterion", "human")), []).append(run)
    except (ValueError, OSError) as exc:
        print(f"python -m train.study_assist: error: {exc}", file=sys.stderr)
        return 2
    nominal = {"exact": {}}
    units = {}  # group -> (expert unit, the runs' units)
    for group, runs in groups.items():
        kwargs = read_manifest(runs[0]).env_kwargs
        expert = {"policy": "expert", "env": ASSIST_WALK, "condition": "exact", "kwargs": kwargs}
        units[group] = ({**expert, "episodes": args.episodes, "seed": 0}, run_units_of(runs, args.episodes, nominal))
    flat = [u for expert, runs in units.values() for u in (expert, *runs)]
    found = dict(zip(map(unit_key, flat), run_rollouts(flat, args.out, args.backend, args.address)))
    lines = ["# PPO on AssistWalk-v0 against the replanning expert and the optimum (L = 0.45 m, T = 0.5 s)", ""]
    header = "| policy | runs | " + " | ".join(h for _, h, _, _ in COLUMNS) + " |"
    for (assist, criterion), (expert_unit, run_units) in units.items():
        optimum = solve_assist(assist, criterion)
        expert, ppo = found[unit_key(expert_unit)], [found[unit_key(u)] for u in run_units]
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
    lines.append(f"Runs: {', '.join(r.name for rs in groups.values() for r in rs)}.")
    publish("\n".join(lines) + "\n", args.out, "study_assist.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
