"""Evaluate a policy on ImpulsiveWalk-v0 and compare it with the analytic expert.

    python -m train.evaluate (--run runs/<id> | --policy expert|linear_expert|zero|random) --episodes 20 \\
        --out DIR [--record] [--env-kwargs device=passive] [--expert-episodes 3] [--compare expert linear_expert]

Writes ``DIR/report.md`` and ``DIR/report.html`` (a table: mean W per walked step split W_ss /
W_ds, gap to the expert in J and %, admissible-step rate, steps survived) and the plots
``learning_curve.png`` (runs only), ``energy_per_step.png``, ``joint_angles.png``,
``impulses.png``; with ``--record`` one MCAP log per policy (open them in Foxglove).
"""

from __future__ import annotations

import argparse
import html
import sys
from pathlib import Path

from matplotlib.figure import Figure
import numpy as np
import yaml

from exo_envs import EXO_WALK_3D
from exo_envs.model.coordinates import JOINT_NAMES, joint_variables
from exo_envs.rollout import rollout

from .common import ENV_ID, make_vec, parse_kv
from .residual import ResidualAction


class RunPolicy:
    """A saved PPO run: the model, its VecNormalize observation statistics, and
    :meth:`wrap`, which gives an env the run's action wrapper (residual runs)."""

    def __init__(self, run: Path):
        from stable_baselines3 import PPO
        from stable_baselines3.common.vec_env import VecNormalize

        self.config = yaml.safe_load((run / "config.yaml").read_text())
        self.model = PPO.load(run / "model.zip", device="cpu")
        self.norm = VecNormalize.load(str(run / "vecnormalize.pkl"), make_vec(self.config["env_id"], self.config["env_kwargs"]))
        self.norm.training = False

    def wrap(self, env):
        hyper = self.config["hyperparams"]
        if hyper.get("residual_scale") is None:
            return env
        return ResidualAction(env, hyper["residual_scale"], hyper.get("residual_base", "nominal"))

    def predict(self, obs, deterministic=True):
        return self.model.predict(self.norm.normalize_obs(obs), deterministic=deterministic)


POLICIES = ("expert", "linear_expert", "zero", "random")


class ConstantPolicy:
    def __init__(self, env, kind: str, seed: int = 0):
        self.env, self.kind, self.rng = env, kind, np.random.default_rng(seed)

    def predict(self, obs, deterministic=True):
        shape = self.env.action_space.shape
        if self.kind == "zero":
            return np.zeros(shape, np.float32), None
        return self.rng.uniform(-1, 1, shape).astype(np.float32), None


def make_policy(name: str, env):
    """A compared policy for ``env``: ``expert`` is the env's own (:data:`EXPERTS`)."""
    if name == "expert":
        return EXPERTS[env.spec.id](env) if env.spec is not None and env.spec.id in EXPERTS else _ballistic_expert(env)
    if name == "linear_expert":
        from baselines.linear_expert import LinearizedExpert

        return LinearizedExpert(env)
    if name in ("zero", "random"):
        return ConstantPolicy(env, name)
    raise ValueError(f"unknown policy {name!r}; valid: {', '.join(POLICIES)} (or --run)")


def _ballistic_expert(env):
    from baselines.expert import BallisticExpert

    return BallisticExpert(env)


def _zmp_tracker(env):
    from baselines.zmp.expert import ZMPTracker

    return ZMPTracker(env)


EXPERTS = {ENV_ID: _ballistic_expert, EXO_WALK_3D: _zmp_tracker}
"""Each env's expert: the ballistic solver's (ImpulsiveWalk-v0) or the ZMP + IK tracker (ExoWalk3D-v0)."""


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
            print(f"  {label}: episode {episode.seed - seed + 1}/{episodes}: {episode.length} steps", file=sys.stderr,
                  flush=True)

    done = rollout(env, policy, episodes, seed, first_trace, progress)
    steps = [_step_record(k, n, reward, info)
             for k, ep in enumerate(done) for n, (reward, info) in enumerate(zip(ep.rewards, ep.infos))]
    return {"steps": steps, "survived": [ep.survived for ep in done], "trace": trace}


def _step_record(episode: int, index: int, reward: float, info: dict) -> dict:
    """One step of a report: its energy W (a gait step's, or ExoWalk3D's 10 ms control step's),
    admissibility and whether it was walked (a touchdown, or a control step without a fall);
    the ballistic envs' W_ss, W_ds and impulses where they exist."""
    record = {"episode": episode, "index": index + 1, "W": info["W"], "admissible": info["admissible"],
              "reward": reward, "walked": info["event"] in ("touchdown", "step"),
              "W_ss": info.get("W_ss", np.nan), "W_ds": info.get("W_ds", np.nan)}
    if "impulses_minus" in info:
        record["impulses"] = np.concatenate([info["impulses_minus"][:4], info["impulses_plus"][:4]])
    return record


