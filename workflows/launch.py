"""Finding and starting the LAMMPS that the viscocrack plugin was built for, and
stopping it: the one place that knows how LAMMPS processes are made and ended.

The PyPI ``lammps`` wheel needs MPICH's ``libmpi.so.12`` (from the PyPI ``mpich``
package) before ``import lammps`` works, reads ``lammps.plugins`` entry points only
in its ``lmp`` console script, and checks nothing about a plugin's binary
interface.  This module covers all three: :func:`open_lammps` returns a
``lammps.lammps`` object with the plugin loaded, after checking that the running
wheel is the one the plugin was compiled against.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import threading
from importlib import metadata

__all__ = [
    "PLUGIN_FILENAME",
    "LammpsVersionError",
    "plugin_dir",
    "plugin_path",
    "mpich_lib_dir",
    "mpiexec",
    "lmp_executable",
    "lammps_environment",
    "check_lammps_version",
    "open_lammps",
    "stream_child",
    "stop_group",
    "terminate_descendants",
]

PLUGIN_FILENAME = "viscocrackplugin.so"


class LammpsVersionError(RuntimeError):
    """The running LAMMPS is not the one the plugin was compiled against."""


def plugin_dir() -> str:
    """Folder holding the installed plugin (the ``lammps.plugins`` entry point).

    Returns
    -------
    str
        Absolute path; LAMMPS's autoloader loads every ``*plugin.so`` in it.
    """
    # next to the top-level package, which the build installs with the plugin (an
    # editable install keeps the Python sources here in the source tree)
    import viscocrack

    return str(pathlib.Path(viscocrack.__file__).resolve().parent / "plugins")


def plugin_path() -> pathlib.Path:
    """Absolute path of the installed ``viscocrackplugin.so``.

    Raises
    ------
    FileNotFoundError
        If the package was installed without its compiled plugin.
    """
    path = pathlib.Path(plugin_dir()) / PLUGIN_FILENAME
    if not path.is_file():
        raise FileNotFoundError(
            f"viscocrack plugin not found at {path}; reinstall with `pip install .` "
            "from the viscocrack source folder"
        )
    return path


def mpich_lib_dir() -> pathlib.Path:
    """Folder of ``libmpi.so.12`` from the PyPI ``mpich`` package."""
    try:
        dist = metadata.distribution("mpich")
    except metadata.PackageNotFoundError as exc:  # pragma: no cover - a dependency
        raise RuntimeError("the PyPI package 'mpich' is required (pip install mpich)") from exc
    for f in dist.files or []:
        if f.name == "libmpi.so.12":
            return pathlib.Path(dist.locate_file(f)).resolve().parent
    raise RuntimeError("the installed 'mpich' package has no libmpi.so.12")


def _bin_dir() -> pathlib.Path:
    return pathlib.Path(sys.executable).parent


def mpiexec() -> str:
    """Path of MPICH's ``mpiexec`` that belongs to this Python environment."""
    local = _bin_dir() / "mpiexec"
    if local.exists():
        return str(local)
    found = shutil.which("mpiexec")
    if not found:
        raise RuntimeError("no mpiexec found; install the PyPI package 'mpich'")
    return found


def lmp_executable() -> str:
    """Path of the wheel's ``lmp`` console script of this Python environment."""
    local = _bin_dir() / "lmp"
    if local.exists():
        return str(local)
    found = shutil.which("lmp")
    if not found:
        raise RuntimeError("no lmp executable found; install the PyPI package 'lammps'")
    return found


def lammps_environment(base: dict | None = None) -> dict:
    """Environment for a LAMMPS child process: MPICH on the library path, plugin on
    ``LAMMPS_PLUGIN_PATH`` (so even the bare binary finds it)."""
    env = dict(os.environ if base is None else base)
    libdir = str(mpich_lib_dir())
    env["LD_LIBRARY_PATH"] = os.pathsep.join(
        p for p in (libdir, env.get("LD_LIBRARY_PATH", "")) if p
    )
    env["LAMMPS_PLUGIN_PATH"] = os.pathsep.join(
        p for p in (plugin_dir(), env.get("LAMMPS_PLUGIN_PATH", "")) if p
    )
    return env


def check_lammps_version() -> str:
    """Compare the installed ``lammps`` wheel with the one the plugin was built for.

    Returns
    -------
    str
        The installed wheel version.

    Raises
    ------
    LammpsVersionError
        On any difference: LAMMPS would load a plugin built for another class
        layout and crash or compute garbage.
    """
    import viscocrack

    running = metadata.version("lammps")
    built = viscocrack.LAMMPS_BUILD_VERSION
    if built and running != built:
        raise LammpsVersionError(
            f"viscocrack's plugin was compiled against lammps {built} but lammps {running} "
            f"is installed; install lammps=={built} or rebuild viscocrack (pip install .)"
        )
    return running


