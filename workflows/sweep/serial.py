"""Serial mode: members one by one, each a child LAMMPS on ``--ranks-per-run``
ranks; SIGINT/SIGTERM end the child and keep what finished."""

from __future__ import annotations

import contextlib
import signal
import threading

from ..launch import terminate_descendants
from ..run import run_crack
from .book import Book
from .common import FAILED, FINISHED, SweepInterrupted
from .progress import SweepProgress
from .spec import Sweep
from .store import finalize, member_dir, prepare_member, record_from_disk, work_dir, write_failed


# ---- serial mode --------------------------------------------------------------------------
class _Interrupts:
    """SIGINT/SIGTERM: end the child LAMMPS, then raise SweepInterrupted (deferred
    while a member folder is being finalized or the table written)."""

    def __init__(self):
        self.signum: int | None = None
        self._defer = 0
        self._old = {}

    def install(self) -> None:
        if threading.current_thread() is not threading.main_thread():
            return
        for s in (signal.SIGINT, signal.SIGTERM):
            self._old[s] = signal.signal(s, self._handler)

    def restore(self) -> None:
        for s, h in self._old.items():
            signal.signal(s, h)
        self._old = {}

    def _handler(self, signum, frame):
        self.signum = signum
        terminate_descendants()
        if not self._defer:
            raise SweepInterrupted(signum)

    @contextlib.contextmanager
    def critical(self):
        self._defer += 1
        try:
            yield
        finally:
            self._defer -= 1
        if self.signum is not None and not self._defer:
            raise SweepInterrupted(self.signum)


def run_serial(sweep: Sweep, k: int, retry_failed: bool, progress: bool,
                rerun_stale: bool = False) -> None:
    intr = _Interrupts()
    bar = SweepProgress(sweep.name, len(sweep.members), 1, enabled=progress)
    book = Book(sweep, retry_failed, bar, rerun_stale)
    intr.install()
    try:
        with intr.critical():
            book.open()
        with bar:
            while (m := book.next()) is not None:
                work, final = work_dir(sweep.output, m.id), member_dir(sweep.output, m.id)
                prepare_member(sweep, m, work, lammps_inputs=False, ranks=k)
                try:
                    run_crack(m.params, work, np=k, progress=False)
                    failed = None
                except SweepInterrupted:
                    raise
                except Exception as exc:
                    if intr.signum is not None:  # LAMMPS died of our signal
                        raise SweepInterrupted(intr.signum) from None
                    failed = exc
                with intr.critical():
                    if failed is not None:
                        msg = write_failed(work, m, "run", failed,
                                            f"{type(failed).__name__}: {failed}"
                                            .replace(str(work), str(final)))
                        finalize(work, final)
                        book.record(m, {"status": FAILED, "summary": None, "error": msg})
                    else:
                        finalize(work, final)
                        book.record(m, record_from_disk(final, FINISHED))
    except SweepInterrupted:
        bar.note(f"sweep {sweep.name}: interrupted; rerun to resume (finished members are kept)")
        raise
    finally:
        intr.restore()
        book.close()


