"""Running the crack scene: data file, LAMMPS (one process or ``mpiexec -n N``), live
progress, and the run folder with its pictures, summary and HDF5 results."""

from __future__ import annotations

import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import time

from . import lammps_env
from .demo import deck_path
from .lattice import build_strip, write_data
from .scene import CrackParams

__all__ = ["run_crack", "new_run_dir", "last_step", "first_step", "run_logs", "latest_restart",
           "explain_failure", "RunFailed"]

THERMO_COLUMNS = ("Step", "Time", "KinEng", "E_bond", "c_kb[1]", "c_kb[2]", "c_kb[3]",
                  "f_seed[1]", "f_seed[2]", "v_tip", "v_wnoise", "CPULeft")


class RunFailed(RuntimeError):
    """LAMMPS stopped with an error; the files written so far are kept."""


def new_run_dir(base: str | os.PathLike = "runs", prefix: str = "crack") -> pathlib.Path:
    """A fresh folder ``base/prefix-YYYYmmdd-HHMMSS[-n]``."""
    base = pathlib.Path(base)
    stamp = time.strftime("%Y%m%d-%H%M%S")
    for n in range(1000):
        path = base / (f"{prefix}-{stamp}" + (f"-{n}" if n else ""))
        try:
            path.mkdir(parents=True)
            return path
        except FileExistsError:
            continue
    raise RuntimeError(f"could not make a new run folder under {base}")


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

    def update(self, row: dict) -> None:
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


def _parse_thermo(line: str) -> dict | None:
    parts = line.split()
    if len(parts) != len(THERMO_COLUMNS):
        return None
    try:
        return dict(zip(THERMO_COLUMNS, map(float, parts)))
    except ValueError:
        return None


def run_crack(params: CrackParams, outdir: str | os.PathLike | None = None, *, np: int = 1,
              progress: bool = True, analyze: bool = True, resume: bool = False) -> dict:
    """Run the crack scene and write the run folder.

    Parameters
    ----------
    params : CrackParams
        The scene (validated: bad values raised before anything is written).
    outdir : path, optional
        Run folder; default a new folder under ``./runs/``.
    np : int
        MPI ranks; > 1 runs ``mpiexec -n np lmp``.
    progress : bool
        Show the status line on stderr.
    analyze : bool
        Write crack.png, velocity.png, summary.json and results.h5 afterwards.
    resume : bool
        Continue the run in ``outdir`` from its newest restart file (crack.restart.a/b,
        written every restart_every steps) to its time limit; events are appended,
        the log goes to log.resume.N.lammps.

    Returns
    -------
    dict
        The summary (also in ``summary.json``).
    """
    if np < 1:
        raise ValueError(f"np = {np} is out of range: need np >= 1")
    out = pathlib.Path(outdir) if outdir is not None else new_run_dir()
    out.mkdir(parents=True, exist_ok=True)
    strip = build_strip(params.strip_params())
    restart = None
    if resume:
        restart = latest_restart(out)
        if restart is None:
            raise FileNotFoundError(f"{out} has no restart file (crack.restart.a/b) to resume from")
        n = len(list(out.glob("log.resume.*.lammps"))) + 1
        log = f"log.resume.{n}.lammps"
    else:
        write_data(strip, out / "strip.data")
        (out / "params.json").write_text(json.dumps(params.as_dict(), indent=2) + "\n")
        log = "log.lammps"

    cmd = [lammps_env.lmp_executable(), "-in", str(deck_path("in.crack.lmp")),
           "-log", log, "-nocite", "-var", "data", "strip.data"]
    for k, v in params.deck_vars().items():
        cmd += ["-var", k, v]
    # the geometry of the seed and the stop comes from the strip as built, so that a
    # resumed run (whose atoms have moved) uses the same line and far edge
    x, y = strip.positions[:, 0], strip.positions[:, 1]
    geometry = {"xcut": 0.5 * (x.min() + x.max()), "ycut": y.min(),
                "ystop": y.max() - params.tip_margin,
                "band": 0.5 * (x.max() - x.min()) - 3.0}
    for k, v in geometry.items():
        cmd += ["-var", k, repr(float(v))]
    if restart is not None:
        cmd += ["-var", "restart", restart.name]
    if np > 1:
        cmd = [lammps_env.mpiexec(), "-n", str(np)] + cmd
    if params.dt_force and params.dt > params.dt_crit:
        print(f"WARNING: dt = {params.dt} exceeds dt_crit = {params.dt_crit:.4f}; running anyway "
              "(dt_force)", file=sys.stderr)

    y_edges = strip.positions[:, 1]
    bar = _Progress(float(y_edges.max() - y_edges.min()), float(y_edges.min())) if progress else None
    t0 = time.perf_counter()
    with open(out / "lammps.out", "a" if resume else "w") as screen:
        # own process group: the wheel's lmp is a Python wrapper around the binary, and
        # both must stop when this run is interrupted (Ctrl-C or SIGTERM)
        proc = subprocess.Popen(cmd, cwd=out, env=lammps_env.lammps_environment(),
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                bufsize=1, start_new_session=True)
        old_term = _on_sigterm_raise()
        try:
            for line in proc.stdout:
                screen.write(line)
                row = _parse_thermo(line)
                if row is not None and bar is not None:
                    bar.update(row)
            rc = proc.wait()
        except _Terminated:
            _stop_group(proc)
            raise KeyboardInterrupt from None
        except BaseException:  # Ctrl-C, or a caller's own signal handler (sweeps)
            _stop_group(proc)
            raise
        finally:
            _restore_sigterm(old_term)
            if bar is not None:
                bar.close()
    wall = time.perf_counter() - t0
    if rc != 0:
        raise RunFailed(_failure_message(out, params, rc))

    steps = sum(last_step(p) - first_step(p) for p in run_logs(out))
    run_info = {"wall_time_s": wall, "steps": steps, "n_atoms": strip.n_atoms, "np": np,
                "matom_steps_per_s": strip.n_atoms * steps / wall / 1e6 if wall > 0 else math.nan}
    (out / "run.json").write_text(json.dumps(run_info, indent=2) + "\n")
    if not analyze:
        return run_info
    from .report import write_report

    summary = write_report(out)
    summary["run_dir"] = str(out)
    return summary


