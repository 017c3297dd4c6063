"""Another LAMMPS than the installed wheel: the plugin is built from this source tree
against it, and the checks of tests/compat/compat_check.py run there (two atoms, the
fly-apart bond on two ranks, a free crack, the moving window, a forced crack) against
the installed wheel's results; then ``viscocrack info`` and ``viscocrack run`` drive it
through VISCOCRACK_LMP, VISCOCRACK_MPIEXEC and VISCOCRACK_PLUGIN, and the version guard
refuses the plugins across the two.

The other LAMMPS is the first of:
1. the cached Debian build ``~/.cache/viscocrack/compat/lammps-20220106`` (LAMMPS 29 Sep
   2021 - Update 2, Open MPI; ``VISCOCRACK_COMPAT_CACHE`` moves the cache), which
   ``tests/compat/build_lammps.sh`` writes from Debian's source package;
2. else a venv with the PyPI wheel lammps==2024.8.29.3.0 (its own MPICH), made once in
   the same cache;
3. else the test is skipped, saying how to build the cache.
About 3 minutes on 2 cores (the plugin build, 8 LAMMPS runs, one short viscocrack run).
"""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

from viscocrack.workflows import launch

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parent
COMPAT = HERE / "compat"
CACHE = pathlib.Path(os.environ.get("VISCOCRACK_COMPAT_CACHE")
                     or pathlib.Path.home() / ".cache" / "viscocrack" / "compat")
DEBIAN = CACHE / "lammps-20220106"
WHEEL = "2024.8.29.3.0"
HOW = ("build the cache with tests/compat/build_lammps.sh (Debian's lammps 20220106 and "
       "Open MPI; about 6-17 minutes on 2 cores)")
# Open MPI refuses to run as root unless told
OMPI_ROOT = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}


def _run(cmd, *, env=None, cwd=None, timeout=900):
    proc = subprocess.run([str(c) for c in cmd], env=env, cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, stdin=subprocess.DEVNULL)
    return proc.returncode, proc.stdout + proc.stderr


def _debian_route():
    lmp = DEBIAN / "bin" / "lmp"
    if not (lmp.is_file() and (DEBIAN / "src" / "version.h").is_file()):
        return None, f"no cached Debian LAMMPS in {DEBIAN}"
    missing = [t for t in ("mpicxx", "mpirun") if shutil.which(t) is None]
    if missing:
        return None, f"{DEBIAN} is there but {missing} are not (apt-get install libopenmpi-dev openmpi-bin)"
    env = dict(os.environ, LD_LIBRARY_PATH=os.pathsep.join(
        p for p in (str(DEBIAN / "lib"), os.environ.get("LD_LIBRARY_PATH", "")) if p), **OMPI_ROOT)
    env.pop("LAMMPS_PLUGIN_PATH", None)
    return {"name": "Debian 20220106 (LAMMPS 29 Sep 2021), Open MPI", "lmp": str(lmp),
            "mpiexec": "mpirun --oversubscribe", "env": env,
            "cmake": [f"-DLAMMPS_SOURCE_DIR={DEBIAN / 'src'}", "-DCMAKE_CXX_COMPILER=mpicxx"]}, ""


def _wheel_route():
    venv = CACHE / f"venv-{WHEEL}"
    py = venv / "bin" / "python"
    if not (venv / ".complete").is_file():
        shutil.rmtree(venv, ignore_errors=True)
        rc, out = _run([sys.executable, "-m", "venv", venv])
        if rc == 0:
            rc, out = _run([py, "-m", "pip", "install", "-q", f"lammps=={WHEEL}", "mpich>=4,<6"],
                           timeout=900)
        if rc != 0:
            return None, f"no venv with lammps=={WHEEL} (pip: {out.strip()[-300:]})"
        (venv / ".complete").write_text(WHEEL + "\n")
    sp = next((venv / "lib").glob("python3*/site-packages"))
    env = dict(os.environ, LD_LIBRARY_PATH=str(venv / "lib"))
    env.pop("LAMMPS_PLUGIN_PATH", None)
    return {"name": f"PyPI wheel lammps=={WHEEL}, its own MPICH", "lmp": str(sp / "lammps" / "lmp"),
            "mpiexec": str(venv / "bin" / "mpiexec"), "env": env,
            "cmake": [f"-DPython_EXECUTABLE={py}"]}, ""