def summary(result: dict) -> dict:
    """Energies per walked step (a step that ends in a touchdown); rates over all steps."""
    s = result["steps"]
    walked = [x for x in s if x["walked"]]

    def mean(key):
        return float(np.mean([x[key] for x in walked])) if walked else float("nan")

    first = [x["W"] for x in walked if x["index"] == 1]
    return {
        "W": mean("W"), "W_ss": mean("W_ss"), "W_ds": mean("W_ds"),
        "W_first": float(np.mean(first)) if first else float("nan"),
        "admissible": float(np.mean([x["admissible"] for x in s])), "walked": len(walked), "steps": len(s),
        "survived": float(np.mean(result["survived"])),
    }


def write_report(out: Path, device: str, results: dict[str, dict], run: Path | None,
                 env_name: str = "ImpulsiveWalk-v0") -> Path:
    out.mkdir(parents=True, exist_ok=True)
    rows = {k: summary(v) for k, v in results.items()}
    expert = rows.get("expert")
    lines = [f"# {env_name} evaluation, device `{device}`", "",
             "| policy | mean W per walked step (J) | W_ss (J) | W_ds (J) | gap to expert (J) | gap (%) | W of step 1 (J) | walked / all steps | admissible steps | steps survived per episode |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name, r in rows.items():
        gap = (r["W"] - expert["W"], 100 * (r["W"] / expert["W"] - 1)) if expert else (np.nan, np.nan)
        lines.append(f"| {name} | {r['W']:.1f} | {r['W_ss']:.1f} | {r['W_ds']:.1f} | {gap[0]:.1f} | {gap[1]:.1f} | "
                     f"{r['W_first']:.1f} | "
                     f"{r['walked']} / {r['steps']} | {100 * r['admissible']:.0f} % | {r['survived']:.1f} |")
    plots = _plots(out, results, run)
    lines += ["", "W per walked step: mean over the steps that end in a touchdown (a fall's partial step is",
              "not a step of walking); the admissible rate counts every step. A policy that falls early is",
              "averaged over its first steps only, and the first step starts from the exact nominal state",
              "(the cheapest): compare it with the expert on 'W of step 1'.", ""]
    lines += [f"![{p.stem}]({p.name})" for p in plots]
    lines += [f"![walk of {name}](video_{name}.gif)" for name in results if (out / f"video_{name}.gif").exists()]
    md = "\n".join(lines) + "\n"
    (out / "report.md").write_text(md)
    body = "".join(f"<p>{html.escape(line)}</p>" if not line.startswith("![") else
                   f'<img src="{line[line.index("(") + 1:-1]}" width="640">' for line in lines if line)
    (out / "report.html").write_text(f"<html><body><pre>{html.escape(md)}</pre>{body}</body></html>")
    return out / "report.md"


def _plots(out: Path, results: dict, run: Path | None) -> list[Path]:
    paths = []
    expert_W = summary(results["expert"])["W"] if "expert" in results else None
    if run is not None and (run / "learning_curve.csv").exists():
        data = np.atleast_2d(np.loadtxt(run / "learning_curve.csv", delimiter=",", skiprows=1))
        fig = Figure(figsize=(13, 3.5))
        ax = fig.subplots(1, 3)
        ax[0].plot(data[:, 0], data[:, 1], marker="o", label="PPO (deterministic)")
        if expert_W is not None:
            ax[0].axhline(expert_W, color="k", ls="--", label="expert")
        ax[0].set(xlabel="environment steps", ylabel="mean W per walked step (J)")
        ax[0].legend()
        ax[1].plot(data[:, 0], data[:, 2], marker="o")
        ax[1].set(xlabel="environment steps", ylabel="steps survived per episode",
                  ylim=(0, 1.05 * max(1.0, float(data[:, 2].max()))))  # from 0: a flat 20 reads as 20
        ax[2].plot(data[:, 0], 100 * data[:, 3], marker="o")
        ax[2].set(xlabel="environment steps", ylabel="admissible steps (%)", ylim=(-5, 105))
        paths.append(_save(fig, out / "learning_curve.png"))
    fig = Figure(figsize=(6, 3.5))
    ax = fig.subplots()
    for name, r in results.items():
        ep0 = [x["W"] for x in r["steps"] if x["episode"] == 0]
        ax.plot(range(1, len(ep0) + 1), ep0, marker="o", label=name)
    ax.set(xlabel="gait step (episode 1)", ylabel="W per step (J)")
    ax.legend()
    paths.append(_save(fig, out / "energy_per_step.png"))
    if not all(r["trace"]["t"] for r in results.values()):
        return paths
    fig = Figure(figsize=(8, 2.8 * len(results)))
    axes = fig.subplots(len(results), 1, squeeze=False)
    for ax, (name, r) in zip(axes[:, 0], results.items()):
        th = np.rad2deg(np.array(r["trace"]["theta"]))
        for j in range(5):
            ax.plot(r["trace"]["t"], th[:, j], label=JOINT_NAMES[j])
        ax.set(title=name, xlabel="t (s)", ylabel="joint angle (deg)")
    axes[0, 0].legend(fontsize=7, ncol=3)
    paths.append(_save(fig, out / "joint_angles.png"))
    if not all("impulses" in x for r in results.values() for x in r["steps"]):
        return paths
    fig = Figure(figsize=(8, 3.5))
    ax = fig.subplots()
    labels = ["I1-", "I2-", "I3-", "I4-", "I1+", "I2+", "I3+", "I4+"]
    width = 0.8 / max(1, len(results))
    for k, (name, r) in enumerate(results.items()):
        ep0 = np.array([x["impulses"] for x in r["steps"] if x["episode"] == 0])
        ax.bar(np.arange(8) + k * width, ep0.mean(0), width, label=name)
    ax.set_xticks(np.arange(8) + 0.4 - width / 2, labels)
    ax.set(ylabel="mean impulse, episode 1 (N m s)", title="impulses by joint (with the exoskeleton I1- and I4+ are the brakes)")
    ax.legend()
    paths.append(_save(fig, out / "impulses.png"))
    return paths


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


_INTERFACE_KWARGS = ("action_mode", "velocity_scale", "obs_mode", "relative_obs_scale")
"""Env kwargs that change what a policy sees and does, not the physics."""


def evaluate(out: Path, run: Path | None, policy_name: str | None, episodes: int, env_kwargs: dict,
             record: bool, expert_episodes: int, seed: int = 0, compare: tuple[str, ...] = ("expert",),
             video_steps: int = 0, env_id: str = ENV_ID) -> Path:
    """Roll out the policy (and the ``compare`` policies, ``expert_episodes`` episodes each)
    and write the report; its gap columns are to the expert when it is among them. With
    ``video_steps``, each policy's first episode (at most that many steps) is also a GIF
    (``video_<policy>.gif``, real time at the env's ``render_fps``) that the report shows."""
    import gymnasium as gym

    from exo_envs.wrappers import McapRecorder

    policy_run = RunPolicy(run) if run is not None else None
    kwargs = {**(policy_run.config["env_kwargs"] if policy_run else {}), **env_kwargs}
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
            from .video import frames_of_walk, write_video

            fps = env.unwrapped.metadata["render_fps"]
            write_video(frames_of_walk(bare, policy, video_steps, seed, fps), out / f"video_{name}.gif", fps)
        env.close()
    return write_report(out, kwargs.get("device", "passive"), results, run, env_id.split("/")[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m train.evaluate", description=__doc__.split("\n\n")[0])
    who = ap.add_mutually_exclusive_group(required=True)
    who.add_argument("--run", type=Path)
    who.add_argument("--policy", choices=POLICIES)
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--expert-episodes", type=int, default=3, help="episodes of each compared policy")
    ap.add_argument("--compare", nargs="*", default=["expert"], choices=POLICIES,
                    help="policies to compare with (default: the expert)")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--record", action="store_true", help="write MCAP logs into --out")
    ap.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--env", default=ENV_ID, help="env id of --policy (a --run knows its own)")
    ap.add_argument("--video", type=int, default=0, metavar="STEPS",
                    help="also a GIF of each policy's first episode, at most STEPS gait steps (0: none)")
    args = ap.parse_args(argv)
    try:
        report = evaluate(args.out, args.run, args.policy, args.episodes, parse_kv(args.env_kwargs),
                          args.record, args.expert_episodes, args.seed, tuple(args.compare), args.video,
                          args.env)
    except (ValueError, OSError) as exc:
        print(f"python -m train.evaluate: error: {exc}", file=sys.stderr)
        return 2
    print(report.read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
