"""The run folder: what a crack run writes where, and reading it back.

One folder holds one run and nothing else.  Before LAMMPS starts it holds
``params.json`` (the :class:`~viscocrack.workflows.params.CrackParams`, with derived
numbers) and ``strip.data``; LAMMPS adds ``log.lammps`` (``log.resume.N.lammps`` for
each resumed part), ``lammps.out`` (its screen), ``events.txt``,
``dump.atoms.lammpstrj`` and the restart files ``crack.restart.a/b`` (every
``restart_every`` steps) and ``crack.restart`` (at the end); ``run.json`` records
each part's wall time and steps; the report adds ``summary.json`` (written last),
``results.h5``, ``crack.png`` and ``velocity.png``.

Every problem with a folder or its files raises :class:`RunDirError` with one line
that names the file and the way on.
"""

from __future__ import annotations

import json
import math
import os
import pathlib
import re
import subprocess
import time

from viscocrack.analysis.files import atomic_write, write_json

from .deck import parse_thermo
from .launch import lammps_environment, lmp_command, plugin_load_lines
from .params import CrackParams

__all__ = ["RunDirError", "RUN_MARKERS", "new_run_dir", "check_output_dir", "make_output_dir",
           "prepare_run_dir",
           "read_params", "read_json", "run_logs", "first_step", "last_step", "restart_files",
           "restart_step", "latest_restart", "truncate_after", "start_segment", "end_segment",
           "run_totals"]

#: files whose presence means a folder holds a run
RUN_MARKERS = ("params.json", "log.lammps", "events.txt", "summary.json")
#: every file a run (and its report) writes; ``--overwrite`` removes these only
RUN_FILES = RUN_MARKERS + ("strip.data", "run.json", "lammps.out", "results.h5", "crack.png",
                           "stretch.txt",
                           "velocity.png", "dump.atoms.lammpstrj", "crack.restart",
                           "crack.restart.a", "crack.restart.b")


class RunDirError(ValueError):
    """A run folder that cannot be used as asked (the message says why and what to do)."""


def new_run_dir(base: str | os.PathLike = "runs", prefix: str = "crack") -> pathlib.Path:
    """A fresh folder ``base/prefix-YYYYmmdd-HHMMSS[-n]``."""
    base = pathlib.Path(base)
    check_output_dir(base, "output base folder")
    stamp = time.strftime("%Y%m%d-%H%M%S")
    for n in range(1000):
        path = base / (f"{prefix}-{stamp}" + (f"-{n}" if n else ""))
        try:
            path.mkdir(parents=True)
            return path
        except FileExistsError:
            continue
    raise RunDirError(f"could not make a new run folder under {base}")


def check_output_dir(path: str | os.PathLike, what: str = "output folder") -> pathlib.Path:
    """``path`` as a folder that exists or can be made and written, else RunDirError."""
    path = pathlib.Path(path)
    for p in (path, *path.parents):
        if p.exists():
            if not p.is_dir():
                where = "is a file" if p == path else f"lies under the file {p}"
                raise RunDirError(f"{what} {path} {where}: give a folder")
            if not os.access(p, os.W_OK | os.X_OK):
                raise RunDirError(f"{what} {path} cannot be written (no write permission on {p})")
            break
    return path


def make_output_dir(path: str | os.PathLike, what: str = "output folder") -> pathlib.Path:
    """Make the folder ``path`` (and its parents) or raise RunDirError in one line."""
    path = check_output_dir(path, what)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RunDirError(f"{what} {path} cannot be made: {exc.strerror}") from None
    return path


def holds_run(path: pathlib.Path) -> bool:
    return any((path / m).exists() for m in RUN_MARKERS)


