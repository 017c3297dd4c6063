"""Finding and starting the LAMMPS that the viscocrack plugin was built for, and
stopping it: the one place that knows how LAMMPS processes are made and ended.

The PyPI ``lammps`` wheel needs MPICH's ``libmpi.so.12`` (from the PyPI ``mpich``
package) before ``import lammps`` works, reads ``lammps.plugins`` entry points only
in its ``lmp`` console script, and checks nothing about a plugin's binary
interface.  This module covers all three: :func:`open_lammps` returns a
``lammps.lammps`` object with the plugin loaded, after checking that the running
wheel is the one the plugin was compiled against.  The older wheels (2023.8.2,
2024.8.29) bring their own MPI and forget plugins at ``clear``: handled here too.

Another LAMMPS (a cluster's module, one built by hand, one with the styles compiled
in: docs/cluster.md) is picked with three environment variables, which the CLI's
``--lmp``, ``--mpiexec`` and ``--plugin`` options set:

``VISCOCRACK_LMP``
    the LAMMPS executable (a command line, e.g. ``/opt/lammps/bin/lmp``);
``VISCOCRACK_MPIEXEC``
    the MPI launcher for runs on several ranks (``srun``, ``mpirun --bind-to core``);
    ``-n N`` is appended, or ``{n}`` in it is replaced by N;
``VISCOCRACK_PLUGIN``
    the ``viscocrackplugin.so`` built against that LAMMPS (or its folder), or
    ``builtin`` for a LAMMPS with the styles compiled in (found by itself if unset).

The decks then load the plugin themselves (``-var plugin FILE``); the environment of
the child processes is left as it is (that LAMMPS's MPI, not the ``mpich`` package's).
"""

from __future__ import annotations

import contextlib
import ctypes
import dataclasses
import functools
import hashlib
import os
import pathlib
import re
import shlex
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
    "ENV_LMP",
    "ENV_MPIEXEC",
    "ENV_PLUGIN",
    "BUILTIN",
    "LammpsBuild",
    "site_lammps",
    "lmp_command",
    "launcher",
    "launcher_given",
    "lammps_command",
    "probe_lammps",
    "plugin_build_version",
    "site_plugin",
    "check_site_lammps",
    "deck_plugin_args",
    "plugin_load_lines",
    "bundled_libmpi",
    "mpi_shim_dir",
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


# ---- another LAMMPS: VISCOCRACK_LMP, VISCOCRACK_MPIEXEC, VISCOCRACK_PLUGIN ----------------
ENV_LMP = "VISCOCRACK_LMP"
ENV_MPIEXEC = "VISCOCRACK_MPIEXEC"
ENV_PLUGIN = "VISCOCRACK_PLUGIN"
#: VISCOCRACK_PLUGIN for a LAMMPS with the styles compiled in (package VISCOCRACK)
BUILTIN = "builtin"


def _given(name: str) -> str:
    return os.environ.get(name, "").strip()


def site_lammps() -> bool:
    """True when ``VISCOCRACK_LMP`` names a LAMMPS other than the wheel's."""
    return bool(_given(ENV_LMP))


def launcher_given() -> bool:
    """True when ``VISCOCRACK_MPIEXEC`` names the MPI launcher."""
    return bool(_given(ENV_MPIEXEC))


def lmp_command() -> list[str]:
    """The LAMMPS command: ``VISCOCRACK_LMP`` (split like a shell), else the wheel's
    ``lmp``."""
    return shlex.split(_given(ENV_LMP)) if site_lammps() else [lmp_executable()]


def launcher(np: int) -> list[str]:
    """The MPI launcher for ``np`` ranks: ``VISCOCRACK_MPIEXEC`` with ``{n}`` replaced
    by np or ``-n np`` appended, else this environment's ``mpiexec -n np``."""
    given = _given(ENV_MPIEXEC)
    if not given:
        return [_site_mpiexec() if site_lammps() else mpiexec(), "-n", str(np)]
    words = shlex.split(given)
    if any("{n}" in w for w in words):
        return [w.replace("{n}", str(np)) for w in words]
    return words + ["-n", str(np)]


