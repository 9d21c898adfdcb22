"""Command line of Soliman et al.'s walk.

    python -m baselines.zmp walk --out results/zmp [--speed 0.042] [--single-support 1] [--duration 10]
                                 [--hip-width 0.0702] [--controller open_loop]
    python -m baselines.zmp speeds --out results/zmp_speeds [--speeds 0.042 0.1 0.2 0.3 0.4]
                                   [--single-support 1 1 1 0.7 0.6]
    python -m baselines.zmp planar [--step-length 0.5] [--step-period 0.5]
    python -m baselines.zmp robustness --out results/zmp_robustness [--episodes 5] [--json] [--quick] [--workers 2]

Writes Figs. 4-8 and ``walk.md`` (how much of each IK level is met, the ZMP's margin in the
support polygon, the torso roll, whether and when PyBullet's walk fell). Exit codes: 0
written (a fall is reported, not an error), 2 bad input.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from baselines.cli import OneLineParser, exit_on_error, number

SPEEDS = {0.042: 1.0, 0.1: 1.0, 0.2: 1.0, 0.3: 0.7, 0.4: 0.6}
"""The speeds command's default speeds (m/s) and their single supports (s): Table I's 1 s up to
0.2 m/s, shorter at 0.3 and 0.4 m/s, where 1 s puts the step beyond the stance leg."""


@exit_on_error("python -m baselines.zmp")
def main(argv=None) -> int:
    from exo_envs.task.zmp_walk import CONTROLLERS

    ap = OneLineParser(prog="python -m baselines.zmp", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    w = sub.add_parser("walk", help="plan, IK and PyBullet tracking; Figs. 4-8")
    w.add_argument("--out", type=Path, required=True)
    w.add_argument(
        "--speed", type=number("(0, 0.5]"), default=0.042, help="v_m, mean COM speed in single support (m/s)"
    )
    w.add_argument("--duration", type=number("(0, 60]"), default=10.0, help="s")
    w.add_argument(
        "--hip-width",
        type=float,
        default=0.0702,
        help="m; the single-support ZMPs are as far apart. The default gives Table I's y_so = 8.28 mm "
        "(feet 60 mm wide); 0.18 is a human pelvis (y_so = 21.5 mm, feet 100 mm wide)",
    )
    w.add_argument(
        "--controller", choices=list(CONTROLLERS), default="open_loop", help="the paper's open loop by default"
    )
    w.add_argument("--single-support", type=number("[0.3, 2]"), default=1.0, help="t_s (s; Table I's 1 s)")
    sp = sub.add_parser("speeds", help="where the 4-DoF gait stops being balanced: one 10 s walk per speed")
    sp.add_argument("--out", type=Path, required=True)
    sp.add_argument("--speeds", type=number("(0, 0.5]"), nargs="+", default=list(SPEEDS))
    sp.add_argument(
        "--single-support",
        type=number("[0.3, 2]"),
        nargs="+",
        help="t_s (s) of each speed; by default Table I's 1 s, and 0.7 / 0.6 s at 0.3 / 0.4 m/s",
    )
    sp.add_argument("--controllers", choices=list(CONTROLLERS), nargs="+", default=["open_loop", "balanced"])
    pl = sub.add_parser(
        "planar", help="Soliman et al.'s sagittal ZMP gait on Aoustin & Formalskii 2017's biped against the ballistic W"
    )
    pl.add_argument("--step-length", type=number("> 0"), default=0.5)
    pl.add_argument("--step-period", type=number("> 0"), default=0.5)
    rb = sub.add_parser("robustness", help="white noise and pushes survived (baselines/zmp/robustness.py)")
    rb.add_argument("--out", type=Path, required=True)
    rb.add_argument("--episodes", type=number(">= 1", whole=True), default=5, help="noisy 10 s walks")
    rb.add_argument("--json", action="store_true", help="print one JSON object")
    rb.add_argument("--quick", action="store_true", help="one noisy walk, two phases, forward and left")
    rb.add_argument("--workers", type=number(">= 1", whole=True), default=2, help="processes (walks are independent)")
    args = ap.parse_args(argv)
    if args.command == "robustness":
        return _robustness(args)
    if args.command == "planar":
        return _planar(args.step_length, args.step_period)
    if args.command == "speeds":
        single = args.single_support or [SPEEDS.get(v, 1.0) for v in args.speeds]
        if len(single) != len(args.speeds):
            print("python -m baselines.zmp speeds: give one --single-support per speed", file=sys.stderr)
            return 2
        return _speeds(args.out, args.speeds, single, args.controllers)
    from exo_envs.gait.prioritised_ik import PrioritisedIK
    from exo_envs.gait.zmp_plan import START
    from exo_envs.task.zmp_walk import CLOCK_MARGIN, controller_plan

    from .plots import com_figure, tracking_figure
    from .walk import simulate

    if not 0.02 <= args.hip_width <= 0.4:
        raise ValueError("--hip-width must be in [0.02, 0.4] m")
    args.out.mkdir(parents=True, exist_ok=True)
    wall = time.perf_counter()
    duration = args.duration + START + CLOCK_MARGIN
    plan = controller_plan(args.controller, args.hip_width, args.speed, duration, args.single_support)
    ik, gait = PrioritisedIK(plan.params), plan.gait
    walk = simulate(plan, ik, start=START, until=args.duration, controller=args.controller)
    figs = [
        com_figure(gait, plan, args.out / "com.png", START + args.duration),
        tracking_figure(gait, plan, walk, args.out / "tracking.png"),
    ]
    dsp = np.array([not gait.phase(t)[1] for t in plan.t])
    err = plan.com_error()

    def stat(values, fmt, fn=np.mean):
        return ", ".join(fmt.format(v) for v in np.atleast_1d(fn(values, axis=0))) if len(values) else "n/a"

    lines = [
        f"# Soliman et al.: ZMP gait + task-prioritised IK, tracked in PyBullet ({args.duration:g} s)",
        "",
        f"Gait: v_m = {gait.v_m} m/s, t_s = {gait.t_s} s, t_d = {gait.t_d} s, z_b = {gait.z_b} m, y_so = "
        f"{1e3 * gait.y_so:.2f} mm (ZMPs {2e3 * gait.p_y:.0f} mm apart), step {1e3 * gait.step_length:.1f} mm.",
        "",
        "| | single support | double support |",
        "| --- | ---: | ---: |",
        f"| IK high level residual, mean (m/s) | {stat(plan.high_residual[~dsp], '{:.4f}')} | "
        f"{stat(plan.high_residual[dsp], '{:.4f}')} |",
        f"| IK low level residual, mean | {stat(plan.low_residual[~dsp], '{:.3f}')} | "
        f"{stat(plan.low_residual[dsp], '{:.3f}')} |",
        f"| IK COM error x, y, z, max (mm) | {stat(1e3 * err[~dsp], '{:.1f}', np.max)} | "
        f"{stat(1e3 * err[dsp], '{:.1f}', np.max)} |",
        "",
        f"IK torso roll: max |roll| {np.abs(plan.torso_roll_ik).max():.1f} deg (paper: within +-14.1 deg).",
        f"PyBullet: {'FELL at t = %.2f s' % walk.t[-1] if walk.fell else 'walked the whole %.1f s' % walk.t[-1]}; "
        f"max joint tracking error {walk.tracking_error.max():.3f} rad; "
        f"max |roll| {np.abs(walk.torso_roll).max():.1f} deg; "
        f"the measured ZMP's least margin inside the support polygon {1e3 * walk.min_margin():.1f} mm "
        f"(5th percentile {1e3 * np.nanpercentile(walk.zmp_margin, 5):.1f} mm; within 1 mm of an edge "
        f"{100 * walk.edge_fraction():.0f} % of the time on the ground: {_edge_by_phase(gait, walk)}; "
        f"feet {1e3 * ik.params.foot_width:.0f} mm wide); "
        f"energy {walk.energy_per_metre():.0f} J/m; "
        f"COM tracking (PyBullet - plan) max |x|, |y| {_com_error(plan, walk, ik.T)} mm; yaw drift "
        f"{walk.yaw_drift():.2f} deg.",
        f"Wall time {time.perf_counter() - wall:.1f} s.",
        "",
        *[f"![{f.stem}]({f.name})" for f in figs],
    ]
    (args.out / "walk.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines[:12]))
    return 0


def _edge_by_phase(gait, walk) -> str:
    """Where in the gait the ZMP sits on an edge: the first 0.2 s of single support (the swing
    leg's lift-off), the rest of it, the double support."""
    phases = [gait.phase(t) for t in walk.t]
    single = np.array([s for _, s, _ in phases])
    early = single & np.array([local < 0.2 for _, _, local in phases])
    shares = [100 * walk.edge_fraction(m) for m in (early, single & ~early, ~single)]
    return "{:.0f} % of the first 0.2 s of single support, {:.0f} % of its rest, {:.0f} % of double support".format(
        *shares
    )


def _planar(step_length: float, step_period: float) -> int:
    from baselines.ballistic.solver import solve_gait
    from exo_envs.model.parameters import build_model

    from .planar import DOUBLE_SUPPORT, planar_zmp_step

    print(
        f"L = {step_length} m, T = {step_period} s: ZMP gait (t_s = {step_period - DOUBLE_SUPPORT:g} s, "
        f"t_d = {DOUBLE_SUPPORT} s, continuous torques) against the ballistic gait (eq. 31's W)"
    )
    print(
        "| device | ZMP gait W (J) | of which double support (J) | ballistic W (J) | v_m (m/s) | "
        "COP off the sole | COP range (m; sole -heel..toe) |"
    )
    print("| --- | ---: | ---: | ---: | ---: | ---: | --- |")
    for device in ("none", "passive"):
        try:
            step = planar_zmp_step(device, step_length, step_period)
            ballistic = solve_gait(step_length, step_period, device).W
        except (RuntimeError, ValueError) as exc:
            print(f"| {device} | {exc} | | | | | |")
            continue
        model = build_model(device)
        print(
            f"| {device} | {step.W:.1f} | {step.W_double_support:.1f} | {ballistic:.1f} | "
            f"{step.v_m:.3f} | {100 * step.cop_outside(model):.0f} % | {np.nanmin(step.cop):.3f} to "
            f"{np.nanmax(step.cop):.3f} (-{model.foot.heel} to {model.foot.toe}) |"
        )
    return 0


def _speeds(out: Path, speeds: list[float], single_support: list[float], controllers: list[str]) -> int:
    from exo_envs.gait.prioritised_ik import PrioritisedIK
    from exo_envs.gait.zmp_plan import START, TABLE_I_HIP_WIDTH
    from exo_envs.task.zmp_walk import CLOCK_MARGIN, controller_plan

    from .walk import simulate

    if not all(0 < v <= 1.0 for v in speeds):
        print("python -m baselines.zmp: --speeds must be in (0, 1] m/s", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    lines = [
        "# Soliman et al.: the 4-DoF-per-leg gait against speed (Table I otherwise, 10 s in PyBullet)",
        "",
        "| v_m (m/s) | t_s (s) | step (mm) | IK COM error x, y, z max (mm) | IK roll (deg) | controller | PyBullet | "
        "roll (deg) | ZMP on an edge | energy (J/m) |",
        "| ---: | ---: | ---: | --- | ---: | --- | --- | ---: | ---: | ---: |",
    ]
    for v, t_s in zip(speeds, single_support):
        for controller in controllers:
            plan = controller_plan(controller, TABLE_I_HIP_WIDTH, v, 10.0 + START + CLOCK_MARGIN, t_s)
            ik, gait = PrioritisedIK(plan.params), plan.gait
            err = ", ".join(f"{1e3 * e:.1f}" for e in plan.com_error().max(axis=0))
            walk = simulate(plan, ik, until=10.0, controller=controller)
            lines.append(
                f"| {v:g} | {t_s:g} | {1e3 * gait.step_length:.0f} | {err} | {np.abs(plan.torso_roll_ik).max():.1f} | "
                f"{controller} | {'fell at %.1f s' % (walk.t[-1] - START) if walk.fell else 'walked 10 s'} | "
                f"{np.abs(walk.torso_roll).max():.1f} | {100 * walk.edge_fraction():.0f} % | "
                f"{walk.energy_per_metre():.0f} |"
            )
            print(lines[-1], flush=True)
    (out / "speeds.md").write_text("\n".join(lines) + "\n")
    return 0


def _robustness(args) -> int:
    import json

    from exo_envs.task.zmp_walk import CONTROLLERS, Perturbation

    from . import robustness as rb
    from .plots import push_figure, push_response_figure
    from .robustness import DIRECTIONS, LABELS, NOISE, PHASES, measure

    phases = {k: PHASES[k] for k in ("mid single support", "double support")} if args.quick else PHASES
    directions = {k: DIRECTIONS[k] for k in ("forward", "left")} if args.quick else DIRECTIONS
    episodes = 1 if args.quick else args.episodes
    args.out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()

    def progress(text):
        print(f"{time.perf_counter() - start:6.0f} s  {text}", file=sys.stderr, flush=True)

    found = measure(tuple(CONTROLLERS), episodes, phases, directions, progress, args.workers)
    result = {c: r.as_dict() for c, r in found.items()}
    (args.out / "robustness.json").write_text(json.dumps(result, indent=1))
    figure = push_figure({LABELS[c]: r.pushes for c, r in found.items()}, args.out / "pushes.png")
    # the response to one lateral push at mid single support, larger than the open loop survives
    push = (0.0, 1.5 * found["open_loop"].pushes["left"]["mid single support"] or 4.0)
    at = rb.push_time(rb.table_i_plan("balanced").gait, PHASES["mid single support"])
    response = push_response_figure(
        {
            c: rb.table_i_walk(c, Perturbation(push=push, push_at=at), until=at + rb.AFTER_PUSH)
            for c in ("open_loop", "balanced")
        },
        LABELS,
        push,
        at,
        rb.table_i_plan("balanced").gait,
        args.out / "push_response.png",
    )
    lines = [
        "# Soliman et al.: disturbances the walk survives (PyBullet, Table I's gait)",
        "",
        "| controller | white noise %g mrad: walks survived | push lateral (N s) | push forward (N s) | "
        "ZMP on an edge | energy (J/m) |" % (1e3 * NOISE),
        "| --- | ---: | ---: | ---: | ---: | ---: |",
        *(
            f"| {LABELS[c]} | {r.white_noise_survived} of {r.episodes} | {r.push_lateral_Ns:.2f} | "
            f"{r.push_forward_Ns:.2f} | {100 * r.edge_fraction:.0f} % | {r.J_per_m:.0f} |"
            for c, r in found.items()
        ),
        "",
        "A push lasts 0.1 s on the pelvis; survived means no fall within 4 s of it; the least over the phases "
        f"({', '.join(phases)}) and, lateral, over both sides. Wall time {time.perf_counter() - start:.0f} s.",
        "",
        "| controller | direction | " + " | ".join(phases) + " |",
        "| --- | --- | " + " | ".join("---:" for _ in phases) + " |",
        *(
            f"| {LABELS[c]} | {d} | " + " | ".join(f"{r.pushes[d][p]:.1f}" for p in phases) + " |"
            for c, r in found.items()
            for d in directions
        ),
        "",
        f"![pushes survived against the phase]({figure.name})",
        "",
        f"![a {push[1]:g} N s push to the left at mid single support]({response.name})",
    ]
    (args.out / "robustness.md").write_text("\n".join(lines) + "\n")
    print(json.dumps(result) if args.json else "\n".join(lines[: 4 + len(found)]))
    return 0


def _com_error(plan, walk, T: float) -> str:
    k = np.clip(np.round(walk.t / T).astype(int), 0, len(plan.t) - 1)
    return ", ".join(f"{1e3 * v:.1f}" for v in np.abs(walk.com[:, :2] - plan.com_des[k, :2, 0]).max(axis=0))


if __name__ == "__main__":
    raise SystemExit(main())
