"""The ``viscocrack`` command line: the top of the house, one sub-command per job.

``run`` (one crack run; its flags are the fields of
:class:`~viscocrack.workflows.params.CrackParams`), ``analyze`` (redo a run's report),
``sweep`` (many runs, serial or an MPI ensemble), ``reproduce`` (the paper's figures),
``steady`` (the steady-state branch of forced cracks), ``lattice`` (a strip's data
file), ``decks`` (the LAMMPS decks, to copy), ``demo`` and ``info``.  Exit status: 0 done, 1 a run or some sweep members failed,
2 bad input (named in one line, nothing started), 128 + signal when interrupted.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import pathlib
import shlex
import shutil
import sys
import time
import typing

import numpy as np

from . import launch
from .datafile import write_data
from .deck import CRACK_DECK, deck_path
from .demo import DemoParams, run_demo
from .lattice import build_strip
from .params import CrackParams, default_window
from .report import write_report
from .reproduce import EXTRA_FIGURES, FIGURES, make_figures, run_reproduction, sweep_file
from .rundir import RunDirError, check_output_dir, make_output_dir
from .run import RunFailed, resume_crack, run_crack
from .steady import SteadyParams, run_steady
from .sweep import (FAILED, FINISHED, SweepError, SweepInterrupted, launcher_rank0, load_sweep,
                    member_states, read_table, run_sweep)

__all__ = ["main", "build_parser"]


def _say(msg: str) -> None:
    print(msg, file=sys.stderr)


def _print_summary(summary: dict) -> None:
    keys = ("delta", "terminal_velocity_cR", "terminal_velocity_err_cR", "terminal_velocity_cT",
            "terminal_velocity_withheld", "ran_by_itself", "branched", "n_tips", "broken_bonds",
            "grip_breaks", "energy_balance_residual", "run_state", "steps", "wall_time_s",
            "matom_steps_per_s", "run_dir")
    for k in keys:
        if k in summary and summary[k] is not None:
            v = summary[k]
            print(f"  {k}: {v:.4g}" if isinstance(v, float) else f"  {k}: {v}")


# ---- run ---------------------------------------------------------------------------------
def _field_type(f: dataclasses.Field):
    hint = typing.get_type_hints(CrackParams)[f.name]
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    return args[0] if args else hint


def _add_param_flags(p: argparse.ArgumentParser) -> None:
    """One flag per CrackParams field, from its metadata (help, choices, flag name)."""
    for f in dataclasses.fields(CrackParams):
        meta = f.metadata
        flag = meta.get("cli", "--" + f.name.replace("_", "-"))
        kind = _field_type(f)
        default = f.default
        if kind is bool:
            # a switch that is on by default gets its --no- form too
            p.add_argument(flag, dest=f.name, default=default, help=meta["help"] +
                           (" (default on; --no-" + flag[2:] + " switches it off)" if default
                            else ""),
                           action=argparse.BooleanOptionalAction if default else "store_true")
            continue
        shown = "none" if default is None else default
        kw = {"choices": meta["choices"]} if "choices" in meta else {}
        if meta.get("cli_auto"):      # a number, or "auto" (resolved once W is known)
            kind = _number_or_auto
        p.add_argument(flag, dest=f.name, type=kind, default=default, metavar=f.name.upper()
                       if "choices" not in meta else None,
                       help=f"{meta['help']} (default {shown})", **kw)


def _number_or_auto(text: str):
    return "auto" if text == "auto" else float(text)


def _run_main(args) -> int:
    try:
        if args.resume:
            summary = resume_crack(args.resume, np=args.np, progress=not args.quiet)
        else:
            values = {f.name: getattr(args, f.name) for f in dataclasses.fields(CrackParams)}
            if values["window"] == "auto":
                values["window"] = default_window(values["W"])
            summary = run_crack(CrackParams(**values), args.output, np=args.np,
                                progress=not args.quiet, overwrite=args.overwrite)
    except RunFailed as exc:
        _say(f"viscocrack run: {exc}")
        return 1
    except ValueError as exc:           # CrackParams, np, RunDirError: bad input
        _say(f"viscocrack run: {exc}")
        return 2
    except KeyboardInterrupt:
        _say("viscocrack run: interrupted; continue with --resume")
        return 130
    for w in summary.get("warnings") or []:
        _say(f"warning: {w}")
    _print_summary(summary)
    return 0


def _analyze_main(args) -> int:
    try:
        summary = write_report(args.run_dir, echo=_say, progress=not args.quiet)
    except (RunDirError, ValueError, OSError) as exc:
        _say(f"viscocrack analyze: {exc}")
        return 2
    _print_summary(summary)
    return 0


# ---- sweep -------------------------------------------------------------------------------
def _add_sweep_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="sweep file (.toml; .yaml with PyYAML)")
    p.add_argument("-o", "--output", default=None,
                   help="output folder (default: the file's [sweep] output, else "
                        "runs/sweeps/NAME)")
    p.add_argument("--ranks-per-run", type=int, default=1, metavar="K",
                   help="MPI ranks per member (ensemble: the job's ranks must be a multiple of K)")
    p.add_argument("--retry-failed", action="store_true", help="rerun members that failed before")
    p.add_argument("--rerun-stale", action="store_true",
                   help="rerun finished members that ran with another in.crack.lmp")
    p.add_argument("--mode", choices=("auto", "serial", "mpi"), default="auto",
                   help="auto (default): ensemble when started by mpiexec, else serial")
    p.add_argument("--list", action="store_true",
                   help="list the members, their ids and states, and run nothing")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress line")


def _sweep_main(args) -> int:
    """0 all members finished, 1 some failed (recorded in the table), 2 bad sweep file
    or setup, 128 + signal when interrupted."""
    rank0 = launcher_rank0()
    try:
        if args.list:
            sweep = load_sweep(args.file, args.output)
            if rank0:
                states = member_states(sweep)
                print(f"sweep {sweep.name}: {len(sweep.members)} members, output {sweep.output}")
                for m in sweep.members:
                    note = f"  ({m.error})" if m.error else ""
                    print(f"  {m.id}  {states[m.id]:8s}  {m.label}{note}")
            return 0
        out = run_sweep(args.file, args.ranks_per_run, args.retry_failed, not args.quiet,
                        output=args.output, mode=args.mode, rerun_stale=args.rerun_stale)
    except SweepError as exc:
        if rank0:
            _say(f"viscocrack sweep: {exc}")
        return 2
    except SweepInterrupted as exc:
        return 128 + exc.signum
    table = read_table(out)
    n_fail = int((table["status"] == FAILED).sum())
    n_done = int((table["status"] == FINISHED).sum())
    if rank0:
        print(f"sweep: {n_done} finished, {n_fail} failed of {len(table['id'])}; "
              f"table {out / 'table.h5'}")
    return 1 if n_fail else 0


# ---- reproduce ---------------------------------------------------------------------------
def _add_reproduce_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quick", action="store_true",
                   help="the reduced *_quick.toml sweeps (about 15 minutes on one core)")
    p.add_argument("-o", "--output", default=None,
                   help="output folder (default runs/reproduce or runs/reproduce-quick)")
    p.add_argument("--figures", default=",".join(FIGURES),
                   help=f"comma-separated subset of {','.join(FIGURES)} (noise draws "
                        f"noise.png and noise_cr.png), or the extra {','.join(EXTRA_FIGURES)} "
                        "(the branching onset with held grips; hours on 2 cores)")
    p.add_argument("--ranks-per-run", type=int, default=1, metavar="K")
    p.add_argument("--retry-failed", action="store_true")
    p.add_argument("--rerun-stale", action="store_true",
                   help="rerun finished members that ran with another in.crack.lmp")
    p.add_argument("--mode", choices=("auto", "serial", "mpi"), default="auto")
    p.add_argument("--plot-only", action="store_true",
                   help="draw the figures from what the sweeps have finished; run nothing")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress line")


def _reproduce_main(args) -> int:
    """0 ok, 2 bad arguments or output folder."""
    figs = [f.strip() for f in args.figures.split(",") if f.strip()]
    bad = [f for f in figs if f not in FIGURES + EXTRA_FIGURES]
    if bad:
        _say(f"viscocrack reproduce: unknown figure(s) {bad}; choose from "
             f"{FIGURES + EXTRA_FIGURES}")
        return 2
    out = pathlib.Path(args.output or ("runs/reproduce-quick" if args.quick else "runs/reproduce"))
    try:
        if args.plot_only:
            folders = {f: out / load_sweep(sweep_file(f, args.quick)).name for f in figs}
            folders = {f: d for f, d in folders.items() if (d / "table.h5").is_file()}
        else:
            folders = run_reproduction(out, args.quick, figures=figs,
                                       ranks_per_run=args.ranks_per_run,
                                       retry_failed=args.retry_failed,
                                       progress=not args.quiet, mode=args.mode,
                                       rerun_stale=args.rerun_stale)
    except (SweepError, RunDirError, FileNotFoundError) as exc:
        _say(f"viscocrack reproduce: {exc}")
        return 2
    except SweepInterrupted as exc:
        return 128 + exc.signum
    if not launcher_rank0():  # ensemble: rank 0 draws
        return 0
    nums = make_figures(folders, out, tag="(--quick)" if args.quick else "")
    print(f"figures and numbers.json in {out}")
    if nums.get("noise_cr", {}).get("message"):
        print(f"  {nums['noise_cr']['message']}")
    fit = nums.get("collapse", {}).get("fit")
    if fit:
        print(f"  collapse fit (v < {fit['vmax_cR']:g} c_R, {fit['n']} points): slope "
              f"{fit['slope']:.4g}, intercept {fit['intercept']:.4g}, R^2 {fit['r2']:.4f}, "
              f"x0 {fit['x0']:.4g} vs Griffith {fit['griffith_x0']:.4g}")
    return 0


# ---- steady ------------------------------------------------------------------------------
def _speeds(text: str) -> tuple:
    """'0.1,0.2,0.5' or 'lo:hi:n' (n evenly spaced, both ends included), in c_R."""
    if ":" in text:
        lo, hi, n = text.split(":")
        return tuple(float(v) for v in np.round(np.linspace(float(lo), float(hi), int(n)), 6))
    return tuple(float(v) for v in text.split(",") if v.strip())


def _add_steady_arguments(p: argparse.ArgumentParser) -> None:
    d = SteadyParams()
    p.add_argument("--eta0", type=float, nargs="+", default=list(d.eta0),
                   help=f"dissipations (default {' '.join(map(str, d.eta0))})")
    p.add_argument("--W", type=int, nargs="+", default=list(d.W),
                   help=f"strip widths, even (default {' '.join(map(str, d.W))})")
    p.add_argument("--speeds", default=",".join(map(str, d.speeds)),
                   help="forced speeds in c_R: a list 0.1,0.2 or a range lo:hi:n")
    p.add_argument("--delta-applied", type=float, default=d.delta_applied,
                   help=f"Delta of the applied strain (default {d.delta_applied})")
    p.add_argument("--window-widths", type=float, default=d.window_widths,
                   help=f"window length in strip widths (default {d.window_widths})")
    p.add_argument("--advance-widths", type=float, default=d.advance_widths,
                   help=f"crack advance in strip widths (default {d.advance_widths})")
    p.add_argument("--dt", type=float, default=None, help="time step (default min(0.02, dt_crit/2))")
    p.add_argument("-o", "--output", default="runs/steady", help="output folder")
    p.add_argument("--ranks-per-run", type=int, default=1, metavar="K")
    p.add_argument("--mode", choices=("auto", "serial", "mpi"), default="auto")
    p.add_argument("--retry-failed", action="store_true")
    p.add_argument("--theory", action=argparse.BooleanOptionalAction, default=True,
                   help="draw the exact linear steady state (dashed branches and v_c, "
                        "docs/steady_state.md) in steady.png (default on)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress line")


def _steady_main(args) -> int:
    """0 done, 2 bad arguments or output folder, 128 + signal when interrupted."""
    try:
        params = SteadyParams(eta0=tuple(args.eta0), W=tuple(args.W), speeds=_speeds(args.speeds),
                              delta_applied=args.delta_applied,
                              window_widths=args.window_widths,
                              advance_widths=args.advance_widths, dt=args.dt)
        curves = run_steady(params, args.output, ranks_per_run=args.ranks_per_run,
                            progress=not args.quiet, mode=args.mode,
                            retry_failed=args.retry_failed, draw_theory=args.theory)
    except (ValueError, SweepError, RunDirError) as exc:
        _say(f"viscocrack steady: {exc}")
        return 2
    except SweepInterrupted as exc:
        return 128 + exc.signum
    if not launcher_rank0():
        return 0
    print(f"steady.h5, steady.json and steady.png in {args.output}")
    for (W, eta0), c in sorted(curves.items()):
        f = c["features"]
        print(f"  W {W}, eta0 {eta0:g}: v_c = {f['v_c']} c_R, Delta_c = {f['delta_c']}, "
              f"smallest steady v = {f['v_gap']} c_R")
    return 0


# ---- lattice, decks ----------------------------------------------------------------------------
def _lattice_main(args) -> int:
    """Write a strip's data file with the checks of ``run``; 0 done, 2 bad input."""
    try:
        p = CrackParams(W=args.W, L=args.L, strain=args.strain, u_th=args.u_th,
                        grip_columns=args.grip_columns, held_columns=args.held_columns)
        out = pathlib.Path(args.output)
        if out.exists() and not args.force:
            raise RunDirError(f"{out} exists: give another file or --force to replace it")
        check_output_dir(out.parent, "folder of the data file")
        strip = build_strip(dataclasses.replace(p.strip_params(), seed_bond_type=args.crack_line))
        write_data(strip, out)
    except (ValueError, OSError) as exc:
        _say(f"viscocrack lattice: {exc}")
        return 2
    print(f"{out}: {strip.n_atoms} atoms, {strip.n_bonds} bonds, W = {p.W}, L = {p.L}, "
          f"strain {p.strain:g} (Delta {p.delta:.3f} at u_th = {p.u_th:g})")
    return 0


