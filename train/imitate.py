"""Imitate the replanning expert (DAgger, Ross et al. 2011) into the PPO network of a preset.

    python -m train.imitate --preset robust --env-kwargs step_bias_angle=0.005 step_bias_rate=0.03 \\
        --iterations 4 --episodes 30 --out runs/

Iteration 0 rolls out the expert (``baselines.expert.BallisticExpert``, which replans every
step and works in either action mode; ``--teacher adaptive_expert``: with foot placement,
``baselines.expert.FOOT_PLACEMENT``) and records (observation, its action); each later
iteration rolls out the network trained so far, labels every state it visits with the
expert's action, adds them to the data set and trains again. The network is the preset's
policy (its ``net_arch``); its mean action is fitted by least squares. The domain
randomisation of the env kwargs (reset noise, step noise, drift) spreads the states.

Writes a run folder as ``train.ppo`` does (``model.zip``, ``vecnormalize.pkl``,
``config.yaml``, ``learning_curve.csv``: after each iteration the deterministic network's W
per walked step, steps survived and admissible rate on the training env) and
``dataset.npz`` (the aggregated observations and expert actions), so that
``train.evaluate --run``, ``train.study --runs`` and ``train.ppo --init`` load it.
"""

from __future__ import annotations

import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

from baselines.cli import OneLineParser, exit_on_error, number

from .common import ENV_ID, make_vec, parse_kv
from .manifest import RunManifest, model_digest, write_manifest
from .metrics import run_episodes, summary
from .offsets import offset_kwargs
from .ppo import load_config, ppo_kwargs

EPOCHS = 2000
"""Passes over the aggregated data set per iteration (full-batch Adam): the impulse targets
need a fit well under a N m s."""
LEARNING_RATE = 1e-3
TEACHERS = ("expert", "adaptive_expert")
"""The labelling experts: the replanning expert, or the same with foot placement."""


class _Network:
    """The PPO model's policy as an SB3-style ``predict`` (its mean action, clipped)."""

    def __init__(self, model: PPO):
        self.model = model

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        action, _ = self.model.predict(np.asarray(observation)[None], deterministic=True)
        return action[0], None


def collect(env, learner, expert, episodes: int, seed: int) -> tuple[list, list, list]:
    """(observations, expert actions, steps survived per episode) of ``episodes`` episodes in
    which ``learner`` acts (the expert itself when None) and the expert labels every state."""
    observations, actions, survived = [], [], []
    for episode in range(episodes):
        obs, _ = env.reset(seed=seed + episode)
        steps = 0
        while True:
            label, _ = expert.predict(obs)
            observations.append(obs), actions.append(label)
            act = label if learner is None else learner.predict(obs)[0]
            obs, _, terminated, truncated, _ = env.step(act)
            if terminated:
                break
            steps += 1
            if truncated:
                break
        survived.append(steps)
    return observations, actions, survived


def fit(model: PPO, observations: list, actions: list, epochs: int = EPOCHS, lr: float = LEARNING_RATE) -> float:
    """Least-squares fit of the policy's mean action to the expert's; returns the final RMS error.

    Runs on one torch thread: on a batch of a few thousand labels a second thread only waits,
    and on a loaded machine (another process on the other core, ``pytest -n 2``) each of its
    barriers costs milliseconds: 2000 epochs on 4 labels took 176 s on 2 threads, 1 s on one.
    """
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        return _fit(model.policy, observations, actions, epochs, lr)
    finally:
        torch.set_num_threads(threads)


def _fit(policy, observations: list, actions: list, epochs: int, lr: float) -> float:
    obs = torch.as_tensor(np.asarray(observations), dtype=torch.float32)
    target = torch.as_tensor(np.clip(np.asarray(actions), -1.0, 1.0), dtype=torch.float32)
    params = [p for name, p in policy.named_parameters() if not name.startswith(("value_net", "mlp_extractor.value"))]
    optimiser = torch.optim.Adam(params, lr=lr)
    for _ in range(epochs):
        optimiser.zero_grad()
        mean = policy.get_distribution(obs).distribution.mean
        loss = torch.mean((mean - target) ** 2)
        loss.backward()
        optimiser.step()
    return float(loss.detach()) ** 0.5