_mpi_loaded = False


def _load_mpi() -> None:
    """Make ``libmpi.so.12`` resolvable for liblammps (its RPATH does not find it)."""
    global _mpi_loaded
    if not _mpi_loaded:
        ctypes.CDLL(str(mpich_lib_dir() / "libmpi.so.12"), mode=ctypes.RTLD_GLOBAL)
        _mpi_loaded = True


def open_lammps(
    cmdargs: list[str] | None = None,
    *,
    log: str | os.PathLike | None = None,
    screen: bool = False,
    comm=None,
):
    """Start LAMMPS in this process with the viscocrack plugin loaded.

    Parameters
    ----------
    cmdargs : list of str, optional
        Extra LAMMPS command-line arguments (``-var``, ``-echo``, ...).
    log : path, optional
        Log file; ``None`` writes none.
    screen : bool
        Echo LAMMPS output to the terminal.
    comm : mpi4py communicator, optional
        Run on this communicator (ensembles); default: ``MPI_COMM_WORLD``.

    Returns
    -------
    lammps.lammps
        Ready for ``command()``; ``kelvin/break`` and its companion styles exist.
    """
    check_lammps_version()
    _load_mpi()
    from lammps import lammps

    args = ["-nocite", "-log", str(log) if log is not None else "none"]
    if not screen:
        args += ["-screen", "none"]
    args += list(cmdargs or [])
    lmp = lammps(cmdargs=args, comm=comm) if comm is not None else lammps(cmdargs=args)
    if not lmp.has_style("bond", "kelvin/break"):
        lmp.command(f"plugin load {plugin_path()}")
    if not lmp.has_style("bond", "kelvin/break"):
        lmp.close()
        raise RuntimeError(
            f"LAMMPS did not register bond style kelvin/break from {plugin_path()}; "
            "see the message above (a LAMMPS version mismatch prints one)"
        )
    return lmp


# ---- child processes ---------------------------------------------------------------------
class _Terminated(Exception):
    """SIGTERM arrived while a child LAMMPS was running."""


def _on_sigterm_raise():
    if threading.current_thread() is not threading.main_thread():
        return None
    if signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL:
        return None  # the caller handles SIGTERM itself (e.g. a sweep)

    def handler(signum, frame):
        raise _Terminated()

    return signal.signal(signal.SIGTERM, handler)


def stop_group(proc: subprocess.Popen) -> None:
    """Terminate a child and everything in its process group, then kill if needed."""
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


def stream_child(cmd: list[str], cwd: pathlib.Path, screen: pathlib.Path, *, append: bool = False,
                 on_line=None) -> int:
    """Run ``cmd`` (LAMMPS, maybe under mpiexec) in its own process group, copy its
    output to ``screen`` line by line (``on_line(line)`` sees each), and return its
    exit code.  Ctrl-C or SIGTERM stop the whole group (the wheel's ``lmp`` is a
    Python wrapper around the binary, mpiexec has proxies and ranks) and are raised
    on as KeyboardInterrupt."""
    with open(screen, "a" if append else "w") as out:
        proc = subprocess.Popen(cmd, cwd=cwd, env=lammps_environment(), stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, bufsize=1,
                                start_new_session=True)
        old = _on_sigterm_raise()
        try:
            for line in proc.stdout:
                out.write(line)
                if on_line is not None:
                    on_line(line)
            return proc.wait()
        except _Terminated:
            stop_group(proc)
            raise KeyboardInterrupt from None
        except BaseException:  # Ctrl-C, or a caller's own signal handler (sweeps)
            stop_group(proc)
            raise
        finally:
            if old is not None:
                signal.signal(signal.SIGTERM, old)


def _descendants(pid: int) -> list[int]:
    """Process ids below ``pid`` (Linux /proc; empty elsewhere)."""
    parent: dict[int, list[int]] = {}
    try:
        entries = os.listdir("/proc")
    except OSError:
        return []
    for e in entries:
        if not e.isdigit():
            continue
        try:
            with open(f"/proc/{e}/stat") as f:
                stat = f.read()
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        parent.setdefault(ppid, []).append(int(e))
    out, todo = [], [pid]
    while todo:
        kids = parent.get(todo.pop(), [])
        out += kids
        todo += kids
    return out


def terminate_descendants() -> None:
    """SIGTERM every process below this one (the child LAMMPS trees of a sweep)."""
    for pid in _descendants(os.getpid()):
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGTERM)
