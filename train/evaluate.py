"""Evaluate a policy on an exo-gym env and compare it with the env's expert.

    python -m train.evaluate (--run runs/<id> | --policy expert|linear_expert|zero|random) --episodes 20 \\
        --out DIR [--record] [--env-kwargs device=passive] [--expert-episodes 3] [--compare expert linear_expert]

Writes ``DIR/report.md`` and ``DIR/report.html`` (a table: mean W per walked step split W_ss /
W_ds or W^b / W^ad, gap to the expert in J and %, admissible-step rate, steps survived) and the plots
``learning_curve.png`` (runs only), ``energy_per_step.png``, ``joint_angles.png``,
``impulses.png``; with ``--record`` one MCAP log per policy (open them in Foxglove).
"""

from __future__ import annotations

from pathlib import Path

from baselines.cli import OneLineParser, exit_on_error, number

from .common import ENV_ID, parse_kv
from .media import frames_of_walk, write_video
from .metrics import run_episodes
from .policies import POLICIES, RunPolicy, add_policy_arguments, make_policy
from .report import write_report

_INTERFACE_KWARGS = ("action_mode", "velocity_scale", "obs_mode", "relative_obs_scale")
"""Env kwargs that change what a policy sees and does, not the physics."""


def evaluate(
    out: Path,
    run: Path | None,
    policy_name: str | None,
    episodes: int,
    env_kwargs: dict,
    record: bool,
    expert_episodes: int,
    seed: int = 0,
    compare: tuple[str, ...] = ("expert",),
    video_steps: int = 0,
    env_id: str = ENV_ID,
) -> Path:
    """Roll out the policy (and the ``compare`` policies, ``expert_episodes`` episodes each)
    and write the report; its gap columns are to the expert when it is among them. With
    ``video_steps``, each policy's first episode (at most that many steps) is also a GIF
    (``video_<policy>.gif``, real time at the env's ``render_fps``) that the report shows."""
    import gymnasium as gym

    from exo_envs.wrappers import McapRecorder

    policy_run = RunPolicy(run) if run is not None else None
    kwargs = {**(policy_run.task_kwargs if policy_run else {}), **env_kwargs}
    env_id = policy_run.config["env_id"] if policy_run else env_id
    out.mkdir(parents=True, exist_ok=True)
    plan = [("ppo" if run is not None else policy_name, episodes)]
    if expert_episodes > 0:
        plan += [(name, expert_episodes) for name in compare if name != plan[0][0]]
    results = {}
    for name, n in plan:
        # the compared policies act on impulses and read absolute observations: the same
        # physics, their own interface
        own = kwargs if name == "ppo" else {k: v for k, v in kwargs.items() if k not in _INTERFACE_KWARGS}
        env = gym.make(env_id, **own)
        if name == "ppo":
            env = policy_run.wrap(env)
        policy = policy_run if name == "ppo" else make_policy(name, env)  # before the recorder: may step env
        bare = env  # the video's episode is not recorded
        if record and env_id == ENV_ID:  # the MCAP channels are ImpulsiveWalk's
            env = McapRecorder(env, out / f"{name}.mcap")
        results[name] = run_episodes(env, policy, n, seed, name)
        if video_steps and hasattr(env.unwrapped, "step_frames"):
            fps = env.unwrapped.metadata["render_fps"]
            write_video(frames_of_walk(bare, policy, video_steps, seed, fps), out / f"video_{name}.gif", fps)
        env.close()
    return write_report(out, _task(env), results, run, env_id.split("/")[-1])


def _task(env) -> str:
    """The report title's task: the device (ImpulsiveWalk-v0) or the assisted joints and
    criterion (AssistWalk-v0) of the env's config."""
    c = env.unwrapped.config
    if c.ENV_NAME == "AssistWalk-v0":
        return f"assisted joints `{c.assisted_joints}`, criterion `{c.criterion}`, {c.branch} branch"
    return f"device `{c.device}`" if hasattr(c, "device") else "the nominal task"


@exit_on_error("python -m train.evaluate")
def main(argv=None) -> int:
    ap = OneLineParser(prog="python -m train.evaluate", description=__doc__.split("\n\n")[0])
    add_policy_arguments(ap)
    ap.add_argument("--episodes", type=number(">= 1", whole=True), default=20)
    ap.add_argument(
        "--expert-episodes", type=number(">= 0", whole=True), default=3, help="episodes of each compared policy"
    )
    ap.add_argument(
        "--compare",
        nargs="*",
        default=["expert"],
        choices=POLICIES,
        help="policies to compare with (default: the expert)",
    )
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--record", action="store_true", help="write MCAP logs into --out")
    ap.add_argument(
        "--video",
        type=number(">= 0", whole=True),
        default=0,
        metavar="STEPS",
        help="also a GIF of each policy's first episode, at most STEPS gait steps (0: none)",
    )
    args = ap.parse_args(argv)
    report = evaluate(
        args.out,
        args.run,
        args.policy,
        args.episodes,
        parse_kv(args.env_kwargs),
        args.record,
        args.expert_episodes,
        args.seed,
        tuple(args.compare),
        args.video,
        args.env,
    )
    print(report.read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
