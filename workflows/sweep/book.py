"""The sweep's bookkeeping on rank 0: which member runs next, and the record of
the ones done."""

from __future__ import annotations

import contextlib
import os
import pathlib
import shutil
import sys
import threading

from viscocrack.analysis.files import atomic_write

from ..rundir import RunDirError, make_output_dir
from .common import FAILED, FINISHED, PENDING, SweepError
from .progress import SweepProgress, headline
from .spec import Member, Sweep, deck_fingerprint
from .store import (BrokenRecord, finalize, member_deck, member_dir, member_state, prepare_member,
                    record_from_disk, work_dir, write_failed)
from .table import write_table


# ---- the sweep's bookkeeping (the manager) ------------------------------------------------
class Book:
    """The manager's view: records, the queue of members to run, the table."""

    def __init__(self, sweep: Sweep, retry_failed: bool, progress: SweepProgress | None,
                 rerun_stale: bool = False):
        self.sweep = sweep
        self.out = sweep.output
        self.retry_failed = retry_failed
        self.rerun_stale = rerun_stale
        self.records: dict[str, dict] = {}
        self.queue: list[Member] = []
        self.progress = progress
        self.lock = threading.RLock()
        self.lockfile = None

    # -- start: lock the folder, clear what a killed run left, read what is done --
    def open(self) -> None:
        out = self.out
        try:
            make_output_dir(out, "sweep output folder")
        except RunDirError as exc:
            raise SweepError(str(exc)) from None
        self._lock()
        work = out / ".work"
        if work.exists():
            shutil.rmtree(work)
        for stale in out.glob(".*.tmp"):  # a table or file copy a kill cut short
            stale.unlink(missing_ok=True)
        (out / "members").mkdir(exist_ok=True)
        atomic_write(out / ("sweep" + (self.sweep.path.suffix or ".toml")),
                     lambda p: pathlib.Path(p).write_text(self.sweep.text), sync=True)
        deck = deck_fingerprint()
        stale = []
        for m in self.sweep.members:
            d = member_dir(out, m.id)
            state = member_state(d)
            if state is None:  # a member folder with neither marker: not ours to trust
                shutil.rmtree(d)
                state = PENDING
            if state == FINISHED and member_deck(d) != deck:
                stale.append(m.id)
            if (state == FAILED and self.retry_failed) or (
                    state == FINISHED and self.rerun_stale and m.id in stale):
                trash = work_dir(out, m.id + ".old")
                trash.parent.mkdir(exist_ok=True)
                os.rename(d, trash)
                shutil.rmtree(trash)
                state = PENDING
            if state != PENDING:
                try:
                    self.records[m.id] = record_from_disk(d, state)
                except BrokenRecord as exc:   # damaged by hand or by the disk: run it again
                    self._note(f"sweep {self.sweep.name}: member {m.id}: {exc}; it runs again")
                    trash = work_dir(out, m.id + ".old")
                    trash.parent.mkdir(exist_ok=True)
                    os.rename(d, trash)
                    shutil.rmtree(trash)
                    state = PENDING
            if state == PENDING:
                self.queue.append(m)
        kept = [s for s in stale if s in self.records]
        if kept:
            msg = (f"sweep {self.sweep.name}: {len(kept)} finished member(s) ran with another "
                   f"in.crack.lmp than this one, or did not record it (deck {deck}; e.g. "
                   f"{kept[0]}); their results are kept -- rerun them with --rerun-stale")
            self._note(msg)
        if self.progress is not None:
            for rec in self.records.values():
                if rec["status"] == FINISHED:
                    self.progress.done += 1
                    wall = (rec["summary"] or {}).get("wall_time_s")
                    if isinstance(wall, (int, float)):
                        self.progress.prior.append(float(wall))
                else:
                    self.progress.failed += 1
        write_table(self.sweep, self.records)
        # members CrackParams refused fail here, before anything runs
        for m in [m for m in self.queue if m.error is not None]:
            self.queue.remove(m)
            work = work_dir(out, m.id)
            prepare_member(self.sweep, m, work, lammps_inputs=False)
            write_failed(work, m, "validate", None, m.error)
            finalize(work, member_dir(out, m.id))
            self.record(m, {"status": FAILED, "summary": None, "error": m.error})

    def _note(self, msg: str) -> None:
        if self.progress is not None:
            self.progress.note(msg)
        else:
            print(msg, file=sys.stderr)

    def _lock(self) -> None:
        import fcntl

        f = open(self.out / ".lock", "a+")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.seek(0)
            who = f.read().strip()
            f.close()
            raise SweepError(f"another sweep is running in {self.out} ({who}); wait for it "
                             "or stop it") from None
        f.seek(0)
        f.truncate()
        f.write(f"pid {os.getpid()} on {os.uname().nodename}\n")
        f.flush()
        self.lockfile = f

    def close(self) -> None:
        with contextlib.suppress(OSError):
            (self.out / ".work").rmdir()  # only if empty: nothing is left half-done
        if self.lockfile is not None:
            self.lockfile.close()
            self.lockfile = None

    def next(self) -> Member | None:
        with self.lock:
            if not self.queue:
                return None
            m = self.queue.pop(0)
            if self.progress is not None:
                self.progress.start(m.id)
            return m

    def record(self, m: Member, result: dict) -> None:
        with self.lock:
            self.records[m.id] = result
            write_table(self.sweep, self.records)
            if self.progress is not None:
                s = result["status"]
                msg = f"  {m.id} {s:8s} {m.label}"
                summ = result.get("summary") or {}
                if s == FINISHED and summ.get("terminal_velocity_cR") is not None:
                    msg += f"  v = {summ['terminal_velocity_cR']:.3f} c_R"
                if s == FAILED:
                    msg += "  " + headline(result.get("error") or "")
                self.progress.finish(m.id, s, msg)