def prepare_run_dir(path: str | os.PathLike | None, *, overwrite: bool = False) -> pathlib.Path:
    """The folder of a new run: a new one under ``runs/`` if ``path`` is None; an empty
    or new folder; a folder holding a run only with ``overwrite`` (its run files are
    removed first, nothing else)."""
    if path is None:
        return new_run_dir()
    path = check_output_dir(path)
    if path.is_dir() and holds_run(path):
        if not overwrite:
            raise RunDirError(
                f"{path} already holds a run: continue it with --resume {path}, give a new "
                "folder with -o, or replace it with --overwrite")
        for name in RUN_FILES:
            (path / name).unlink(missing_ok=True)
        for p in path.glob("log.resume.*.lammps"):
            p.unlink()
    return make_output_dir(path)


def read_json(path: pathlib.Path, what: str) -> dict:
    """A JSON object from ``path``, or RunDirError naming the file."""
    try:
        value = json.loads(path.read_text())
    except FileNotFoundError:
        raise RunDirError(f"{path} is missing: is {path.parent} a viscocrack run folder?") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise RunDirError(f"{path} is not readable {what} ({type(exc).__name__}: {exc}); "
                          "rerun the run into a new folder") from None
    if not isinstance(value, dict):
        raise RunDirError(f"{path} is not {what}: it holds a JSON {type(value).__name__}")
    return value


def read_params(folder: str | os.PathLike):
    """The CrackParams of a run folder (``params.json``)."""
    folder = pathlib.Path(folder)
    if not folder.is_dir():
        raise RunDirError(f"run folder {folder} does not exist")
    values = read_json(folder / "params.json", "a parameter file")
    try:
        return CrackParams.from_dict(values)
    except (TypeError, ValueError) as exc:
        raise RunDirError(f"{folder / 'params.json'} holds bad parameters: {exc}") from None


# ---- logs and restarts ------------------------------------------------------------------
def run_logs(out: pathlib.Path) -> list[pathlib.Path]:
    """log.lammps and the logs of its resumed parts, in order."""
    resumed = sorted(out.glob("log.resume.*.lammps"), key=lambda p: int(p.name.split(".")[2]))
    return [p for p in [out / "log.lammps", *resumed] if p.is_file()]


def _steps(log: pathlib.Path):
    for line in log.read_text(errors="replace").splitlines():
        row = parse_thermo(line)
        if row is not None:
            yield int(row["Step"])


def first_step(log: pathlib.Path) -> int:
    """First thermo step of a crack-deck log (0 if none)."""
    return next(_steps(log), 0)


def last_step(log: pathlib.Path) -> int:
    """Last thermo step of a crack-deck log (0 if none)."""
    last = 0
    for last in _steps(log):
        pass
    return last


def restart_files(out: pathlib.Path) -> list[pathlib.Path]:
    """The run's restart files: the periodic pair and the one written at its end."""
    return [p for p in (out / "crack.restart.a", out / "crack.restart.b", out / "crack.restart")
            if p.is_file()]