def _decks_main(args) -> int:
    """List the installed decks, or copy one (with the decks it includes) here."""
    folder = deck_path().parent
    decks = sorted(p for p in folder.glob("in.*.lmp"))
    if not args.copy:
        for p in decks:
            first = next((ln[1:].strip() for ln in p.read_text().splitlines()
                          if ln.startswith("#") and ln[1:].strip()), "")
            print(f"  {p.name:16s} {first}")
        print(f"in {folder}; copy one here with: viscocrack decks --copy NAME")
        return 0
    names = {p.name for p in decks}
    if args.copy not in names:
        _say(f"viscocrack decks: no deck {args.copy!r}; the decks are: {', '.join(sorted(names))}")
        return 2
    # a deck that includes another needs it beside it
    wanted = [args.copy] + (["in.strip.lmp"] if args.copy == CRACK_DECK else [])
    dest = pathlib.Path(args.to)
    for name in wanted:
        target = dest / name
        if target.exists() and not args.force:
            _say(f"viscocrack decks: {target} exists; --force replaces it")
            return 2
    try:
        make_output_dir(dest, "folder to copy the deck to")
        for name in wanted:
            shutil.copyfile(folder / name, dest / name)
    except (RunDirError, OSError) as exc:
        _say(f"viscocrack decks: {exc}")
        return 2
    print(f"copied {', '.join(wanted)} to {dest}")
    return 0