@pytest.fixture(scope="module")
def other(tmp_path_factory):
    """The other LAMMPS, with the plugin built from this tree against it."""
    route, why = _debian_route()
    if route is None:
        route, why2 = _wheel_route()
        if route is None:
            pytest.skip(f"no other LAMMPS to check against: {why}; {why2}; {HOW}")
    build = tmp_path_factory.mktemp("plugin")
    for cmd in (["cmake", "-S", REPO, "-B", build, *route["cmake"]],
                ["cmake", "--build", build, "-j2"]):
        rc, out = _run(cmd, env=route["env"])
        assert rc == 0, f"plugin build against {route['name']} failed:\n{out[-3000:]}"
    route["plugin"] = str(build / launch.PLUGIN_FILENAME)
    print(f"\nother LAMMPS: {route['name']}")
    return route


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The scenes' inputs and their results with the installed wheel (1 rank)."""
    work = tmp_path_factory.mktemp("reference")
    rc, out = _run([sys.executable, COMPAT / "make_inputs.py", work / "inputs"])
    assert rc == 0, out
    env = dict(os.environ)
    env.pop("LAMMPS_PLUGIN_PATH", None)
    rc, out = _run([sys.executable, COMPAT / "compat_check.py", "--lmp", launch.lmp_executable(),
                    "--inputs", work / "inputs", "--workdir", work / "ref", "--only", "scenes1"],
                   env=env)
    assert rc == 0, f"the scenes fail on the installed wheel itself:\n{out}"
    return work


def test_checks_on_the_other_lammps(other, reference, tmp_path):
    rc, out = _run([sys.executable, COMPAT / "compat_check.py", "--lmp", other["lmp"],
                    "--plugin", other["plugin"], "--mpirun", f"{other['mpiexec']} -n 2",
                    "--inputs", reference / "inputs", "--reference", reference / "ref",
                    "--workdir", tmp_path / "checks", "--only",
                    "twoatoms,crack1,window1,forced1,windowN"], env=other["env"])
    print(out)
    assert rc == 0, f"compat checks failed on {other['name']}:\n{out}"
    assert "0 failed, 0 skipped" in out


def _bare_wheel_lmp() -> pathlib.Path:
    """The wheel's LAMMPS binary itself (its ``lmp`` script autoloads the plugin)."""
    import importlib.util

    return pathlib.Path(list(importlib.util.find_spec("lammps").submodule_search_locations)[0]) / "lmp"


def test_version_guard_refuses_the_plugins_across(other, tmp_path):
    deck = "plugin load {}\natom_style bond\nbond_style kelvin/break\n"
    for lmp, env, plugin, where in (
            (_bare_wheel_lmp(), launch.lammps_environment(), other["plugin"], "the wheel"),
            (other["lmp"], other["env"], launch.plugin_path(), other["name"])):
        (tmp_path / "in.guard").write_text(deck.format(plugin))
        env = dict(env)
        env.pop("LAMMPS_PLUGIN_PATH", None)
        rc, out = _run([lmp, "-in", "in.guard", "-log", "none", "-nocite"], env=env, cwd=tmp_path,
                       timeout=120)
        assert rc != 0 and "Unrecognized bond style" in out, f"{where} took a foreign plugin:\n{out}"
        # the loader refuses it (another fmt namespace or string ABI), or else the guard
        assert "undefined symbol" in out or "viscocrack plugin was compiled for" in out, out


def test_viscocrack_cli_runs_the_other_lammps(other, reference, tmp_path):
    env = dict(other["env"], VISCOCRACK_LMP=other["lmp"], VISCOCRACK_MPIEXEC=other["mpiexec"],
               VISCOCRACK_PLUGIN=other["plugin"])
    viscocrack = pathlib.Path(sys.executable).parent / "viscocrack"
    rc, out = _run([viscocrack, "info"], env=env)
    assert rc == 0, out
    build = launch.plugin_build_version(other["plugin"])
    assert f"({build})" in out and f"built for LAMMPS {build}" in out, out
    assert "mpi MPI v" in out and other["mpiexec"] in out, out
    # the crack scene of the checks, through the runner, on 2 ranks: the same crack
    rc, out = _run([viscocrack, "run", "--W", "30", "--L", "120", "--strain", "0.045", "--np", "2",
                    "-q", "-o", tmp_path / "run"], env=env)
    assert rc == 0, out
    done = json.loads((reference / "ref" / "crack-np1" / "result.json").read_text())["done"]
    assert done in (tmp_path / "run" / "lammps.out").read_text()
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["broken_bonds"] == int(done.rsplit(" ", 1)[1])