def _site_mpiexec() -> str:
    """mpiexec (or mpirun) on PATH for ``VISCOCRACK_LMP``, not the ``mpich`` package's
    of this environment (that LAMMPS has its own MPI)."""
    path = os.pathsep.join(p for p in os.environ.get("PATH", "").split(os.pathsep)
                           if p and pathlib.Path(p).resolve() != _bin_dir().resolve())
    found = shutil.which("mpiexec", path=path) or shutil.which("mpirun", path=path)
    if not found:
        raise RuntimeError(f"no mpiexec for {_given(ENV_LMP)} on PATH: set {ENV_MPIEXEC} "
                           "(e.g. srun, or mpirun)")
    return found


def lammps_command(np: int = 1) -> list[str]:
    """LAMMPS on ``np`` ranks: the launcher (only for np > 1) and the LAMMPS command."""
    return (launcher(np) if np > 1 else []) + lmp_command()


@dataclasses.dataclass(frozen=True)
class LammpsBuild:
    """What a LAMMPS executable says of itself (``lmp -h``)."""

    command: tuple[str, ...]
    version: str            #: "29 Sep 2021 - Update 2"
    version_int: int        #: 20210929, what lammps_version() returns
    mpi: str                #: "MPI v3.1: Open MPI v4.1.4, ..." (or "" for a serial build)
    packages: tuple[str, ...]
    builtin: bool           #: bond style kelvin/break compiled in

    @property
    def plugins(self) -> bool:
        """It has the PLUGIN package (can load viscocrackplugin.so)."""
        return "PLUGIN" in self.packages


_MONTHS = "Jan Feb Mar Apr May Jun Jul Aug Sep Oct Nov Dec".split()


def _version_int(date: str) -> int:
    day, mon, year = date.split()[:3]
    return int(year) * 10000 + (_MONTHS.index(mon[:3]) + 1) * 100 + int(day)


def _help_section(text: str, title: str) -> list[str]:
    m = re.search(rf"^\*? ?{re.escape(title)}:?\s*\n\n(.*?)(?:\n\n|\Z)", text, re.M | re.S)
    return m.group(1).split() if m else []


def probe_lammps(command: tuple[str, ...] | None = None) -> LammpsBuild:
    """Run ``LAMMPS -h`` (default: :func:`lmp_command`; without ``LAMMPS_PLUGIN_PATH``, so
    that only compiled-in styles show) and read its version, MPI, packages and whether
    kelvin/break is compiled in.  Once per command and process.

    Raises
    ------
    RuntimeError
        If the command does not run or prints no LAMMPS version.
    """
    return _probe(tuple(command or lmp_command()), site_lammps())


@functools.lru_cache(maxsize=8)
def _probe(command: tuple[str, ...], site: bool) -> LammpsBuild:
    env = lammps_environment() if not site else dict(os.environ)
    env.pop("LAMMPS_PLUGIN_PATH", None)
    try:
        proc = subprocess.run([*command, "-h"], env=env, capture_output=True, text=True,
                              timeout=120, stdin=subprocess.DEVNULL)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise RuntimeError(f"cannot run the LAMMPS {shlex.join(command)}: {exc}") from exc
    text = proc.stdout
    m = re.search(r"Large-scale Atomic/Molecular Massively Parallel Simulator - (\d+ \w+ \d{4})"
                  r"((?: - [^\n]*)?)", text)
    if not m:
        raise RuntimeError(f"{shlex.join(command)} -h printed no LAMMPS version (exit "
                           f"{proc.returncode}): {(proc.stdout + proc.stderr)[-400:]}")
    mpi = re.search(r"^(MPI v[^\n]*)", text, re.M)
    bonds = _help_section(text, "Bond styles")
    return LammpsBuild(command=command, version=(m.group(1) + m.group(2)).strip(),
                       version_int=_version_int(m.group(1)),
                       mpi=" ".join(mpi.group(1).split()) if mpi else "",
                       packages=tuple(_help_section(text, "Installed packages")),
                       builtin="kelvin/break" in bonds)


