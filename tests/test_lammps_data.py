"""The fast data-file reader (analysis/lammps_data.py) against MDAnalysis's DATA parser:
the same topology, coordinates and box, for files as viscocrack writes them and as
LAMMPS's write_data writes them (shuffled IDs, image flags, velocities, comments)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import run_lmp
from viscocrack.analysis import lammps_data as ld
from viscocrack.analysis.readers import DATA_ATOM_STYLE, universe
from viscocrack.workflows.datafile import write_data
from viscocrack.workflows.lattice import StripParams, build_strip

mda = pytest.importorskip("MDAnalysis")


def reference(path):
    return mda.Universe(str(path), format="DATA", topology_format="DATA",
                        atom_style=DATA_ATOM_STYLE)


def assert_same_universe(u, ref):
    for attr in ("ids", "types", "resids", "resnums", "segids", "masses"):
        got, want = getattr(u.atoms, attr), getattr(ref.atoms, attr)
        assert np.array_equal(got, want), attr
    assert len(u.residues) == len(ref.residues)
    assert list(u._topology.bonds.values) == list(ref._topology.bonds.values)
    assert list(u._topology.bonds.types) == list(ref._topology.bonds.types)
    assert np.array_equal(u.bonds.indices, ref.bonds.indices)
    assert u.atoms.positions.dtype == ref.atoms.positions.dtype
    assert np.array_equal(u.atoms.positions, ref.atoms.positions)
    assert np.array_equal(u.dimensions, ref.dimensions)
    assert u.trajectory.ts.has_velocities == ref.trajectory.ts.has_velocities


@pytest.fixture(scope="module")
def strip_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("data")
    strip = build_strip(StripParams(W=7, L=9, prestrain=0.013))
    return write_data(strip, d / "strip.data"), strip


def test_strip_file_is_read_as_mdanalysis_reads_it(strip_file):
    path, strip = strip_file
    d = ld.read_data(path)
    assert np.array_equal(d.positions[:, :2], strip.positions)    # bit for bit
    assert np.array_equal(d.types, strip.types)
    assert np.array_equal(np.sort(d.bonds, axis=1), strip.bonds)
    assert_same_universe(universe(path), reference(path))


def test_native_and_numpy_parse_alike(strip_file):
    from viscocrack.analysis.dump2d import _native_parser

    assert _native_parser() is not None    # built with the plugin: the native path ran
    path, _ = strip_file
    a, b = ld.read_data(path), ld.read_data(path, native=False)
    for f in ("ids", "types", "resids", "positions", "bond_types", "bonds"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f


WRITE_DATA_DECK = """
units lj
dimension 2
atom_style bond
boundary p p p
lattice hex 1.1547005
region box block 0 5 0 4 -0.5 0.5
create_box 2 box bond/types 2 extra/bond/per/atom 6 extra/special/per/atom 6
create_atoms 1 box
mass 1 1.0
mass 2 2.5
set group all type/fraction 2 0.3 1234
bond_style harmonic
bond_coeff * 1.0 1.0
pair_style zero 1.5
pair_coeff * *
create_bonds many all all 1 0.99 1.01
velocity all create 0.1 4321 loop geom
displace_atoms all random 0.6 0.6 0 999
set atom 1*20 image 1 -1 0
set atom 5*7 mol 3
write_data lmp.data nocoeff
"""


def test_lammps_write_data_file(tmp_path):
    """A file of LAMMPS's write_data: atoms in the order of its ranks' lists (not by ID),
    image flags after z, a Velocities section, comments after section names and masses,
    and positions that LAMMPS wrapped into the periodic box; the molecules are residues."""
    run_lmp(WRITE_DATA_DECK, tmp_path)
    path = tmp_path / "lmp.data"
    text = path.read_text()
    assert "Velocities" in text and "#" in text
    # shuffle the Atoms and the Velocities rows (differently), so that the reader must
    # sort the one by ID and match the other to it by ID
    for section, shuffle in (("Atoms", lambda r: r[::-1]), ("Velocities", lambda r: r[7:] + r[:7])):
        head, rest = text.split(section, 1)
        label, rows, tail = rest.split("\n\n", 2)
        rows = shuffle(rows.strip("\n").split("\n"))
        text = head + section + label + "\n\n" + "\n".join(rows) + "\n\n" + tail
    path.write_text(text)
    ref = reference(path)
    d = ld.read_data(path)
    assert d.velocities is not None and np.any(d.velocities != 0)
    assert len(np.unique(d.resids)) == 2 and len(np.unique(d.types)) == 2
    u = universe(path)
    assert_same_universe(u, ref)
    # velocities as written, matched by ID (MDAnalysis's DATA reader takes them as A/fs,
    # times 1000, and in the order of the Atoms rows, wrong for these shuffled rows)
    vel = np.loadtxt(text.split("Velocities", 1)[1].split("\n\n", 2)[1].split("\n"))
    vel = vel[np.argsort(vel[:, 0])]
    assert np.array_equal(u.atoms.velocities, vel[:, 1:4].astype(np.float32))
    assert not np.allclose(ref.atoms.velocities, 1000 * u.atoms.velocities)


def test_comments_blank_lines_crlf_and_tabs(strip_file, tmp_path):
    """Comments after rows and keywords, blank lines inside sections, CRLF line ends and
    tabs or double blanks in the header read as the plain file does."""
    path, _ = strip_file
    lines = path.read_text().split("\n")
    out = []
    for n, ln in enumerate(lines):
        if ln and ln[0].isdigit() and n % 3 == 0:
            ln += "   # a note"
        if ln.endswith("xlo xhi"):
            ln = ln.replace(" xlo xhi", "\txlo  xhi")
        out.append(ln)
        if ln and ln[0].isdigit() and n % 7 == 0:
            out.append("")
    p = tmp_path / "commented.data"
    p.write_text("\r\n".join(out))
    a, b = ld.read_data(path), ld.read_data(p)
    for f in ("ids", "types", "resids", "positions", "bond_types", "bonds", "box"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f
    assert a.masses == b.masses


@pytest.mark.filterwarnings("ignore:Unknown masses:PendingDeprecationWarning")
def test_no_bonds_and_a_charge_column(tmp_path):
    p = tmp_path / "q.data"
    p.write_text("charged\n\n3 atoms\n1 atom types\n0 2 xlo xhi\n0 2 ylo yhi\n"
                 "-1 1 zlo zhi\n\nAtoms # full\n\n3 1 1 -0.5 1.0 1.5 0.0\n"
                 "1 1 1 0.25 0.5 0.5 0.0\n2 2 1 0.25 1.5 0.5 0.0\n")
    style = "id resid type charge x y z"
    d = ld.read_data(p, atom_style=style)
    assert d.ids.tolist() == [1, 2, 3] and d.charges.tolist() == [0.25, 0.25, -0.5]
    assert d.bonds.shape == (0, 2) and d.masses == {}
    u = mda.Universe(ld.topology(d))
    ref = mda.Universe(str(p), format="DATA", topology_format="DATA", atom_style=style)
    assert np.array_equal(u.atoms.charges, ref.atoms.charges)
    assert np.array_equal(u.atoms.resids, ref.atoms.resids) and len(u.bonds) == 0


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.replace(" atoms\n", " atomz\n", 1), "no 'N atoms' line"),
    (lambda t: t.replace("xlo xhi", "xlo"), "no xlo xhi"),
    (lambda t: t.replace("\nAtoms", "\nAtomz"), "no Atoms section"),
    (lambda t: t.replace("\n1 1 ", "\n1 1 1 ", 1), "section 'Atoms'"),
    (lambda t: t.replace("\n2 1 ", "\n1 1 ", 1), "atom ID 1 appears twice"),
    (lambda t: t[:t.rindex("\n", 0, len(t) - 2)] + "\n", "section 'Bonds'"),
    (lambda t: t.replace("\n5 1 ", "\n5 x ", 1), "could not convert string 'x'"),
    (lambda t: t.rstrip() + "\n999 1 1 2\n", "section 'Bonds'.*says {n_bonds} rows"),
])
def test_bad_files_name_the_file_and_the_place(strip_file, tmp_path, edit, message):
    path, strip = strip_file
    bad = tmp_path / "bad.data"
    bad.write_text(edit(path.read_text()))
    # an extra row: the message gives the header's count, the strip's
    with pytest.raises(ValueError, match=message.format(n_bonds=strip.n_bonds)) as err:
        ld.read_data(bad)
    assert str(bad) in str(err.value)


def test_bond_to_a_missing_atom(strip_file, tmp_path):
    path, strip = strip_file
    text = path.read_text()
    head, bonds = text.rsplit("Bonds", 1)
    first = bonds.strip().split("\n")[0].split()
    bonds = bonds.replace(" ".join(first), " ".join(first[:3] + [str(strip.n_atoms + 5)]), 1)
    bad = tmp_path / "bad.data"
    bad.write_text(head + "Bonds" + bonds)
    with pytest.raises(ValueError, match=rf"bond {first[0]} .*{strip.n_atoms + 5}.*not all in Atoms"):
        ld.read_data(bad)


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothere.data"):
        ld.read_data(tmp_path / "nothere.data")
    with pytest.raises(ValueError, match="misses the field"):
        ld.atom_style_columns("id type x y")
