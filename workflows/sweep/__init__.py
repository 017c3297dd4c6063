"""Sweeps: many crack runs from one file, serially or as an MPI ensemble, resumable.

A sweep file (TOML, or YAML with PyYAML installed) names the members: a ``[base]``
of :class:`~viscocrack.workflows.params.CrackParams` fields shared by all, a
``[grid]`` of field -> list (the cartesian product; several ``[[grid]]`` tables: the
union of their products), and ``[[member]]`` tables of explicit extra members (see
``docs/sweeps.md``)::

    [sweep]
    name = "tiny"
    output = "runs/sweeps/tiny"      # relative to the current folder

    [base]
    L = 30
    tmax = 300.0
    dump_every = 0

    [grid]
    W = [12, 14, 16]
    strain = [0.07]

Each member gets a stable id, a hash of its resolved parameters (reordering the file
or writing a default explicitly reruns nothing), and the folder
``OUTPUT/members/<id>/``.  A member runs in ``OUTPUT/.work/<id>/``; when it is done
(``summary.json``, ``results.h5``, pictures written) or has failed (``failed.json``
with the message and traceback) the folder is synced and *renamed* to
``members/<id>/`` in one step, so a member folder is always complete and a killed
sweep leaves only ``.work/`` behind, which the next run clears and redoes.
``OUTPUT/table.h5`` (and ``table.csv``) gather one row per member; the manager
rewrites them atomically after every finished or failed member.

Serial mode (``viscocrack sweep FILE``) runs each member with
:func:`~viscocrack.workflows.run.run_crack` (LAMMPS as a child process, on
``--ranks-per-run`` ranks).  Ensemble mode (``mpiexec -n N viscocrack sweep FILE
--ranks-per-run k``) splits the N ranks into N/k groups; each group runs members
with LAMMPS in-process on its own sub-communicator, and a manager thread on rank 0
hands members out to group leaders as they ask for work.
"""

from __future__ import annotations

import os
import pathlib

from ..rundir import RunDirError, check_output_dir
from .common import FAILED, FINISHED, PENDING, SweepError, SweepInterrupted
from .ensemble import launcher_rank0, run_ensemble, under_mpi
from .progress import SweepProgress
from .serial import run_serial
from .spec import Member, Sweep, deck_fingerprint, load_sweep, member_id
from .store import member_states
from .table import read_table, write_table

__all__ = ["FAILED", "FINISHED", "PENDING", "Member", "Sweep", "SweepError", "SweepInterrupted",
           "SweepProgress", "deck_fingerprint", "launcher_rank0", "load_sweep", "member_id",
           "member_states", "read_table", "run_sweep", "write_table"]


def run_sweep(path: str | os.PathLike, ranks_per_run: int = 1, retry_failed: bool = False,
              progress: bool = True, *, output: str | os.PathLike | None = None,
              mode: str = "auto", rerun_stale: bool = False) -> pathlib.Path:
    """Run (or resume) a sweep; returns its output folder (``table.h5`` in it).

    Parameters
    ----------
    path : path
        The sweep file.
    ranks_per_run : int
        MPI ranks of each member: serial mode runs ``mpiexec -n k lmp`` per member;
        ensemble mode splits the job's ranks into groups of k.
    retry_failed : bool
        Rerun members recorded as failed (default: keep their record).
    progress : bool
        Progress line on stderr (rank 0).
    output : path, optional
        Output folder instead of the file's ``[sweep] output``.
    mode : "auto" | "serial" | "mpi"
        "auto": ensemble mode when started by mpiexec (PMI variables), else serial.
    rerun_stale : bool
        Rerun finished members that ran with another ``in.crack.lmp`` than the
        installed one (default: keep them and say so; see :func:`deck_fingerprint`).

    Raises
    ------
    SweepError
        A bad sweep file or setup, before anything runs.
    SweepInterrupted
        SIGINT/SIGTERM in serial mode (finished members are kept; rerun to resume).
    """
    if not isinstance(ranks_per_run, int) or ranks_per_run < 1:
        raise SweepError(f"ranks_per_run = {ranks_per_run!r} is out of range: need an integer >= 1")
    if mode not in ("auto", "serial", "mpi"):
        raise SweepError(f"mode = {mode!r}: need 'auto', 'serial' or 'mpi'")
    sweep = load_sweep(path, output)
    try:
        check_output_dir(sweep.output, "sweep output folder")
    except RunDirError as exc:
        raise SweepError(str(exc)) from None
    if mode == "mpi" or (mode == "auto" and under_mpi()):
        run_ensemble(sweep, ranks_per_run, retry_failed, progress, rerun_stale)
    else:
        run_serial(sweep, ranks_per_run, retry_failed, progress, rerun_stale)
    return sweep.output
