"""Another LAMMPS through VISCOCRACK_LMP, VISCOCRACK_MPIEXEC and VISCOCRACK_PLUGIN, without
running one: the launcher lines, what ``lmp -h`` tells, the plugin's build version and
the checks before a run (the real runs are in test_compat.py)."""

from __future__ import annotations

import os
import stat

import pytest

from viscocrack.workflows import cli, launch

HELP = """
Large-scale Atomic/Molecular Massively Parallel Simulator - 29 Sep 2021 - Update 2

Usage example: lmp -var t 300 -echo screen -in in.alloy

OS: Linux "Debian GNU/Linux 12 (bookworm)" 6.1 on x86_64

Compiler: GNU C++ 12.2.0 with OpenMP 4.5
C++ standard: C++11
MPI v3.1: Open MPI v4.1.4, package: Debian OpenMPI, ident: 4.1.4

Installed packages:

MOLECULE {packages}

List of individual style options included in this LAMMPS executable

* Bond styles:

fene            harmonic        {bond}  zero

* Fix styles
"""


def fake_lmp(tmp_path, packages="PLUGIN", bond=""):
    """An executable that answers -h like LAMMPS 29 Sep 2021."""
    (tmp_path / "help.txt").write_text(HELP.format(packages=packages, bond=bond))
    exe = tmp_path / "lmp"
    exe.write_text(f"#!/bin/sh\ncat {tmp_path / 'help.txt'}\n")
    exe.chmod(exe.stat().st_mode | stat.S_IXUSR)
    return exe


def fake_plugin(tmp_path, version=20210929):
    path = tmp_path / launch.PLUGIN_FILENAME
    path.write_bytes(b"\x7fELF...\0viscocrack-plugin-build: lammps %d (29 Sep 2021)\0..." % version)
    return path


@pytest.fixture
def site(monkeypatch):
    for name in (launch.ENV_LMP, launch.ENV_MPIEXEC, launch.ENV_PLUGIN):
        # set, then removed: monkeypatch then restores it (or its absence) at the end, also
        # when a test's cli.main() sets it in os.environ itself (--lmp, --mpiexec, --plugin)
        monkeypatch.setenv(name, "")
        monkeypatch.delenv(name)

    def set_(**values):
        for name, value in values.items():
            monkeypatch.setenv(getattr(launch, f"ENV_{name.upper()}"), str(value))

    return set_


def test_the_wheel_by_default(site):
    assert not launch.site_lammps()
    assert launch.lmp_command() == [launch.lmp_executable()]
    assert launch.lammps_command(1) == [launch.lmp_executable()]
    assert launch.lammps_command(2) == [launch.mpiexec(), "-n", "2", launch.lmp_executable()]
    assert launch.deck_plugin_args() == []
    assert launch.plugin_build_version(launch.plugin_path()) == \
        __import__("viscocrack").LAMMPS_BUILD_VERSION_INT


def test_launcher_lines(site):
    site(mpiexec="srun --cpu-bind=cores")
    assert launch.launcher(64) == ["srun", "--cpu-bind=cores", "-n", "64"]
    site(mpiexec="mpirun -np {n} --bind-to core")
    assert launch.launcher(8) == ["mpirun", "-np", "8", "--bind-to", "core"]
    site(lmp="/opt/lammps/bin/lmp -sf opt")
    assert launch.lammps_command(4) == ["mpirun", "-np", "4", "--bind-to", "core",
                                        "/opt/lammps/bin/lmp", "-sf", "opt"]


def test_site_mpiexec_is_not_this_environments(site, tmp_path, monkeypatch):
    bin_ = tmp_path / "bin"
    bin_.mkdir()
    fake = fake_lmp(bin_)
    fake.rename(bin_ / "mpirun")
    monkeypatch.setenv("PATH", f"{launch._bin_dir()}{os.pathsep}{bin_}")
    site(lmp="lmp")
    assert launch.launcher(2) == [str(bin_ / "mpirun"), "-n", "2"]


def test_what_lmp_h_tells(site, tmp_path):
    build = launch.probe_lammps((str(fake_lmp(tmp_path)),))
    assert build.version == "29 Sep 2021 - Update 2" and build.version_int == 20210929
    assert build.mpi.startswith("MPI v3.1: Open MPI v4.1.4") and build.plugins
    assert not build.builtin


def test_a_plugin_for_that_lammps(site, tmp_path):
    site(lmp=fake_lmp(tmp_path), plugin=fake_plugin(tmp_path))
    build, plugin = launch.check_site_lammps()
    assert plugin == tmp_path / launch.PLUGIN_FILENAME and build.version_int == 20210929
    assert launch.deck_plugin_args() == ["-var", "plugin", str(plugin)]
    assert launch.plugin_load_lines() == f"plugin load {plugin}\n"
    site(plugin=tmp_path)  # its folder does as well
    assert launch.check_site_lammps()[1] == plugin
    assert launch.lammps_environment({"PATH": "/x"}) == {"PATH": "/x"}  # the site's MPI


def test_a_plugin_for_another_lammps_is_refused(site, tmp_path, capsys):
    site(lmp=fake_lmp(tmp_path), plugin=fake_plugin(tmp_path, 20250722))
    with pytest.raises(launch.LammpsVersionError, match="compiled for LAMMPS 20250722 but .* is "
                                                        "LAMMPS 20210929"):
        launch.check_site_lammps()
    assert cli.main(["info"]) == 1
    assert "does not fit" in capsys.readouterr().out
    # unset: the installed plugin, built for the wheel, does not fit either
    os.environ.pop(launch.ENV_PLUGIN)
    with pytest.raises(launch.LammpsVersionError, match="set VISCOCRACK_PLUGIN"):
        launch.deck_plugin_args()


def test_compiled_in_and_no_plugin_package(site, tmp_path):
    # (lmp -h is asked once per command and process: one folder each)
    for d in ("builtin", "bare"):
        (tmp_path / d).mkdir()
    site(lmp=fake_lmp(tmp_path / "builtin", packages="VISCOCRACK", bond="kelvin/break"))
    assert launch.check_site_lammps()[1] is None and launch.deck_plugin_args() == []
    site(lmp=fake_lmp(tmp_path / "bare", packages=""), plugin=fake_plugin(tmp_path))
    with pytest.raises(launch.LammpsVersionError, match="no PLUGIN package"):
        launch.check_site_lammps()
    site(plugin=launch.BUILTIN)
    with pytest.raises(launch.LammpsVersionError, match="no bond style kelvin/break compiled in"):
        launch.check_site_lammps()


def test_cli_flags_set_the_variables(site, tmp_path, capsys):
    lmp = fake_lmp(tmp_path)
    assert cli.main(["info", "--lmp", str(lmp), "--mpiexec", "srun", "--plugin",
                     str(fake_plugin(tmp_path))]) == 0
    out = capsys.readouterr().out
    assert os.environ[launch.ENV_LMP] == str(lmp) and os.environ[launch.ENV_MPIEXEC] == "srun"
    assert "LAMMPS 29 Sep 2021 - Update 2 (20210929)" in out and "launcher srun -n 2" in out
    assert "built for LAMMPS 20210929, loaded by the decks" in out