# ---- demo, info ----------------------------------------------------------------------------
def _demo_main(args) -> int:
    kw = {"np": args.np} | ({"steps": args.steps} if args.steps else {})
    out = args.output or f"runs/demo-{time.strftime('%Y%m%d-%H%M%S')}"
    try:
        summary = run_demo(DemoParams(**kw), out)
    except (ValueError, RuntimeError) as exc:
        _say(f"viscocrack demo: {exc}")
        return 2 if isinstance(exc, ValueError) else 1
    print(f"run folder: {out}")
    for key in ("delta", "broken_bonds", "crack_top_y", "strip_top_y", "wall_time_s",
                "matom_steps_per_s"):
        print(f"  {key}: {summary[key]}")
    return 0


def _info_main(args) -> int:
    """Which LAMMPS, MPI and plugin the runs use; 1 if they do not fit together."""
    import viscocrack

    print(f"viscocrack {viscocrack.__version__}")
    site = launch.site_lammps()
    try:
        build = launch.probe_lammps()
        print(f"lammps {shlex.join(build.command)}: LAMMPS {build.version} "
              f"({build.version_int}){'' if site else ', the PyPI wheel'}")
        print(f"mpi {build.mpi or 'none (a serial LAMMPS)'}")
        try:
            print(f"launcher {shlex.join(launch.launcher(2))} (for 2 ranks)")
        except RuntimeError as exc:
            print(f"launcher: none found ({exc})")
    except RuntimeError as exc:
        _say(f"viscocrack info: {exc}")
        return 1
    try:
        if site:
            _, plugin = launch.check_site_lammps()
            how = "compiled in (package VISCOCRACK)" if plugin is None else (
                f"{plugin}, built for LAMMPS {launch.plugin_build_version(plugin)}, loaded by "
                "the decks (-var plugin)")
            print(f"plugin {how}")
        else:
            print(f"lammps wheel {launch.check_lammps_version()} (plugin built for "
                  f"{viscocrack.LAMMPS_BUILD_VERSION})")
            print(f"plugin {launch.plugin_path()}, built for LAMMPS "
                  f"{launch.plugin_build_version(launch.plugin_path())}, autoloaded")
    except (launch.LammpsVersionError, FileNotFoundError) as exc:
        print(f"plugin: does not fit: {exc}")
        return 1
    for name in (launch.ENV_LMP, launch.ENV_MPIEXEC, launch.ENV_PLUGIN):
        if os.environ.get(name):
            print(f"  {name}={os.environ[name]}")
    return 0