_BUILD_MARK = re.compile(rb"viscocrack-plugin-build: lammps (\d{8})")


def plugin_build_version(path: str | os.PathLike) -> int | None:
    """The LAMMPS version (20210929) a viscocrackplugin.so was compiled for, read from
    the file (its ``viscocrack_plugin_build`` string) without loading it."""
    try:
        m = _BUILD_MARK.search(pathlib.Path(path).read_bytes())
    except OSError:
        return None
    return int(m.group(1)) if m else None


def site_plugin() -> pathlib.Path | None:
    """The plugin file for ``VISCOCRACK_LMP``: ``VISCOCRACK_PLUGIN`` (a file or its
    folder), ``None`` for ``builtin`` or, if unset, when that LAMMPS has the styles
    compiled in; else the installed plugin."""
    given = _given(ENV_PLUGIN)
    if given == BUILTIN:
        return None
    if given:
        path = pathlib.Path(given).expanduser()
        if path.is_dir():
            path = path / PLUGIN_FILENAME
        if not path.is_file():
            raise FileNotFoundError(f"{ENV_PLUGIN}={given}: no plugin file there (build it with "
                                    "cmake -DLAMMPS_SOURCE_DIR=..., docs/cluster.md)")
        return path.resolve()
    if probe_lammps().builtin:
        return None
    return plugin_path()


def check_site_lammps() -> tuple[LammpsBuild, pathlib.Path | None]:
    """The LAMMPS of ``VISCOCRACK_LMP`` and its plugin (``None``: compiled in), after
    checking that the plugin was compiled for that very LAMMPS.

    Raises
    ------
    LammpsVersionError
        If the plugin was built for another LAMMPS, or that LAMMPS cannot load plugins.
    """
    build = probe_lammps()
    plugin = site_plugin()
    if plugin is None:
        if not build.builtin:
            raise LammpsVersionError(f"{ENV_PLUGIN}=builtin, but {shlex.join(build.command)} "
                                     "has no bond style kelvin/break compiled in")
        return build, None
    if not build.plugins:
        raise LammpsVersionError(
            f"{shlex.join(build.command)} (LAMMPS {build.version}) has no PLUGIN package and no "
            "viscocrack styles compiled in: rebuild it with -DPKG_PLUGIN=on, or compile the "
            "styles in (lammps_plugin/package/install_package.sh, docs/cluster.md)")
    built = plugin_build_version(plugin)
    if built != build.version_int:
        raise LammpsVersionError(
            f"the plugin {plugin} was compiled for LAMMPS {built or 'unknown'} but "
            f"{shlex.join(build.command)} is LAMMPS {build.version_int} ({build.version}): build "
            "the plugin against that LAMMPS (cmake -S <viscocrack> -B build "
            f"-DLAMMPS_SOURCE_DIR=<its src> ...) and set {ENV_PLUGIN}=build/{PLUGIN_FILENAME}")
    return build, plugin


def deck_plugin_args() -> list[str]:
    """``-var plugin FILE`` for a deck run by ``VISCOCRACK_LMP`` with a plugin (LAMMPS
    before 2023 has no autoload); nothing for the wheel (autoloaded) or compiled in."""
    if not site_lammps():
        return []
    plugin = check_site_lammps()[1]
    return ["-var", "plugin", str(plugin)] if plugin is not None else []


def plugin_load_lines() -> str:
    """The input lines that load the plugin into a bare ``VISCOCRACK_LMP`` (or "")."""
    args = deck_plugin_args()
    return f"plugin load {args[2]}\n" if args else ""