class _Terminated(Exception):
    """SIGTERM arrived while LAMMPS was running."""


def _on_sigterm_raise():
    import threading

    if threading.current_thread() is not threading.main_thread():
        return None
    if signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL:
        return None  # the caller handles SIGTERM itself (e.g. a sweep)

    def handler(signum, frame):
        raise _Terminated()

    return signal.signal(signal.SIGTERM, handler)


def _restore_sigterm(old) -> None:
    if old is not None:
        signal.signal(signal.SIGTERM, old)


def _stop_group(proc: subprocess.Popen) -> None:
    """Terminate LAMMPS and its wrapper (their process group), then kill if needed."""
    for sig, wait in ((signal.SIGTERM, 10), (signal.SIGKILL, 10)):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(timeout=wait)
            return
        except subprocess.TimeoutExpired:
            continue


def _failure_message(out: pathlib.Path, params: CrackParams, rc: int) -> str:
    return explain_failure((out / "lammps.out").read_text(), params, out, rc)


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


def latest_restart(out: pathlib.Path) -> pathlib.Path | None:
    """The newest of the run's periodic restart files, or None."""
    files = [p for p in (out / "crack.restart.a", out / "crack.restart.b") if p.is_file()]
    return max(files, key=lambda p: p.stat().st_mtime) if files else None


def run_logs(out: pathlib.Path) -> list[pathlib.Path]:
    """log.lammps and the logs of its resumed parts, in order."""
    resumed = sorted(out.glob("log.resume.*.lammps"), key=lambda p: int(p.name.split(".")[2]))
    return [p for p in [out / "log.lammps", *resumed] if p.is_file()]


def first_step(log: pathlib.Path) -> int:
    """First thermo step of a crack-deck log (0 if none)."""
    for line in log.read_text().splitlines():
        row = _parse_thermo(line)
        if row is not None:
            return int(row["Step"])
    return 0


def last_step(log: pathlib.Path) -> int:
    """Last thermo step of a crack-deck log (0 if none)."""
    last = 0
    for line in log.read_text().splitlines():
        row = _parse_thermo(line)
        if row is not None:
            last = int(row["Step"])
    return last