def _add_lammps_flags(p: argparse.ArgumentParser) -> None:
    """--lmp, --mpiexec, --plugin: another LAMMPS than the wheel's (docs/cluster.md)."""
    g = p.add_argument_group("LAMMPS (default: the PyPI wheel of this environment)")
    g.add_argument("--lmp", metavar="CMD", default=None,
                   help=f"LAMMPS executable to run (sets {launch.ENV_LMP})")
    g.add_argument("--mpiexec", metavar="CMD", default=None,
                   help=f"MPI launcher, e.g. srun or 'mpirun --bind-to core'; -n N is appended "
                        f"(sets {launch.ENV_MPIEXEC})")
    g.add_argument("--plugin", metavar="FILE", default=None,
                   help=f"viscocrackplugin.so built for that LAMMPS, or {launch.BUILTIN} "
                        f"(styles compiled in) (sets {launch.ENV_PLUGIN})")


def _apply_lammps_flags(args) -> None:
    """The flags become the environment variables, so that child processes and the
    ranks of an ensemble see them too."""

    for flag, name in (("lmp", launch.ENV_LMP), ("mpiexec", launch.ENV_MPIEXEC),
                       ("plugin", launch.ENV_PLUGIN)):
        value = getattr(args, flag, None)
        if value:
            os.environ[name] = value


