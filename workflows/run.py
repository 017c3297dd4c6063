"""Running one crack run, the one way every caller does it (``viscocrack run``, the
sweeps serial and MPI, the reproduction): its folder, the data file, LAMMPS (a child
``lmp`` or ``mpiexec -n N lmp``, or in this process on an MPI communicator), the
record of its parts in ``run.json``, and its report.

Examples
--------
>>> from viscocrack.workflows.params import CrackParams
>>> s = run_crack(CrackParams(W=20, L=40, strain=0.06, tmax=100.0, dump_every=0),
...               tmp_dir / "demo", progress=False)                  # doctest: +SKIP
>>> s["broken_bonds"] > 0                                            # doctest: +SKIP
True
"""

from __future__ import annotations

import contextlib
import os
import pathlib
import sys
import time

from viscocrack.analysis.files import write_json

from . import launch
from .deck import CRACK_DECK, crack_deck_args, deck_path, parse_thermo
from .lattice import build_strip
from .datafile import write_data
from .params import CrackParams
from .report import write_report
from .rundir import (RunDirError, end_segment, latest_restart, prepare_run_dir, read_params,
                     run_logs, start_segment, truncate_after)

__all__ = ["run_crack", "resume_crack", "explain_failure", "RunFailed"]


class RunFailed(RuntimeError):
    """LAMMPS stopped with an error; the files written so far are kept."""


class _Progress:
    """One status line: time, tip position against the strip, broken bonds, time left.

    The time left is estimated from the tip's advance per wall second over the last
    part of the run (the crack is what decides when the run ends); before the crack
    moves, from LAMMPS's own estimate for the time limit."""

    def __init__(self, length: float, y0: float, stream=sys.stderr):
        self.length, self.y0, self.stream = length, y0, stream
        self.tty = stream.isatty()
        self.hist: list[tuple[float, float]] = []
        self.t0 = time.perf_counter()
        self.last_print = 0.0

    def line(self, text: str) -> None:
        row = parse_thermo(text)
        if row is None:
            return
        now = time.perf_counter() - self.t0
        crack = max(0.0, row["v_tip"] - self.y0) if row["v_tip"] > -1e299 else 0.0
        self.hist.append((now, crack))
        eta = row["CPULeft"]
        back = [h for h in self.hist if h[0] >= now - 10.0]
        if len(back) > 2 and back[-1][1] > back[0][1]:
            rate = (back[-1][1] - back[0][1]) / (back[-1][0] - back[0][0] + 1e-9)
            eta = min(eta, (self.length - crack) / rate)
        frac = min(1.0, crack / self.length)
        bar = "#" * int(30 * frac) + "-" * (30 - int(30 * frac))
        msg = (f"[{bar}] crack {crack:6.1f}/{self.length:.0f} a  t = {row['Time']:8.1f}  "
               f"broken {int(row['c_kb[3]']):6d}  left ~{eta:5.0f} s")
        if self.tty:
            print("\r" + msg, end="", file=self.stream, flush=True)
        elif now - self.last_print > 5.0:
            print(msg, file=self.stream, flush=True)
            self.last_print = now

    def close(self) -> None:
        if self.tty:
            print(file=self.stream)