def restart_step(path: pathlib.Path, timeout: float = 120.0) -> int | None:
    """The time step a restart file was written at, read by LAMMPS itself (a file cut
    short by a killed run gives None)."""
    script = f"{plugin_load_lines()}read_restart {path.name}\nprint \"VISCOCRACK_STEP $(step)\"\n"
    try:
        proc = subprocess.run([*lmp_command(), "-nocite", "-log", "none", "-echo", "none"],
                              input=script, cwd=path.parent, env=lammps_environment(),
                              capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None
    m = re.search(r"VISCOCRACK_STEP (\d+)", proc.stdout)
    return int(m.group(1)) if proc.returncode == 0 and m else None


def latest_restart(out: pathlib.Path) -> tuple[pathlib.Path, int] | None:
    """The restart file with the highest step that LAMMPS can read, and its step."""
    best = None
    for p in restart_files(out):
        step = restart_step(p)
        if step is not None and (best is None or step > best[1]):
            best = (p, step)
    return best


def truncate_after(out: pathlib.Path, step: int) -> None:
    """Make the event file and the atom dump end where a restart at ``step`` starts:
    events of later steps (they will break again) and dump frames at or after
    ``step`` (the resumed run writes them again) are dropped."""
    ev = out / "events.txt"
    if ev.is_file():
        lines = ev.read_text(errors="replace").splitlines(keepends=True)
        keep = [ln for ln in lines if ln.startswith("#") or not ln.strip()
                or (ln.endswith("\n") and ln.split()[0].isdigit() and int(ln.split()[0]) <= step)]
        atomic_write(ev, lambda p: pathlib.Path(p).write_text("".join(keep)))
    watch = out / "stretch.txt"      # a forced crack's stretch watch: blocks 'step rows'
    if watch.is_file():
        lines = watch.read_text(errors="replace").splitlines(keepends=True)
        keep, k = [], 0
        while k < len(lines):
            ln = lines[k]
            if ln.startswith("#"):
                keep.append(ln)
                k += 1
                continue
            head = ln.split()
            if len(head) != 2 or int(head[0]) > step:
                break
            keep += lines[k:k + 1 + int(head[1])]
            k += 1 + int(head[1])
        atomic_write(watch, lambda p: pathlib.Path(p).write_text("".join(keep)))
    dump = out / "dump.atoms.lammpstrj"
    if dump.is_file():
        cut = None
        with open(dump, "rb") as f:
            pos = 0
            for line in f:
                if line.startswith(b"ITEM: TIMESTEP"):
                    here = pos
                    nxt = f.readline()
                    pos += len(line) + len(nxt)
                    try:
                        if int(nxt) >= step:
                            cut = here
                            break
                    except ValueError:
                        cut = here
                        break
                    continue
                pos += len(line)
        if cut is not None:
            with open(dump, "rb+") as f:
                f.truncate(cut)


# ---- run.json: one record per part ---------------------------------------------------------
def start_segment(out: pathlib.Path, *, log: str, n_atoms: int, np: int,
                  resumed_from: tuple[str, int] | None = None) -> None:
    """Record in ``run.json`` that a part of the run starts now (a fresh start, or a
    resume from ``(restart file, step)``); :func:`end_segment` completes it.  A part
    that is killed keeps its start, so the wall time it took is still known."""
    path = out / "run.json"
    info = read_json(path, "a run record") if (resumed_from and path.is_file()) else {}
    parts = list(info.get("segments", []))
    parts.append({"log": log, "np": np, "started": time.time(), "wall_time_s": None,
                  "restart": resumed_from[0] if resumed_from else None,
                  "resumed_from": resumed_from[1] if resumed_from else None})
    write_json(path, {"segments": parts, "n_atoms": n_atoms, **run_totals(out, parts, n_atoms)})


def end_segment(out: pathlib.Path, wall: float) -> dict:
    """Complete the last part of ``run.json`` with its wall time; returns the totals."""
    path = out / "run.json"
    info = read_json(path, "a run record")
    parts = info["segments"]
    parts[-1]["wall_time_s"] = wall
    info.update(run_totals(out, parts, info["n_atoms"]))
    write_json(path, info)
    return info


def run_totals(out: pathlib.Path, parts: list[dict], n_atoms: int) -> dict:
    """Steps, wall time, ranks and speed of a run from its parts.

    ``steps`` counts each step of the run once (a resumed part repeats the steps from
    its restart to where the killed part stopped); ``steps_integrated`` counts every
    step LAMMPS did, and the speed is that over the wall time of every part (a killed
    part's wall time is the age of its log when it stopped)."""
    first = last = None
    integrated, wall = 0, 0.0
    for p in parts:
        log = out / p["log"]
        if not log.is_file():
            continue
        f, l = first_step(log), last_step(log)
        p["first_step"], p["last_step"] = f, l
        first = f if first is None else min(first, f)
        last = l if last is None else max(last, l)
        integrated += max(0, l - f)
        w = p.get("wall_time_s")
        if w is None and p.get("started") is not None:
            w = max(0.0, log.stat().st_mtime - p["started"])
            p["killed"] = True
        wall += w or 0.0
    steps = (last - first) if first is not None else 0
    return {"steps": steps, "steps_integrated": integrated, "wall_time_s": wall,
            "np": parts[-1]["np"] if parts else None,
            "matom_steps_per_s": n_atoms * integrated / wall / 1e6 if wall > 0 else math.nan}