# ---- the parser ------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="viscocrack", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    info = sub.add_parser("info", help="show the LAMMPS, MPI and plugin the runs use")
    demo = sub.add_parser("demo", help="run the demonstration crack (plain deck in.demo.lmp)")
    demo.add_argument("-o", "--output", default=None, help="run folder (default: runs/demo-<time>)")
    demo.add_argument("--np", type=int, default=1, help="MPI ranks (mpiexec -n NP)")
    demo.add_argument("--steps", type=int, default=None, help="time steps")
    run = sub.add_parser("run", help="run the crack scene (default: the paper's 50 x 275 strip)")
    _add_param_flags(run)
    run.add_argument("--np", type=int, default=1, help="MPI ranks (mpiexec -n NP)")
    run.add_argument("-o", "--output", default=None, help="run folder (default: runs/crack-<time>)")
    run.add_argument("--overwrite", action="store_true",
                     help="replace the run in the --output folder if it holds one")
    run.add_argument("-q", "--quiet", action="store_true", help="no progress line")
    run.add_argument("--resume", metavar="RUN_DIR", default=None,
                     help="continue an interrupted run from its newest restart file "
                          "(parameters from its params.json; other flags are ignored)")
    ana = sub.add_parser("analyze", help="regenerate pictures, summary and results.h5 of a run")
    ana.add_argument("run_dir")
    ana.add_argument("-q", "--quiet", action="store_true",
                     help="no progress bar over the dump's frames")
    sw = sub.add_parser(
        "sweep", help="run or resume a sweep file (serially, or under mpiexec as an ensemble)",
        description="Run the members of a sweep file (TOML; see docs/sweeps.md), skipping the "
                    "ones already finished or failed.  Under `mpiexec -n N` the members run "
                    "in-process on groups of --ranks-per-run ranks.")
    _add_sweep_arguments(sw)
    rep = sub.add_parser(
        "reproduce", help="regenerate the paper's figures from the repro_*.toml sweeps",
        description="Run (or resume) inputs/sweeps/repro_{" + ",".join(FIGURES) + "}[_quick].toml "
                    "and draw their figures with numbers.json (docs/REPRODUCTION.md).")
    _add_reproduce_arguments(rep)
    st = sub.add_parser(
        "steady", help="the steady-state branch Delta(v) of forced cracks and its consistency "
                       "limit",
        description="Run (or resume) forced cracks (the crack line cut at v, no other bond "
                    "breaking) in a moving window for every eta0, W and v, and draw Delta(v) "
                    "with the consistency limit (docs/steady_state.md).")
    _add_steady_arguments(st)
    lat = sub.add_parser("lattice", help="write a strip's LAMMPS data file (the checks of run)")
    d = CrackParams()
    lat.add_argument("--W", type=int, default=d.W, help=f"nodes across the strip (default {d.W})")
    lat.add_argument("--L", type=int, default=d.L, help=f"nodes along it (default {d.L})")
    lat.add_argument("--strain", type=float, default=d.strain,
                     help=f"affine pre-strain eps_x (default {d.strain})")
    lat.add_argument("--u-th", type=float, default=d.u_th,
                     help=f"breaking threshold the strain must stay below (default {d.u_th})")
    lat.add_argument("--grip-columns", type=int, default=d.grip_columns,
                     help=f"columns held by each grip (default {d.grip_columns})")
    lat.add_argument("--held-columns", type=int, default=0,
                     help="bonds within this many columns of a grip get bond type 3")
    lat.add_argument("--crack-line", action="store_true",
                     help="the bonds across the centre line get bond type 2 (needs an even W)")
    lat.add_argument("-o", "--output", default="strip.data", help="data file (default strip.data)")
    lat.add_argument("--force", action="store_true", help="replace an existing file")
    dk = sub.add_parser("decks", help="list the installed LAMMPS decks, or copy one here")
    dk.add_argument("--copy", metavar="NAME", default=None, help="copy this deck (e.g. in.crack.lmp)")
    dk.add_argument("--to", default=".", help="folder to copy it to (default: here)")
    dk.add_argument("--force", action="store_true", help="replace existing files")
    for p in (info, demo, run, sw, rep, st):
        _add_lammps_flags(p)
    return parser


_COMMANDS = {"run": _run_main, "analyze": _analyze_main, "sweep": _sweep_main,
             "reproduce": _reproduce_main, "steady": _steady_main, "lattice": _lattice_main,
             "decks": _decks_main, "demo": _demo_main, "info": _info_main}


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    _apply_lammps_flags(args)
    return _COMMANDS[args.command](args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