# ---- wheels that bring their own MPI (2023.8.2, 2024.8.29) --------------------------------
def bundled_libmpi() -> pathlib.Path | None:
    """The MPI library that the ``lammps`` wheel carries itself, or ``None``.

    Wheels up to 2024.8.29 bring their own (renamed) MPICH in ``lammps.libs``
    (2023.8.2: MPICH 3.0.4, 2024.8.29: MPICH 4.3.0); 2025.7.22 links the
    ``libmpi.so.12`` of the PyPI ``mpich`` package instead.
    """
    import importlib.util

    spec = importlib.util.find_spec("lammps")
    if spec is None or not spec.submodule_search_locations:
        return None
    libs = pathlib.Path(list(spec.submodule_search_locations)[0]).parent / "lammps.libs"
    for pattern in ("libmpi-*.so*", "libmpich-*.so*"):
        found = sorted(libs.glob(pattern))
        if found:
            return found[0]
    return None


def mpi_shim_dir() -> pathlib.Path | None:
    """For a wheel whose own MPI has the MPICH ABI (2024.8.29: a renamed libmpi.so.12): a
    folder holding ``libmpi.so.12`` -> that library.  On ``LD_LIBRARY_PATH`` of a child
    Python it makes mpi4py load the same MPI as liblammps (ensembles).  ``None`` for a
    wheel without its own MPI, or with MPICH 3.0's libmpich.so.10 (2023.8.2), whose
    Python module does not take mpi4py 4 communicators anyway."""
    own = bundled_libmpi()
    if own is None or not own.name.startswith("libmpi-") or ".so.12" not in own.name:
        return None
    cache = pathlib.Path(os.environ.get("XDG_CACHE_HOME") or pathlib.Path.home() / ".cache")
    shim = cache / "viscocrack" / f"mpi-{hashlib.sha1(str(own).encode()).hexdigest()[:12]}"
    link = shim / "libmpi.so.12"
    if not link.exists():
        shim.mkdir(parents=True, exist_ok=True)
        tmp = shim / f".libmpi.so.12.{os.getpid()}"
        tmp.unlink(missing_ok=True)
        tmp.symlink_to(own)
        os.replace(tmp, link)
    return shim


def lammps_environment(base: dict | None = None) -> dict:
    """Environment for a LAMMPS child process: the wheel's MPI on the library path,
    plugin on ``LAMMPS_PLUGIN_PATH`` (so even the bare binary finds it).  With
    ``VISCOCRACK_LMP`` the environment as it is (that LAMMPS brings its MPI)."""
    env = dict(os.environ if base is None else base)
    if site_lammps():
        return env
    shim = mpi_shim_dir()
    libdir = str(shim if shim is not None else mpich_lib_dir())
    if shim is not None:
        # mpi4py loads the libmpi.so.12 of its own prefix unless told otherwise
        env["MPI4PY_LIBMPI"] = str(bundled_libmpi())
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
    """Make liblammps's MPI resolvable (the 2025 wheel's RPATH does not find
    ``libmpi.so.12``), and have mpi4py use that same MPI library."""
    global _mpi_loaded
    if not _mpi_loaded:
        own = bundled_libmpi()
        if own is not None:
            # lammps imports mpi4py when it is installed: one MPI library per process,
            # the wheel's own (takes effect if mpi4py.MPI is not imported yet)
            os.environ.setdefault("MPI4PY_LIBMPI", str(own))
        else:
            ctypes.CDLL(str(mpich_lib_dir() / "libmpi.so.12"), mode=ctypes.RTLD_GLOBAL)
        _mpi_loaded = True


