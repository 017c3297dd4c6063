"""Ensemble mode: under ``mpiexec -n N`` the ranks split into groups of k, each
group runs members in-process on its own communicator, and rank 0 hands them out."""

from __future__ import annotations

import contextlib
import os
import sys
import threading
import time
import traceback

from ..run import RunFailed, run_crack
from .book import Book
from .common import FAILED, FINISHED, SweepError
from .progress import SweepProgress
from .spec import Member, Sweep
from .store import finalize, member_dir, prepare_member, record_from_disk, work_dir, write_failed
from .table import write_table

# ---- ensemble mode ------------------------------------------------------------------------
TAG_ASK, TAG_TASK, TAG_GROUP = 701, 702, 703
_POLL = 0.005


def under_mpi() -> bool:
    """Started by mpiexec/srun (MPICH, Open MPI, PMIx): run in-process on MPI."""
    return any(v in os.environ for v in ("PMI_RANK", "PMI_SIZE", "PMIX_RANK",
                                         "OMPI_COMM_WORLD_SIZE", "MPI_LOCALNRANKS"))


def launcher_rank0() -> bool:
    """True unless mpiexec/srun started this process as a rank other than 0."""
    return all(os.environ.get(v, "0") in ("", "0")
               for v in ("PMI_RANK", "PMIX_RANK", "OMPI_COMM_WORLD_RANK"))


def _wait_message(comm, source: int, tag: int):
    while not comm.iprobe(source=source, tag=tag):
        time.sleep(_POLL)
    return comm.recv(source=source, tag=tag)


def _wait_request(req) -> None:
    while not req.Test():
        time.sleep(_POLL)


def _run_inprocess(sweep: Sweep, m: Member, sub, world) -> dict | None:
    """One member on the group's communicator ``sub``; returns the result on the
    group's rank 0 (None elsewhere)."""
    leader = sub.Get_rank() == 0
    work, final = work_dir(sweep.output, m.id), member_dir(sweep.output, m.id)
    stage = "run"
    try:
        run_crack(m.params, work, comm=sub, progress=False)
    except RunFailed as exc:          # raised alike on every rank of the group
        error = exc
    except Exception as exc:          # noqa: BLE001 - the member fails, not the ensemble
        if type(exc).__name__ == "MPIAbortException" and sub.Get_size() > 1:
            # an error on one rank: the others of the group are stuck in LAMMPS and
            # only MPI_Abort ends them; record the member as failed first
            msg = f"{type(exc).__name__}: {exc}"
            with contextlib.suppress(Exception):
                write_failed(work, m, "run", exc)
                finalize(work, final)
            print(f"sweep {sweep.name}: member {m.id} stopped LAMMPS on one rank ({msg}); "
                  "aborting the ensemble: rerun to resume, the member is recorded as failed",
                  file=sys.stderr, flush=True)
            world.Abort(3)
        error, stage = exc, "report"  # run_crack's leader-only part: the report
    else:
        error = None
    if not leader:
        return None
    if error is not None:
        msg = write_failed(work, m, stage, error, str(error).replace(str(work), str(final))
                           if isinstance(error, RunFailed) else None)
        finalize(work, final)
        return {"status": FAILED, "summary": None, "error": msg}
    finalize(work, final)
    return record_from_disk(final, FINISHED)


