"""The ``viscocrack`` command line."""

from __future__ import annotations

import argparse
import sys


def CrackParamsDefaults():
    from .scene import CrackParams

    return CrackParams()


def _print_summary(summary: dict) -> None:
    keys = ("delta", "terminal_velocity_cR", "terminal_velocity_err_cR", "terminal_velocity_cT",
            "ran_by_itself", "branched", "n_tips", "broken_bonds", "grip_breaks",
            "energy_balance_residual", "wall_time_s",
            "matom_steps_per_s", "run_dir")
    for k in keys:
        if k in summary:
            v = summary[k]
            print(f"  {k}: {v:.4g}" if isinstance(v, float) else f"  {k}: {v}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="viscocrack", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("info", help="show the LAMMPS and plugin this installation uses")
    demo = sub.add_parser("demo", help="run the demonstration crack (plain deck in.demo.lmp)")
    demo.add_argument("-o", "--output", default=None, help="run folder (default: runs/demo-<time>)")
    demo.add_argument("--np", type=int, default=1, help="MPI ranks (mpiexec -n NP)")
    demo.add_argument("--steps", type=int, default=None, help="time steps")
    run = sub.add_parser("run", help="run the crack scene (default: the paper's 50 x 275 strip)")
    d = CrackParamsDefaults()
    run.add_argument("--W", type=int, default=d.W, help=f"nodes across the strip (default {d.W})")
    run.add_argument("--L", type=int, default=d.L, help=f"nodes along the strip (default {d.L})")
    run.add_argument("--eta0", type=float, default=d.eta0, help=f"dashpot constant (default {d.eta0})")
    run.add_argument("--strain", type=float, default=d.strain,
                     help=f"pre-strain eps_x of the strip (default {d.strain})")
    run.add_argument("--u-th", type=float, default=d.u_th, help=f"breaking threshold (default {d.u_th})")
    run.add_argument("--dt", type=float, default=d.dt, help=f"time step (default {d.dt})")
    run.add_argument("--dt-force", action="store_true", help="run even if dt exceeds dt_crit")
    run.add_argument("--tmax", type=float, default=d.tmax, help=f"time limit (default {d.tmax:g})")
    run.add_argument("--seed-speed", type=float, default=d.seed_speed,
                     help=f"speed of the seed cut (default {d.seed_speed})")
    run.add_argument("--seed-length", type=float, default=None,
                     help="stop cutting at this seed length (default: when the crack runs)")
    run.add_argument("--break", dest="break_mode", choices=("both", "tension"), default="both")
    run.add_argument("--integrator", choices=("verlet", "heun"), default=d.integrator,
                     help="verlet (LAMMPS fix nve) or heun (the paper's, 2 force evaluations/step)")
    run.add_argument("--noise-xi", type=float, default=d.noise_xi,
                     help="noise amplitude xi: <g.g> = xi T per step (default 0: none)")
    run.add_argument("--noise-T", type=float, default=d.noise_T, help=f"noise temperature (default {d.noise_T:g})")
    run.add_argument("--noise-seed", type=int, default=d.noise_seed, help="noise seed")
    run.add_argument("--dump-every", type=int, default=d.dump_every,
                     help=f"atom dump cadence in steps, 0 for none (default {d.dump_every})")
    run.add_argument("--np", type=int, default=1, help="MPI ranks (mpiexec -n NP)")
    run.add_argument("-o", "--output", default=None, help="run folder (default: runs/crack-<time>)")
    run.add_argument("-q", "--quiet", action="store_true", help="no progress line")
    run.add_argument("--resume", metavar="RUN_DIR", default=None,
                     help="continue an interrupted run from its newest restart file "
                          "(parameters from its params.json)")
    from .reproduce import add_reproduce_parser, reproduce_main
    from .sweep import add_sweep_parser, sweep_main

    add_sweep_parser(sub)
    add_reproduce_parser(sub)
    ana = sub.add_parser("analyze", help="regenerate pictures, summary and results.h5 of a run")
    ana.add_argument("run_dir")
    args = parser.parse_args(argv)
    if args.command == "sweep":
        return sweep_main(args)
    if args.command == "reproduce":
        return reproduce_main(args)
    if args.command == "run":
        from .run import RunFailed, run_crack
        from .scene import CrackParams

        if args.resume:
            import json
            import pathlib

            fields = json.loads((pathlib.Path(args.resume) / "params.json").read_text())
            keep = {k: v for k, v in fields.items() if k in CrackParams.__dataclass_fields__}
            try:
                summary = run_crack(CrackParams(**keep), args.resume, np=args.np,
                                    progress=not args.quiet, resume=True)
            except (RunFailed, FileNotFoundError) as exc:
                print(f"viscocrack run: {exc}", file=sys.stderr)
                return 1
            _print_summary(summary)
            return 0

        try:
            params = CrackParams(W=args.W, L=args.L, eta0=args.eta0, strain=args.strain,
                                 u_th=args.u_th, dt=args.dt, dt_force=args.dt_force,
                                 tmax=args.tmax, seed_speed=args.seed_speed,
                                 seed_length=args.seed_length, break_mode=args.break_mode,
                                 dump_every=args.dump_every, integrator=args.integrator,
                                 noise_xi=args.noise_xi, noise_T=args.noise_T,
                                 noise_seed=args.noise_seed)
        except ValueError as exc:
            print(f"viscocrack run: {exc}", file=sys.stderr)
            return 2
        try:
            summary = run_crack(params, args.output, np=args.np, progress=not args.quiet)
        except RunFailed as exc:
            print(f"viscocrack run: {exc}", file=sys.stderr)
            return 1
        _print_summary(summary)
        return 0
    if args.command == "analyze":
        from .report import write_report

        try:
            _print_summary(write_report(args.run_dir))
        except (FileNotFoundError, ValueError) as exc:
            print(f"viscocrack analyze: {exc}", file=sys.stderr)
            return 2
        return 0
    if args.command == "demo":
        import time

        from .demo import DemoParams, run_demo

        kw = {"np": args.np} | ({"steps": args.steps} if args.steps else {})
        out = args.output or f"runs/demo-{time.strftime('%Y%m%d-%H%M%S')}"
        summary = run_demo(DemoParams(**kw), out)
        print(f"run folder: {out}")
        for key in ("delta", "broken_bonds", "crack_top_y", "strip_top_y", "wall_time_s",
                    "matom_steps_per_s"):
            print(f"  {key}: {summary[key]}")
        return 0
    if args.command == "info":
        from . import lammps_env
        import viscocrack

        print(f"viscocrack {viscocrack.__version__}")
        print(f"lammps wheel {lammps_env.check_lammps_version()} (plugin built for "
              f"{viscocrack.LAMMPS_BUILD_VERSION})")
        print(f"plugin {lammps_env.plugin_path()}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
