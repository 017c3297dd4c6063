"""The ``viscocrack`` command line."""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="viscocrack", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("info", help="show the LAMMPS and plugin this installation uses")
    demo = sub.add_parser("demo", help="run the demonstration crack (plain deck in.demo.lmp)")
    demo.add_argument("-o", "--output", default=None, help="run folder (default: runs/demo-<time>)")
    demo.add_argument("--np", type=int, default=1, help="MPI ranks (mpiexec -n NP)")
    demo.add_argument("--steps", type=int, default=None, help="time steps")
    args = parser.parse_args(argv)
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