def run_ensemble(sweep: Sweep, k: int, retry_failed: bool, progress: bool,
                  rerun_stale: bool = False) -> None:
    from mpi4py import MPI  # before lammps (the wheel's liblammps needs MPICH loaded)

    world = MPI.COMM_WORLD
    rank, size = world.Get_rank(), world.Get_size()
    if k < 1 or size % k:
        raise SweepError(f"--ranks-per-run {k} does not divide the {size} MPI ranks: "
                         f"use mpiexec -n N with N a multiple of {k}")
    n_groups = size // k
    threads_ok = MPI.Query_thread() == MPI.THREAD_MULTIPLE
    # without MPI_THREAD_MULTIPLE rank 0's group only manages (its ranks idle)
    dedicated = n_groups > 1 and not threads_ok
    slots = n_groups - 1 if dedicated else n_groups
    bar = SweepProgress(sweep.name, len(sweep.members), slots,
                        enabled=progress and rank == 0)
    book = Book(sweep, retry_failed, bar, rerun_stale) if rank == 0 else None
    err = None
    if rank == 0:
        try:
            book.open()
        except Exception as exc:  # noqa: BLE001 - every rank must hear about it
            err = exc
    err_msg = world.bcast(None if err is None else str(err), root=0)
    if err_msg is not None:
        if book is not None:
            book.close()
        if err is not None:
            raise err
        raise SweepError(err_msg)
    if dedicated and rank == 0:
        bar.note(f"sweep {sweep.name}: MPI without MPI_THREAD_MULTIPLE: rank 0's group of {k} "
                 "only hands out members")
    color = rank // k
    sub = world.Split(color, rank)
    leader = sub.Get_rank() == 0
    index = {m.id: m for m in sweep.members}
    manager = None
    try:
        with bar:
            if rank == 0 and n_groups > 1:
                manager = _Manager(book, world, [g * k for g in range(1, n_groups)])
                if threads_ok:
                    manager.start()
            if dedicated and rank == 0:
                manager.serve()
            elif not (dedicated and color == 0):
                result, current = None, None
                while True:
                    if leader:
                        if rank == 0:
                            if current is not None:
                                book.record(current, result)
                            current = book.next()
                        else:
                            world.send((_mid(current), result), dest=0, tag=TAG_ASK)
                            mid = _wait_message(world, 0, TAG_TASK)
                            current = None if mid is None else index[mid]
                        result = None
                        if current is not None:
                            result = _prepare_or_fail(sweep, current, k)
                            if result is not None:
                                continue  # could not even set it up: report, ask again
                        for r in range(1, sub.Get_size()):
                            sub.send(_mid(current), dest=r, tag=TAG_GROUP)
                    else:
                        mid = _wait_message(sub, 0, TAG_GROUP)
                        current = None if mid is None else index[mid]
                    if current is None:
                        break
                    result = _run_inprocess(sweep, current, sub, world)
            if manager is not None:
                manager.join()
            if rank == 0:
                write_table(sweep, book.records)
            _wait_request(world.Ibarrier())  # idle ranks sleep instead of spinning
        sub.Free()
    finally:
        if book is not None:
            book.close()


def _prepare_or_fail(sweep: Sweep, m: Member, k: int) -> dict | None:
    """Set up a member's work folder on the group leader; a failure there fails the
    member (recorded) instead of the whole ensemble."""
    work, final = work_dir(sweep.output, m.id), member_dir(sweep.output, m.id)
    try:
        prepare_member(sweep, m, work, lammps_inputs=True, ranks=k)
        return None
    except Exception as exc:
        work.mkdir(parents=True, exist_ok=True)
        msg = write_failed(work, m, "prepare", exc)
        finalize(work, final)
        return {"status": FAILED, "summary": None, "error": msg}


def _mid(m: Member | None) -> str | None:
    return None if m is None else m.id


class _Manager:
    """Rank 0's thread that hands members to the remote group leaders."""

    def __init__(self, book: Book, world, leaders: list[int]):
        self.book, self.world, self.leaders = book, world, set(leaders)
        self.index = {m.id: m for m in book.sweep.members}
        self.thread = None

    def start(self) -> None:
        self.thread = threading.Thread(target=self._guarded, name="sweep-manager", daemon=True)
        self.thread.start()

    def join(self) -> None:
        if self.thread is not None:
            self.thread.join()

    def _guarded(self) -> None:
        try:
            self.serve()
        except BaseException:  # noqa: BLE001 - a dead manager would hang every group
            traceback.print_exc()
            sys.stderr.flush()
            self.world.Abort(4)

    def serve(self) -> None:
        from mpi4py import MPI

        status = MPI.Status()
        active = set(self.leaders)
        while active:
            if not self.world.iprobe(source=MPI.ANY_SOURCE, tag=TAG_ASK, status=status):
                time.sleep(_POLL)
                continue
            src = status.Get_source()
            done_id, result = self.world.recv(source=src, tag=TAG_ASK)
            if done_id is not None:
                self.book.record(self.index[done_id], result)
            nxt = self.book.next()
            self.world.send(None if nxt is None else nxt.id, dest=src, tag=TAG_TASK)
            if nxt is None:
                active.discard(src)


