"""The progress line of a sweep: done, failed, running, time left."""

from __future__ import annotations

import math
import sys
import threading
import time

from .common import FINISHED


# ---- progress ---------------------------------------------------------------------------
def _hms(s: float) -> str:
    s = int(round(s))
    if s >= 3600:
        return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"
    return f"{s // 60}:{s % 60:02d}"


class SweepProgress:
    """Members done / failed / running / pending and time left, on one line of stderr
    (redrawn in place on a terminal; a line every ``every`` seconds otherwise), with a
    line for every member that ends."""

    def __init__(self, name: str, total: int, slots: int, *, enabled: bool = True,
                 stream=None, every: float = 30.0):
        self.name, self.total, self.slots = name, total, max(1, slots)
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.tty = enabled and self.stream.isatty()
        self.every = every
        self.done = self.failed = 0
        self.running: dict[str, float] = {}
        self.times: list[float] = []     # member wall times seen in this sweep run
        self.prior: list[float] = []     # wall_time_s of members finished before
        self.t0 = time.perf_counter()
        self.last = -math.inf
        self.lock = threading.RLock()
        self._stop = threading.Event()
        self._thread = None

    @property
    def pending(self) -> int:
        return self.total - self.done - self.failed - len(self.running)

    def time_left(self) -> float | None:
        times = self.times or self.prior
        if not times:
            return None
        mean = sum(times) / len(times)
        now = time.perf_counter()
        work = self.pending * mean + sum(max(mean - (now - t), 0.0) for t in self.running.values())
        return work / self.slots

    def line(self) -> str:
        n = self.done + self.failed
        frac = n / self.total if self.total else 1.0
        bar = "#" * int(24 * frac) + "-" * (24 - int(24 * frac))
        left = self.time_left()
        return (f"sweep {self.name} [{bar}] {n}/{self.total}: done {self.done}, failed "
                f"{self.failed}, running {len(self.running)}, pending {self.pending}; "
                f"elapsed {_hms(time.perf_counter() - self.t0)}, left "
                + (f"~{_hms(left)}" if left is not None else "?"))

    def _emit(self, text: str | None = None, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if self.tty:
            if text:
                print("\r\x1b[K" + text, file=self.stream)
            print("\r\x1b[K" + self.line(), end="", file=self.stream, flush=True)
        else:
            if text:
                print(text, file=self.stream, flush=True)
            if force or now - self.last >= self.every:
                print(self.line(), file=self.stream, flush=True)
                self.last = now

    def note(self, text: str) -> None:
        """A message the user must see (a damaged file, stale members): printed even
        without the progress line."""
        with self.lock:
            if self.enabled:
                self._emit(text)
            else:
                print(text, file=self.stream, flush=True)

    def start(self, mid: str) -> None:
        with self.lock:
            self.running[mid] = time.perf_counter()
            self._emit()

    def finish(self, mid: str, status: str, text: str) -> None:
        with self.lock:
            t = self.running.pop(mid, None)
            if t is not None:
                self.times.append(time.perf_counter() - t)
                text = f"{text}  ({_hms(self.times[-1])})"
            if status == FINISHED:
                self.done += 1
            else:
                self.failed += 1
            self._emit(text)

    def tick(self) -> None:
        with self.lock:
            if self.tty:
                self._emit()
            elif time.perf_counter() - self.last >= self.every:
                self._emit()

    def __enter__(self):
        if self.enabled:
            self._thread = threading.Thread(target=self._run, name="sweep-progress", daemon=True)
            self._thread.start()
        return self

    def _run(self):
        while not self._stop.wait(1.0):
            self.tick()

    def __exit__(self, *exc):
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        with self.lock:
            self._emit(force=not self.tty)
            if self.tty:
                print(file=self.stream, flush=True)


def headline(error: str) -> str:
    """The telling line of an error message: LAMMPS's ERROR line if there is one."""
    lines = [ln.strip() for ln in error.splitlines() if ln.strip()]
    for ln in lines:
        if "ERROR" in ln:
            return ln[ln.index("ERROR"):][:200]
    return lines[0][:200] if lines else ""


