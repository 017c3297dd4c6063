"""The strip built inside LAMMPS (inputs/in.strip.lmp) against the one
viscocrack.workflows.lattice builds: the same atoms, IDs, types and bonds, and the
same crack from plain ``lmp -in in.crack.lmp`` with no data file."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from conftest import read_events
from viscocrack.workflows import launch
from viscocrack.workflows.datafile import write_data
from viscocrack.workflows.deck import deck_path
from viscocrack.workflows.lattice import StripParams, build_strip

PREAMBLE = ["units lj", "dimension 2", "atom_style bond", "boundary s s p",
            "special_bonds lj/coul 1 1 1", "newton on off", "comm_modify vel yes",
            "atom_modify map array"]


def lammps_strip(lmp, W, L, strain, grip=1, held=0, crack_line=0):
    lmp.commands_list(PREAMBLE)
    for k, v in (("W", W), ("L", L), ("strain", repr(strain)), ("grip_columns", grip),
                 ("held_columns", held), ("crack_line", crack_line)):
        lmp.command(f"variable {k} index {v}")
    lmp.command(f"include {deck_path('in.strip.lmp')}")
    n = lmp.extract_global("nlocal")
    ids = np.array(lmp.numpy.extract_atom("id"))[:n]
    order = np.argsort(ids)
    x = np.array(lmp.numpy.extract_atom("x"))[:n][order, :2]
    types = np.array(lmp.numpy.extract_atom("type"))[:n][order]
    nb, flat = lmp.gather_bonds()
    b = np.array(flat, dtype=np.int64).reshape(nb, 3)
    pairs = np.sort(b[:, 1:], axis=1) - 1
    key = np.lexsort((pairs[:, 1], pairs[:, 0]))
    return ids[order], x, types, pairs[key], b[key, 0]


@pytest.mark.parametrize("W,L,strain,grip,held,crack_line", [
    (12, 10, 0.02, 1, 0, 0), (50, 31, 0.035, 1, 0, 1), (16, 9, 0.0, 2, 2, 1),
    (13, 8, 0.04, 1, 1, 0),
])
def test_the_lammps_strip_is_the_python_strip(lmp, W, L, strain, grip, held, crack_line):
    ids, x, types, pairs, btypes = lammps_strip(lmp, W, L, strain, grip, held, crack_line)
    s = build_strip(StripParams(W=W, L=L, prestrain=strain, grip_columns=grip,
                                held_columns=held, seed_bond_type=bool(crack_line)))
    assert np.array_equal(ids, s.ids)
    assert np.abs(x - s.positions).max() < 1e-12          # round-off of two formulas
    assert np.array_equal(types, s.types)
    assert np.array_equal(pairs, s.bonds)
    assert np.array_equal(btypes, s.bond_types)


def _crack(tmp_path, name, extra):
    d = tmp_path / name
    d.mkdir()
    proc = subprocess.run([launch.lmp_executable(), "-in", str(deck_path()), "-log", "log.lammps",
                           "-nocite", "-var", "strip_deck", str(deck_path("in.strip.lmp")),
                           "-var", "dump_every", "0", *extra],
                          cwd=d, capture_output=True, text=True, env=launch.lammps_environment())
    assert proc.returncode == 0, proc.stdout[-3000:]
    return read_events(d / "events.txt")


def test_plain_lmp_with_no_data_file_gives_the_python_strips_crack(tmp_path):
    """The default scene (50 x 275 at strain 0.035) from the deck alone and from the
    Python data file: the same bonds break at the same steps, midpoints to round-off as
    the crack amplifies it (the positions of the two files differ by 1e-15; after 545
    breaks the midpoints by 3.5e-8 with the default predicted Verlet, 3.3e-10 with plain
    Verlet: they grow about 9 and 4 times every 100 breaks)."""
    s = build_strip(StripParams(W=50, L=275, prestrain=0.035, u_th=0.1))
    write_data(s, tmp_path / "strip.data")
    built = _crack(tmp_path, "built", [])
    read = _crack(tmp_path, "read", ["-var", "data", str(tmp_path / "strip.data")])
    assert len(built) > 500
    assert np.array_equal(built[:, [0, 2, 3]], read[:, [0, 2, 3]])
    assert np.abs(built[:, 4:6] - read[:, 4:6]).max() < 1e-6


def test_a_missing_data_file_is_an_error_not_a_built_strip(tmp_path):
    proc = subprocess.run([launch.lmp_executable(), "-in", str(deck_path()), "-log", "none",
                           "-nocite", "-var", "data", "nofile"], cwd=tmp_path,
                          capture_output=True, text=True, env=launch.lammps_environment())
    assert proc.returncode != 0 and "data file nofile does not exist" in proc.stdout


def test_viscocrack_decks_copies_a_deck_that_runs_with_plain_lmp(tmp_path):
    vc = str(launch._bin_dir() / "viscocrack")
    listing = subprocess.run([vc, "decks"], capture_output=True, text=True)
    assert listing.returncode == 0 and "in.crack.lmp" in listing.stdout
    assert subprocess.run([vc, "decks", "--copy", "in.crack.lmp", "--to", str(tmp_path)],
                          capture_output=True, text=True).returncode == 0
    assert (tmp_path / "in.crack.lmp").is_file() and (tmp_path / "in.strip.lmp").is_file()
    again = subprocess.run([vc, "decks", "--copy", "in.crack.lmp", "--to", str(tmp_path)],
                           capture_output=True, text=True)
    assert again.returncode == 2 and "--force" in again.stderr
    # the copied deck runs in its folder as it is, building its strip
    proc = subprocess.run([launch.lmp_executable(), "-in", "in.crack.lmp", "-var", "W", "20",
                           "-var", "L", "40", "-var", "strain", "0.06", "-var", "tmax", "200",
                           "-var", "dump_every", "0", "-log", "none", "-nocite"], cwd=tmp_path,
                          capture_output=True, text=True, env=launch.lammps_environment())
    assert proc.returncode == 0, proc.stdout[-2000:]
    assert "viscocrack: done" in proc.stdout and len(read_events(tmp_path / "events.txt")) > 10


def test_viscocrack_lattice_writes_the_strip_with_the_checks_of_run(tmp_path):
    vc = str(launch._bin_dir() / "viscocrack")
    out = tmp_path / "s.data"
    ok = subprocess.run([vc, "lattice", "--W", "16", "--L", "20", "--strain", "0.03",
                         "--held-columns", "2", "--crack-line", "-o", str(out)],
                        capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    s = build_strip(StripParams(W=16, L=20, prestrain=0.03, held_columns=2, seed_bond_type=True))
    ref = tmp_path / "ref.data"
    write_data(s, ref)
    body = lambda p: p.read_text().split("\n", 1)[1]       # noqa: E731 (the title differs)
    assert body(out) == body(ref)
    for argv, name in ((["--W", "3"], "CrackParams.W"), (["--strain", "0.3"], "strain"),
                       (["--W", "15", "--crack-line"], "even W")):
        bad = subprocess.run([vc, "lattice", *argv, "-o", str(tmp_path / "b.data")],
                             capture_output=True, text=True)
        assert bad.returncode == 2 and name in bad.stderr and "Traceback" not in bad.stderr