def run_crack(params: CrackParams, outdir: str | os.PathLike | None = None, *, np: int = 1,
              comm=None, progress: bool = True, analyze: bool = True,
              overwrite: bool = False) -> dict | None:
    """Run the crack scene into a new run folder and write its report.

    Parameters
    ----------
    params : CrackParams
        The scene (validated: bad values raised before anything is written).
    outdir : path, optional
        Run folder: new or empty (default: a new folder under ``./runs/``).  A
        folder that holds a run is refused unless ``overwrite``.
    np : int
        MPI ranks of a child LAMMPS (``mpiexec -n np lmp``); 1 <= np <= the cores
        of this machine.
    comm : mpi4py communicator, optional
        Run LAMMPS in this process on ``comm`` instead (MPI ensembles); the folder
        must have been prepared by rank 0 of ``comm`` (:func:`prepare_inputs`).
    progress : bool
        Show the status line on stderr (child runs).
    analyze : bool
        Write crack.png, velocity.png, summary.json and results.h5 afterwards.
    overwrite : bool
        Replace the run files of a folder that holds a run.

    Returns
    -------
    dict or None
        The summary (also in ``summary.json``), or ``run.json``'s totals if not
        ``analyze``; None on the ranks of ``comm`` other than 0.
    """
    _check_np(np)
    if comm is None:
        out = prepare_run_dir(outdir, overwrite=overwrite)
        strip = prepare_inputs(params, out)
    else:
        out = pathlib.Path(outdir)
        strip = build_strip(params.strip_params())
    cmdargs = crack_deck_args(params, strip)
    return _launch(params, out, strip, cmdargs, "log.lammps", np=np, comm=comm,
                   progress=progress, analyze=analyze, resumed_from=None)


def prepare_inputs(params: CrackParams, out: pathlib.Path):
    """Write the files a crack run reads before LAMMPS starts; returns the strip."""
    strip = build_strip(params.strip_params())
    write_data(strip, out / "strip.data")
    write_json(out / "params.json", params.as_dict())
    return strip


def resume_crack(outdir: str | os.PathLike, *, np: int = 1, progress: bool = True,
                 analyze: bool = True) -> dict:
    """Continue an interrupted crack run from its newest readable restart file.

    The run goes on from that file's step and runs only the steps left (to its time
    limit or until the crack reaches the far edge).  Events and dump frames written
    after that step are dropped first (they are computed again), the log goes to
    ``log.resume.N.lammps``, ``run.json`` gets one more part, and the report covers
    the whole run (every log part).

    Raises
    ------
    RunDirError
        The folder is not a run, its ``params.json`` is unreadable, it has no readable
        restart file, or the run had already finished.
    """
    _check_np(np)
    out = pathlib.Path(outdir)
    params = read_params(out)
    logs = run_logs(out)
    if logs and "viscocrack: done" in logs[-1].read_text(errors="replace"):
        raise RunDirError(f"the run in {out} has finished ({logs[-1].name} ends with "
                          "'viscocrack: done'): nothing to resume; `viscocrack analyze` "
                          "redraws its report")
    found = latest_restart(out)
    if found is None:
        raise RunDirError(f"{out} has no readable restart file (crack.restart.a/b) to resume "
                          "from: the run stopped before its first restart; run it again")
    restart, step = found
    truncate_after(out, step)
    strip = build_strip(params.strip_params())
    log = f"log.resume.{len(list(out.glob('log.resume.*.lammps'))) + 1}.lammps"
    cmdargs = crack_deck_args(params, strip, restart=restart.name)
    return _launch(params, out, strip, cmdargs, log, np=np, comm=None, progress=progress,
                   analyze=analyze, resumed_from=(restart.name, step))


def _check_np(np) -> None:
    # a launcher of one's own (srun, mpirun: VISCOCRACK_MPIEXEC) may reach other nodes
    cores = 1 << 30 if launch.launcher_given() else (os.cpu_count() or 1)
    if isinstance(np, bool) or not isinstance(np, int) or not 1 <= np <= cores:
        raise ValueError(f"np = {np!r} is out of range: need an integer 1 <= np <= {cores} "
                         "(the cores of this machine; more ranks than cores run hundreds of "
                         "times slower)")


def _launch(params, out, strip, cmdargs, log, *, np, comm, progress, analyze, resumed_from):
    if params.dt_force and params.dt > params.dt_crit and (comm is None or comm.Get_rank() == 0):
        print(f"WARNING: dt = {params.dt} exceeds dt_crit = {params.dt_crit:.4f}; running anyway "
              "(dt_force)", file=sys.stderr)
    leader = comm is None or comm.Get_rank() == 0
    if leader:
        start_segment(out, log=log, n_atoms=strip.n_atoms,
                      np=np if comm is None else comm.Get_size(), resumed_from=resumed_from)
    t0 = time.perf_counter()
    if comm is None:
        _run_child(params, out, strip, cmdargs, log, np, progress, append=resumed_from is not None)
    else:
        _run_inprocess(params, out, cmdargs, log, comm)
    if not leader:
        return None
    info = end_segment(out, time.perf_counter() - t0)
    if not analyze:
        return info
    summary = write_report(out)
    summary["run_dir"] = str(out)
    return summary


