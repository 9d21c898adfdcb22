"""Train PPO (stable-baselines3) on an exo-gym environment.

    python -m train.ppo --env exo_envs/ImpulsiveWalk-v0 --env-kwargs device=passive \\
        --config train/configs/ppo.yaml --timesteps 20000 --seed 0 --out runs/

Writes ``runs/<env>_<device>_s<seed>_<time>/`` with ``model.zip``, ``vecnormalize.pkl``
(VecNormalize statistics), ``learning_curve.csv`` (the deterministic policy's mean W per
walked step, steps survived and admissible-step rate against environment steps),
``config.yaml`` (the hyper-parameters and kwargs actually used, with the seed),
``evaluations.npz`` (EvalCallback), ``checkpoints/`` and ``tb/`` (TensorBoard). ``--init RUN``
starts from a run's policy and statistics (fine-tuning).
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import numba
import torch
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import CheckpointCallback, EvalCallback
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

from baselines.cli import OneLineParser, exit_on_error, number

from .callbacks import CriticWarmup, GreedyCurve
from .common import ENV_ID, MONITOR_KEYWORDS, build_env, make_vec, parse_kv
from .manifest import RunManifest, model_digest, write_manifest
from .offsets import offset_kwargs
from .vec_env import make_vector

# Threads (benchmarks/bench_ppo.py): the env's kernels on numba's OpenMP layer share libgomp's
# pool with torch, so the env step and the PPO update each use every core, one after the other,
# without oversubscription; numba's workqueue layer beside torch's OpenMP was 20-30 % slower.
numba.config.THREADING_LAYER_PRIORITY = ["omp", "tbb", "workqueue"]


def use_every_core() -> None:
    """torch's intra-op threads = numba's (the cores): the pool they share (see above)."""
    torch.set_num_threads(numba.config.NUMBA_NUM_THREADS)


DEFAULT_CONFIG = Path(__file__).parent / "configs" / "ppo.yaml"
"""The hyper-parameter table that ``--config`` defaults to."""


def load_config(path: Path, key: str, overrides: dict) -> dict:
    """The hyper-parameters of entry ``key`` (an env id, or a preset naming its ``env_id``)."""
    with open(path) as f:
        table = yaml.safe_load(f)
    if key not in table:
        raise ValueError(f"{path} has no entry for {key!r}; it has: {', '.join(table)}")
    config = dict(table[key])
    unknown = [k for k in overrides if k not in config and k not in _PPO_KEYS]
    if unknown:
        raise ValueError(f"unknown hyper-parameter(s) {unknown}; valid: {', '.join(sorted(set(config) | _PPO_KEYS))}")
    config.update(overrides)
    return config


VEC_ENVS = ("dummy", "subproc", "native")
_TRAINING_LAYER_KEYS = {
    "policy",
    "n_envs",
    "normalize",
    "env_kwargs",
    "vec_env",
    "residual_scale",
    "residual_base",
    "env_id",
    "shaping",
    "critic_warmup",
    "init_log_std",
}  # ours, not PPO's constructor's
_PPO_KEYS = {
    "n_steps",
    "batch_size",
    "n_epochs",
    "gamma",
    "gae_lambda",
    "learning_rate",
    "clip_range",
    "ent_coef",
    "vf_coef",
    "max_grad_norm",
    "target_kl",
    "policy_kwargs",
} | _TRAINING_LAYER_KEYS


def ppo_kwargs(config: dict) -> dict:
    """The entries of a config that go to SB3's ``PPO(...)`` (not the training layer's)."""
    return {k: v for k, v in config.items() if k not in _TRAINING_LAYER_KEYS}


def _training_envs(env_id: str, kwargs: dict, config: dict, seed: int, run: Path):
    """(the training VecNormalize, the evaluation one): the eval env first, in this process, so
    that a bad kwarg fails with a clear message before the run folder exists."""
    n_envs, norm = int(config.get("n_envs", 1)), dict(config.get("normalize", {}))
    vec_kind = config.get("vec_env", "dummy")
    if vec_kind not in VEC_ENVS:
        raise ValueError(f"unknown vec_env {vec_kind!r}; valid: {', '.join(VEC_ENVS)}")
    residual, base = config.get("residual_scale"), config.get("residual_base", "nominal")
    shaping = {"gamma": config.get("gamma", 0.99), **config["shaping"]} if config.get("shaping") else None
    if vec_kind == "native" and (shaping or (residual is not None and base == "linear_expert")):
        raise ValueError(
            "vec_env 'native' batches the env itself: shaping and the linear_expert residual base (gym wrappers) "
            "need vec_env 'dummy' or 'subproc'"
        )
    eval_inner = make_vec(env_id, kwargs, 1, seed + 1000, residual_scale=residual, residual_base=base)
    if vec_kind == "native":  # the same wrapper depth as the training env, for the statistics' sync
        with warnings.catch_warnings():  # its episodes are counted by the Monitor below it, as SB3 warns
            warnings.filterwarnings("ignore", "The environment is already wrapped with a `Monitor`", UserWarning)
            eval_inner = VecMonitor(eval_inner)
    eval_env = VecNormalize(
        eval_inner, training=False, norm_reward=False, **{k: v for k, v in norm.items() if k not in ("norm_reward",)}
    )
    run.mkdir(parents=True, exist_ok=False)
    if vec_kind == "native":  # one process, the single supports of all envs in one compiled batch
        inner = VecMonitor(make_vector(env_id, n_envs, kwargs, residual, base), info_keywords=MONITOR_KEYWORDS)
        inner.seed(seed)
        return VecNormalize(inner, **norm), eval_env
    inner = make_vec(env_id, kwargs, n_envs, seed, vec_kind == "subproc", residual, shaping, base)
    return VecNormalize(inner, **norm), eval_env


def train(
    env_id: str,
    env_kwargs: dict,
    config: dict,
    timesteps: int,
    seed: int,
    out: Path,
    eval_freq: int = 1000,
    eval_episodes: int = 3,
    progress_bar: bool = True,
    init: Path | None = None,
    preset: str | None = None,
) -> Path:
    """Train and save a run; returns the run folder. ``init``: a run folder whose model and
    VecNormalize statistics the training starts from (fine-tuning, as RL Zoo's
    ``--trained-agent``); its network must match ``config``'s. ``config["init_log_std"]``
    then sets the policy's log std (its exploration) instead of the run's."""
    kwargs = {**config.get("env_kwargs", {}), **env_kwargs}
    device = kwargs.get("device", "passive" if env_id == ENV_ID else "default")
    run = out / f"{env_id.split('/')[-1]}_{device}_s{seed}_{time.strftime('%Y%m%d-%H%M%S')}"
    n_envs = int(config.get("n_envs", 1))
    use_every_core()
    venv, eval_env = _training_envs(env_id, kwargs, config, seed, run)
    policy = config.get("policy", "MlpPolicy")
    model = PPO(policy, venv, seed=seed, verbose=0, tensorboard_log=str(run / "tb"), device="cpu", **ppo_kwargs(config))
    if init is not None:
        start_from(model, venv, Path(init))
        if config.get("init_log_std") is not None:  # the fine-tuning's own exploration
            model.policy.log_std.data.fill_(float(config["init_log_std"]))
    residual, base = config.get("residual_scale"), config.get("residual_base", "nominal")
    callbacks = [
        GreedyCurve(
            lambda: build_env(env_id, kwargs, residual, None, base),
            venv.normalize_obs,
            run / "learning_curve.csv",
            eval_freq,
            eval_episodes,
            seed + 2000,
        ),
        EvalCallback(
            eval_env,
            n_eval_episodes=eval_episodes,
            eval_freq=max(1, eval_freq // n_envs),
            log_path=str(run),
            best_model_save_path=str(run / "best"),
            deterministic=True,
            verbose=0,
        ),
        CheckpointCallback(
            save_freq=max(1, 5 * eval_freq // n_envs), save_path=str(run / "checkpoints"), save_vecnormalize=True
        ),
    ] + ([CriticWarmup(config["critic_warmup"])] if config.get("critic_warmup") else [])
    used = {"env_id": env_id, "env_kwargs": kwargs, "seed": seed, "timesteps": timesteps, "hyperparams": config}
    if init is not None:
        used["init"] = str(init)
    (run / "config.yaml").write_text(yaml.safe_dump(used, sort_keys=False))
    t0 = time.perf_counter()
    model.learn(total_timesteps=timesteps, callback=callbacks, progress_bar=progress_bar)
    model.save(run / "model.zip")
    venv.save(str(run / "vecnormalize.pkl"))
    used["wall_clock_s"] = round(time.perf_counter() - t0, 1)
    (run / "config.yaml").write_text(yaml.safe_dump(used, sort_keys=False))
    kind, parent = ("ppo", None) if init is None else ("finetune", str(init))
    write_manifest(run, RunManifest(kind, env_id, kwargs, preset, seed, timesteps, model_digest(run), parent))
    venv.close()
    eval_env.close()
    return run


def start_from(model: PPO, venv: VecNormalize, init: Path) -> None:
    """Load ``init``'s policy weights into ``model`` and its normalisation statistics into
    ``venv`` (the optimiser starts afresh)."""
    if not (init / "model.zip").is_file() or not (init / "vecnormalize.pkl").is_file():
        raise FileNotFoundError(f"--init {init}: not a run folder (needs model.zip and vecnormalize.pkl)")
    trained = PPO.load(init / "model.zip", device="cpu")
    mine, theirs = model.policy.state_dict(), trained.policy.state_dict()
    if {k: v.shape for k, v in mine.items()} != {k: v.shape for k, v in theirs.items()}:
        raise ValueError(f"--init {init}: its network does not match this config's (policy_kwargs)")
    model.policy.load_state_dict(theirs)
    stats = VecNormalize.load(str(init / "vecnormalize.pkl"), venv.venv)
    for name in ("obs_rms", "ret_rms"):  # obs_rms exists only with norm_obs
        if name in vars(stats):
            setattr(venv, name, vars(stats)[name])


@exit_on_error("python -m train.ppo")
def main(argv=None) -> int:
    ap = OneLineParser(prog="python -m train.ppo", description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", default=ENV_ID)
    ap.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V")
    ap.add_argument("--config", type=Path, default=DEFAULT_CONFIG)
    ap.add_argument("--preset", default=None, help="entry of --config (default: the env id), e.g. 'scratch'")
    ap.add_argument("--hyperparams", nargs="*", default=[], metavar="K=V")
    ap.add_argument("--timesteps", type=number(">= 1", whole=True), default=20000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("runs"))
    ap.add_argument("--eval-freq", type=number(">= 1", whole=True), default=1000)
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--init", type=Path, default=None, help="a run folder to start from (fine-tuning)")
    ap.add_argument(
        "--offset-engine", nargs="*", default=[], metavar="K=V", help="env kwargs of an engine whose drift is added"
    )
    ap.add_argument("--offset-spread", type=number("[0, 1]"), default=0.5, help="per episode drift x U(1 -+ this)")
    args = ap.parse_args(argv)
    config = load_config(args.config, args.preset or args.env, parse_kv(args.hyperparams))
    env_id = config.pop("env_id", args.env)
    env_kwargs = parse_kv(args.env_kwargs)
    if args.offset_engine:  # system identification, then randomisation around it (train.offsets)
        if env_id != ENV_ID:
            raise ValueError(f"--offset-engine identifies ImpulsiveWalk-v0's drift; the env is {env_id}")
        task = {**config.get("env_kwargs", {}), **env_kwargs}
        env_kwargs.update(offset_kwargs(task, parse_kv(args.offset_engine), args.offset_spread))
    run = train(
        env_id,
        env_kwargs,
        config,
        args.timesteps,
        args.seed,
        args.out,
        args.eval_freq,
        progress_bar=not args.no_progress,
        init=args.init,
        preset=args.preset or args.env,
    )
    print(run)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