def imitate(
    env_id: str,
    env_kwargs: dict,
    config: dict,
    iterations: int,
    episodes: int,
    seed: int,
    out: Path,
    eval_episodes: int = 3,
    say=print,
    epochs: int = EPOCHS,
    offset_engine: dict | None = None,
    offset_spread: float = 0.5,
    teacher: str = "expert",
    preset: str | None = None,
) -> Path:
    """Run DAgger and save the run folder; returns it. ``offset_engine`` (env kwargs of
    another engine): its offset is identified and added to every episode's drift, scaled by
    U(1 - ``offset_spread``, 1 + ``offset_spread``) (:func:`train.offsets.offset_kwargs`).
    ``teacher``: one of :data:`TEACHERS`."""
    from baselines.expert import FOOT_PLACEMENT, BallisticExpert

    if teacher not in TEACHERS:
        raise ValueError(f"unknown teacher {teacher!r}; valid: {', '.join(TEACHERS)}")
    kwargs = {**config.get("env_kwargs", {}), **env_kwargs}
    if config.get("residual_scale") is not None:
        raise ValueError("train.imitate fits an absolute policy: the preset must have residual_scale null")
    if offset_engine:
        kwargs.update(offset_kwargs(kwargs, offset_engine, offset_spread))
        say(f"offset of {offset_engine}: {kwargs['step_offset']} (rad, rad/s)")
    env = gym.make(env_id, **kwargs)
    expert = BallisticExpert(env, step_lengths=FOOT_PLACEMENT if teacher == "adaptive_expert" else (1.0,))
    run = (
        out
        / f"{env_id.split('/')[-1]}_{kwargs.get('device', 'passive')}_imitate_s{seed}_{time.strftime('%Y%m%d-%H%M%S')}"
    )
    run.mkdir(parents=True, exist_ok=False)
    norm = dict(config.get("normalize", {}))
    if norm.get("norm_obs", False):
        raise ValueError("train.imitate needs norm_obs false (the expert's data set is not normalised)")
    venv = VecNormalize(make_vec(env_id, kwargs, 1, seed), **norm)
    # the network alone: this PPO collects no rollout, so its one-env buffer is sized to one
    # minibatch (the preset's n_steps would make SB3 warn of a truncated minibatch)
    hyper = {**ppo_kwargs(config), "n_steps": int(config.get("batch_size", 64))}
    model = PPO(config.get("policy", "MlpPolicy"), venv, seed=seed, device="cpu", verbose=0, **hyper)
    learner = _Network(model)
    observations, actions, rows = [], [], []
    t0 = time.perf_counter()
    for it in range(iterations):
        o, a, survived = collect(env, None if it == 0 else learner, expert, episodes, seed + 10_000 * it)
        observations += o
        actions += a
        rms = fit(model, observations, actions, epochs)
        np.savez(run / "dataset.npz", observations=np.asarray(observations), actions=np.asarray(actions))
        s = summary(run_episodes(env, learner, eval_episodes, seed + 2000, "eval", verbose=False))
        rows.append((len(observations), s["W"], s["survived"], s["admissible"]))
        say(
            f"iteration {it + 1}/{iterations}: {len(observations)} labels, rollouts survived "
            f"{np.mean(survived):.1f} steps, fit RMS {rms:.3f}; network: W {s['W']:.1f} J, "
            f"survived {s['survived']:.1f}, admissible {100 * s['admissible']:.0f} % "
            f"({time.perf_counter() - t0:.0f} s)"
        )
        header = "timesteps,mean_W_per_walked_step_J,steps_survived,admissible_rate"
        np.savetxt(run / "learning_curve.csv", np.array(rows), delimiter=",", comments="", header=header)
    model.save(run / "model.zip")
    venv.save(str(run / "vecnormalize.pkl"))
    used = {
        "env_id": env_id,
        "env_kwargs": kwargs,
        "seed": seed,
        "timesteps": len(observations),
        "hyperparams": config,
        "imitation": {
            "algorithm": "DAgger",
            "teacher": teacher,
            "iterations": iterations,
            "episodes": episodes,
            "epochs": epochs,
            "offset_engine": offset_engine,
        },
        "wall_clock_s": round(time.perf_counter() - t0, 1),
    }
    (run / "config.yaml").write_text(yaml.safe_dump(used, sort_keys=False))
    kind = "dagger" if iterations > 1 else "imitation"
    write_manifest(run, RunManifest(kind, env_id, kwargs, preset, seed, len(observations), model_digest(run)))
    venv.close()
    env.close()
    return run


@exit_on_error("python -m train.imitate")
def main(argv=None) -> int:
    ap = OneLineParser(prog="python -m train.imitate", description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", default=ENV_ID)
    ap.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V")
    ap.add_argument("--config", type=Path, default=Path(__file__).parent / "configs" / "ppo.yaml")
    ap.add_argument("--preset", default="robust", help="entry of --config whose network and env kwargs are used")
    ap.add_argument("--iterations", type=number(">= 1", whole=True), default=4)
    ap.add_argument("--episodes", type=number(">= 1", whole=True), default=30, help="rollouts per iteration")
    ap.add_argument("--epochs", type=number(">= 1", whole=True), default=EPOCHS, help="fit passes per iteration")
    ap.add_argument(
        "--offset-engine", nargs="*", default=[], metavar="K=V", help="env kwargs of an engine whose offset is added"
    )
    ap.add_argument("--offset-spread", type=number(">= 0"), default=0.5)
    ap.add_argument("--teacher", choices=TEACHERS, default="expert", help="adaptive_expert: with foot placement")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("runs"))
    args = ap.parse_args(argv)
    config = load_config(args.config, args.preset, {})
    env_id = config.pop("env_id", args.env)
    if env_id != ENV_ID:
        raise ValueError(f"train.imitate's teacher is ImpulsiveWalk-v0's expert; the preset is for {env_id}")
    run = imitate(
        env_id,
        parse_kv(args.env_kwargs),
        config,
        args.iterations,
        args.episodes,
        args.seed,
        args.out,
        epochs=args.epochs,
        offset_engine=parse_kv(args.offset_engine) or None,
        offset_spread=args.offset_spread,
        teacher=args.teacher,
        preset=args.preset,
    )
    print(run)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
