"""Command line of the reference solver.

    python -m baselines.ballistic solve --device passive --step-length 0.5 --step-period 0.5 [--json]
                                        [--ankle-impulses cop|sole|free]
    python -m baselines.ballistic sweep --out results/sweep [--ankle-impulses cop sole free]
                                        [--backend serial|ray] [--address auto]
    python -m baselines.ballistic sensitivity --out results/sensitivity

The sweep's four continuation chains and its ankle re-reads (each point's double support
re-optimised, the sweep's cost) are units of :func:`baselines.studies.units.run_units`, stored in
``--out``/chains/ and ``--out``/points/ as they finish (a rerun redoes only the missing ones),
serially or in one Ray session.

Exit codes: 0 success, 1 a boundary value problem did not converge (reported, no
traceback), 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from baselines.cli import OneLineParser, exit_on_error, number
from baselines.studies.units import add_unit_arguments, session
from exo_envs.model.impulses import ANKLE_IMPULSES
from exo_envs.model.parameters import INERTIA_READINGS

from .solver import solve_gait
from .sweep import SWEEP_DEVICES


def _parser() -> argparse.ArgumentParser:
    p = OneLineParser(prog="python -m baselines.ballistic", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    s = sub.add_parser("solve", help="solve one periodic ballistic gait")
    s.add_argument("--device", default="none", choices=SWEEP_DEVICES)
    s.add_argument("--step-length", type=number("> 0"), default=0.5, help="L (m)")
    s.add_argument("--step-period", type=number("> 0"), default=0.5, help="T (s)")
    s.add_argument("--payload-mass", type=number(">= 0"), default=40.0, help="kg")
    s.add_argument("--inertia-reading", default="text", choices=INERTIA_READINGS)
    s.add_argument(
        "--ankle-impulses",
        default="cop",
        choices=ANKLE_IMPULSES,
        help="ankle impulses of the double support: the COP rule (22)/(29), COP under the sole, free",
    )
    s.add_argument("--json", action="store_true", help="print a JSON object")
    w = sub.add_parser("sweep", help="reproduce section 5.2 (Figs. 10-12) and write tables and figures")
    w.add_argument("--out", type=Path, required=True)
    w.add_argument("--payload-mass", type=number(">= 0"), default=40.0, help="kg")
    w.add_argument("--inertia-reading", default="text", choices=INERTIA_READINGS)
    w.add_argument(
        "--ankle-impulses",
        nargs="+",
        default=list(ANKLE_IMPULSES),
        choices=ANKLE_IMPULSES,
        help="readings of the ankle impulses to report beside the paper's (ankle_impulses.md)",
    )
    add_unit_arguments(w, "the chains and re-reads")
    v = sub.add_parser("sensitivity", help="which reading of the text moves the headline economy")
    v.add_argument("--out", type=Path, required=True)
    return p


def _sensitivity(args) -> int:
    from .sensitivity import markdown, run_study

    args.out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    results = run_study(
        lambda i, n, text: print(
            f"[{i:2d}/{n}] {time.perf_counter() - start:6.1f} s  {text}", file=sys.stderr, flush=True
        )
    )
    table = markdown(results)
    (args.out / "sensitivity.md").write_text(table)
    print(table)
    return 0


def _solve(args) -> int:
    sol = solve_gait(
        args.step_length,
        args.step_period,
        device=args.device,
        payload_mass=args.payload_mass,
        inertia_reading=args.inertia_reading,
        ankle_impulses=args.ankle_impulses,
    )
    s = sol.summary()
    if args.json:
        print(json.dumps(s, indent=2))
    else:
        print(
            f"device {s['device']}, L = {s['step_length']} m, T = {s['step_period']} s, "
            f"inertia reading {s['inertia_reading']}, payload {s['payload_mass']} kg, "
            f"ankle impulses {s['ankle_impulses']}"
        )
        if not s["converged"]:
            print(f"BVP did not converge: residual {s['bvp_residual']:.3e} rad")
        else:
            print(
                f"W_ss = {s['W_ss']:.3f} J   W_ds = {s['W_ds']:.3f} J   W = {s['W']:.3f} J   "
                f"admissible: {s['admissible']}"
            )
            for name, c in {**s["gait_checks"], **s["double_support_checks"]}.items():
                print(f"  [{'ok' if c['ok'] else 'FAIL'}] {name}: {c['value']:.4g} {c.get('unit', '')}")
            print("  friction needed: " + ", ".join(f"{k} {v:.3g}" for k, v in s["friction_needed"].items()))
    return 0 if s["converged"] else 1


def _sweep(args) -> int:
    from .plots import energy_figure, stick_figure
    from .sweep import FIXED_LENGTH, FIXED_PERIOD, economy, qualitative_findings, run_sweep, write_tables

    args.out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()

    def progress(i, n, text):
        print(f"[{i:2d}/{n}] {time.perf_counter() - start:6.1f} s  {text}", file=sys.stderr, flush=True)

    with session(args.backend, args.address):  # one Ray start-up for the chains and the re-reads
        points = run_sweep(args.inertia_reading, args.payload_mass, progress, args.out, args.backend, args.address)
        readings = list(dict.fromkeys(["cop", *args.ankle_impulses]))
        if len(readings) > 1:
            from . import ankle

            by_reading = ankle.reread(points, readings, progress, args.out, args.backend, args.address)
    csv_path, md_path = write_tables(points, args.out)
    fig = energy_figure(
        points,
        args.out / "energy.png",
        f"Energy per step, inertia reading '{args.inertia_reading}', payload {args.payload_mass} kg",
    )
    nominal = [
        p.solution
        for p in points
        if p.series == "L"
        and abs(p.solution.step_length - FIXED_LENGTH) < 1e-9
        and abs(p.solution.step_period - FIXED_PERIOD) < 1e-9
    ]
    sticks = stick_figure(nominal, args.out / "gait.png")
    print(f"wrote {csv_path}, {md_path}, {fig}, {sticks}")
    for name, ok, where in qualitative_findings(points):
        print(f"  [{'holds' if ok else 'FAILS'}] {name}: {where}")
    print(
        f"energy economy 1 - W_passive / W_none at L = 0.5 m, T = 0.5 s: {100 * economy(points):.1f} % "
        f"(paper: about 28 %; inertia reading '{args.inertia_reading}')"
    )
    if len(readings) > 1:
        written = ankle.write(by_reading, args.out)
        print(f"wrote {', '.join(map(str, written))}")
        for r in ankle.headline_rows(by_reading):
            if r["device"] == "passive":
                print(
                    f"  ankle impulses {r['ankle_impulses']:4s}: economy {r['economy_pct']:5.1f} % at L = 0.5 m, "
                    f"T = 0.5 s"
                )
    failed = [p for p in points if not p.solution.converged]
    for p in failed:
        print(
            f"  BVP did not converge at {p.solution.model.device} L={p.solution.step_length} T={p.solution.step_period}"
        )
    return 1 if failed else 0


@exit_on_error("python -m baselines.ballistic")
def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    return {"solve": _solve, "sweep": _sweep, "sensitivity": _sensitivity}[args.command](args)


if __name__ == "__main__":
    raise SystemExit(main())
