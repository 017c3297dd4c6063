"""Shared helpers: every test drives the real LAMMPS wheel with the installed plugin."""

from __future__ import annotations

import os
import pathlib
import subprocess

import numpy as np
import pytest

from viscocrack.workflows import launch, open_lammps

NPROC = os.cpu_count() or 1

# the common preamble of a 2D kelvin/break deck: no pair style, no 1-3/1-4 lists
PREAMBLE = """
units lj
dimension 2
atom_style bond
boundary {boundary}
special_bonds lj/coul 1 1 1
comm_modify vel yes
newton {newton}
atom_modify map array
"""


def preamble(boundary: str = "p p p", newton: str = "on off") -> list[str]:
    return [c for c in PREAMBLE.format(boundary=boundary, newton=newton).splitlines() if c.strip()]


@pytest.fixture
def lmp():
    """A fresh in-process LAMMPS with the plugin, closed after the test."""
    handle = open_lammps()
    yield handle
    handle.close()


def run_lmp(script: str, cwd: pathlib.Path, np_: int = 1, extra: list[str] | None = None,
            check: bool = True, timeout: float = 600) -> subprocess.CompletedProcess:
    """Run ``script`` with the wheel's ``lmp`` (plugin by entry point, no plugin load),
    under ``mpiexec -n np_`` when np_ > 1."""
    inp = cwd / "in.test"
    inp.write_text(script)
    cmd = [launch.lmp_executable(), "-in", str(inp), "-log", "log.lammps", "-nocite"]
    if np_ > 1:
        cmd = [launch.mpiexec(), "-n", str(np_)] + cmd
    cmd += extra or []
    env = dict(os.environ)
    env.pop("LAMMPS_PLUGIN_PATH", None)
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"lmp failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return proc


def read_events(path: pathlib.Path) -> np.ndarray:
    """Rows of a kelvin/break/events file: step time id1 id2 x y z stretch."""
    rows = [ln for ln in pathlib.Path(path).read_text().splitlines() if ln and not ln.startswith("#")]
    return np.array([r.split() for r in rows], dtype=float).reshape(-1, 8)


def sorted_atoms(lmp, name: str) -> np.ndarray:
    """A per-atom array gathered on this rank, ordered by atom ID."""
    n = lmp.extract_global("nlocal")
    ids = np.array(lmp.numpy.extract_atom("id"))[:n]
    arr = np.array(lmp.numpy.extract_atom(name))[:n]
    return arr[np.argsort(ids)]


def books(lmp, cid: str = "kb") -> np.ndarray:
    """compute kelvin/break vector: dissipated energy, broken-bond energy, broken count."""
    from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR

    return np.array(lmp.numpy.extract_compute(cid, LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR), dtype=float)


def energy_thermo(lmp, cid: str = "kb") -> None:
    """Thermo that tallies ke and ebond as totals (not per atom) on every output."""
    lmp.command(f"compute {cid} all kelvin/break")
    lmp.command(f"thermo_style custom step ke ebond c_{cid}[1] c_{cid}[2] c_{cid}[3]")
    lmp.command("thermo_modify norm no")


def total_energy(lmp, cid: str = "kb") -> float:
    """ke + ebond + dissipated + carried away by broken bonds, at the last step."""
    d = books(lmp, cid)
    return lmp.get_thermo("ke") + lmp.get_thermo("ebond") + d[0] + d[1]


_TWO_ATOMS = """two atoms on the x axis

2 atoms
1 atom types
1 bonds
1 bond types

-10 10 xlo xhi
-10 10 ylo yhi
-0.5 0.5 zlo zhi

Masses

1 1.0

Atoms # bond

1 1 1 0.0 0.0 0.0
2 1 1 {x2!r} 0.0 0.0

Bonds

1 1 1 2
"""


def two_atoms_data(x2: float) -> str:
    """LAMMPS data file (atom_style bond): atom 1 at the origin, atom 2 at (x2, 0), one bond."""
    return _TWO_ATOMS.format(x2=float(x2))