def _run_child(params, out, strip, cmdargs, log, np, progress, append):
    # VISCOCRACK_LMP / VISCOCRACK_MPIEXEC if given (docs/cluster.md), else the wheel's
    cmd = [*launch.lammps_command(np), "-in", str(deck_path(CRACK_DECK)), "-log", log,
           "-nocite", *cmdargs, "-var", "nprocs", str(np), *launch.deck_plugin_args()]
    y = strip.positions[:, 1]
    bar = _Progress(float(y.max() - y.min()), float(y.min())) if progress else None
    try:
        rc = launch.stream_child(cmd, out, out / "lammps.out", append=append,
                                 on_line=bar.line if bar else None)
    finally:
        if bar is not None:
            bar.close()
    if rc != 0:
        raise RunFailed(explain_failure((out / "lammps.out").read_text(errors="replace"),
                                        params, out, rc))


def _chdir(d: pathlib.Path, timeout: float = 30.0) -> None:
    """chdir into a folder another rank just made (a network file system may show it
    late)."""
    t0 = time.perf_counter()
    while True:
        try:
            os.chdir(d)
            return
        except FileNotFoundError:
            if time.perf_counter() - t0 > timeout:
                raise
            time.sleep(0.1)


def _run_inprocess(params, out, cmdargs, log, comm):
    """LAMMPS on ``comm`` in this process; every rank raises RunFailed alike.  An
    ``MPIAbortException`` (an error on one rank only: the others are stuck inside
    LAMMPS) is raised on as it is, for the caller to abort."""
    home = os.getcwd()
    error = None
    _chdir(out)  # the deck writes events.txt and restarts here: on every rank
    lmp = None
    try:
        lmp = launch.open_lammps(["-screen", "lammps.out", *cmdargs, "-var", "nprocs",
                                  str(comm.Get_size())], comm=comm, log=out / log)
        lmp.file(str(deck_path(CRACK_DECK)))
    except Exception as exc:   # noqa: BLE001 - reported below, on every rank
        if type(exc).__name__ == "MPIAbortException" and comm.Get_size() > 1:
            raise
        error = exc
    finally:
        if lmp is not None:
            with contextlib.suppress(Exception):
                lmp.close()
        os.chdir(home)
    errors = [e for e in comm.allgather(None if error is None else f"{type(error).__name__}: "
                                        f"{error}") if e]
    if errors:
        screen = (out / "lammps.out").read_text(errors="replace") if (out / "lammps.out").is_file() else ""
        raise RunFailed(explain_failure(screen + "\n" + errors[0], params, out))


def explain_failure(text: str, params: CrackParams, out: pathlib.Path, rc: int = 1) -> str:
    """Why LAMMPS stopped (``text``: its screen output or error), in words, with what
    to change."""
    tail = "\n".join(text.splitlines()[-5:])
    hint = (f"dt = {params.dt}, eta0 = {params.eta0}, {params.integrator} dt_crit = "
            f"{params.dt_crit:.4f}: try a smaller dt")
    if "Fix halt condition for fix-id runaway" in text:
        return (f"the run blew up: its energy books drifted by more than 10 % or turned NaN "
                f"({hint}); files written so far are kept in {out}:\n{tail}")
    if "Bond atoms" in text and "missing" in text:
        return (f"the run blew up: atoms of an intact bond flew apart beyond the ghost cutoff "
                f"({hint}); files written so far are kept in {out}:\n{tail}")
    return f"LAMMPS exited with {rc}; files kept in {out}:\n{tail}"