def _check_one_mpi() -> None:
    """Refuse to start a LAMMPS whose wheel brings its own MPI once the mpich package's
    ``libmpi.so.12`` is in the process too (mpi4py imported): two MPI libraries in
    one process hang or crash in MPI_Init."""
    own = bundled_libmpi()
    if own is None:
        return
    try:
        maps = pathlib.Path("/proc/self/maps").read_text()
        other = str(mpich_lib_dir() / "libmpi.so.12")
    except (OSError, RuntimeError):
        return
    if str(pathlib.Path(other).resolve()) in maps:
        raise RuntimeError(
            f"this lammps wheel uses its own MPI ({own.name}) but mpi4py has loaded "
            f"{other}; start Python with LD_LIBRARY_PATH={mpi_shim_dir() or 'DIR'} "
            f"MPI4PY_LIBMPI={own} (as lammps_environment() does) so that mpi4py uses "
            "the wheel's MPI"
        )


_MISSING = object()


def _new_lammps(args: list[str], comm):
    """``lammps.lammps(cmdargs=args[, comm])`` with one MPI library in the process."""
    from lammps import lammps

    if site_lammps():  # that LAMMPS's own Python module (PYTHONPATH), its MPI
        return lammps(cmdargs=args, comm=comm) if comm is not None else lammps(cmdargs=args)
    if comm is None and bundled_libmpi() is not None and "mpi4py.MPI" not in sys.modules:
        # the 2024.8.29 wheel imports mpi4py when it can, and mpi4py would load the
        # mpich package's libmpi.so.12 beside the wheel's own MPI: hide it (no comm needed)
        saved = sys.modules.get("mpi4py", _MISSING)
        sys.modules["mpi4py"] = None
        try:
            return lammps(cmdargs=args)
        finally:
            if saved is _MISSING:
                del sys.modules["mpi4py"]
            else:
                sys.modules["mpi4py"] = saved
    _check_one_mpi()
    return lammps(cmdargs=args, comm=comm) if comm is not None else lammps(cmdargs=args)


def _in_process_plugin(lmp) -> pathlib.Path:
    """The plugin file for an in-process ``VISCOCRACK_LMP`` LAMMPS, checked against it."""
    given = _given(ENV_PLUGIN)
    plugin = pathlib.Path(given).expanduser() if given and given != BUILTIN else plugin_path()
    if plugin.is_dir():
        plugin = plugin / PLUGIN_FILENAME
    built = plugin_build_version(plugin)
    if built != lmp.version():
        lmp.close()
        raise LammpsVersionError(
            f"the plugin {plugin} was compiled for LAMMPS {built or 'unknown'} but the Python "
            f"module lammps ({sys.modules['lammps'].__file__}) runs LAMMPS {lmp.version()}: "
            f"set {ENV_PLUGIN} to a plugin built against it")
    return plugin.resolve()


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
    if not site_lammps():
        check_lammps_version()
        _load_mpi()
    args = ["-nocite", "-log", str(log) if log is not None else "none"]
    if not screen:
        args += ["-screen", "none"]
    args += list(cmdargs or [])
    lmp = _new_lammps(args, comm)
    plugin = None
    if not lmp.has_style("bond", "kelvin/break"):  # not compiled in, not autoloaded
        plugin = _in_process_plugin(lmp) if site_lammps() else plugin_path()
        lmp.command(f"plugin load {plugin}")
    if not lmp.has_style("bond", "kelvin/break"):
        lmp.close()
        raise RuntimeError(
            f"LAMMPS did not register bond style kelvin/break from {plugin}; "
            "see the message above (a LAMMPS version mismatch prints one)"
        )
    if lmp.version() < 20250722 and lmp.has_style("command", "plugin"):
        _reload_plugin_after_clear(lmp, plugin or plugin_path())
    return lmp


def _reload_plugin_after_clear(lmp, plugin: pathlib.Path) -> None:
    """LAMMPS before 22 Jul 2025 forgets plugin styles at ``clear`` (a second ``plugin
    load`` brings them back); 22 Jul 2025 restores them by itself."""
    command = lmp.command

    def command_keeping_plugin(cmd: str):
        result = command(cmd)
        if cmd.split()[:1] == ["clear"] and not lmp.has_style("bond", "kelvin/break"):
            command(f"plugin load {plugin}")
        return result

    lmp.command = command_keeping_plugin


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
