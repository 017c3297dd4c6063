"""Tests of workflows/lattice.py: strip geometry, groups, pre-strain, data files.

Tolerances: geometry in float64 to 1e-12 (times a); MDAnalysis stores float32
positions, so read-back positions to 1e-4.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from viscocrack.workflows import datafile, lattice
StripParams = lattice.StripParams
build_strip = lattice.build_strip

SIZES = [(4, 4), (5, 4), (4, 7), (6, 9), (7, 5), (12, 30), (50, 13)]
ORIENTATIONS = ["paper", "rotated"]
S = math.sqrt(3.0) / 2.0


def brute_force_pairs(pos, r):
    """All pairs (i < j) closer than r, by comparing every pair."""
    d = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=-1)
    i, j = np.nonzero(np.triu(d < r, k=1))
    return set(zip(i.tolist(), j.tolist()))


def bond_set(strip):
    return set(map(tuple, strip.bonds.tolist()))


# --------------------------------------------------------------------- counts


@pytest.mark.parametrize("orientation", ORIENTATIONS)
@pytest.mark.parametrize("W,L", SIZES)
def test_counts_closed_form(W, L, orientation):
    p = StripParams(W, L, orientation=orientation)
    s = build_strip(p)
    n_bonds = 3 * W * L - 2 * W - 2 * L + 1
    if orientation == "paper":
        assert n_bonds == W * (L - 1) + (W - 1) * (2 * L - 1)
    else:
        assert n_bonds == L * (W - 1) + (L - 1) * (2 * W - 1)
    assert s.n_atoms == W * L == p.n_atoms
    assert s.n_bonds == n_bonds == p.n_bonds
    assert lattice.expected_counts(W, L, orientation) == (W * L, n_bonds)


@pytest.mark.parametrize("orientation", ORIENTATIONS)
@pytest.mark.parametrize("W,L", SIZES)
def test_bonds_are_exactly_the_nearest_neighbours(W, L, orientation):
    from scipy.spatial import cKDTree

    a = 1.7
    s = build_strip(StripParams(W, L, a=a, orientation=orientation))
    pos = s.reference_positions
    # next-nearest distance is sqrt(3) a, so a cut at 1.01 a is unambiguous
    kd = cKDTree(pos).query_pairs(r=1.01 * a, output_type="set")
    assert bond_set(s) == kd
    if s.n_atoms <= 400:
        assert bond_set(s) == brute_force_pairs(pos, 1.01 * a)
    # nothing between a and sqrt(3) a
    assert cKDTree(pos).query_pairs(r=math.sqrt(3.0) * a * (1 - 1e-9)) == kd
    # no node has more than 6 neighbours; interior nodes have exactly 6
    coord = np.bincount(s.bonds.ravel(), minlength=s.n_atoms)
    assert coord.max() == 6
    interior = (
        (s.column > 0) & (s.column < W - 1) & (s.row > 0) & (s.row < L - 1)
    )
    assert np.all(coord[interior] == 6)


@pytest.mark.parametrize("orientation", ORIENTATIONS)
@pytest.mark.parametrize("a", [1.0, 0.37, 2.5])
def test_every_bond_length_is_a(a, orientation):
    s = build_strip(StripParams(9, 11, a=a, orientation=orientation))
    i, j = s.bonds.T
    r = np.linalg.norm(s.positions[i] - s.positions[j], axis=1)
    np.testing.assert_allclose(r, a, rtol=0, atol=1e-12 * a)
    np.testing.assert_array_equal(s.positions, s.reference_positions)


@pytest.mark.parametrize("orientation", ORIENTATIONS)
def test_bond_list_layout(orientation):
    s = build_strip(StripParams(8, 10, orientation=orientation))
    b = s.bonds
    assert b.dtype.kind == "i"
    assert np.all(b[:, 0] < b[:, 1])
    assert b.min() == 0 and b.max() == s.n_atoms - 1
    assert len(bond_set(s)) == len(b)  # each bond once
    order = np.lexsort((b[:, 1], b[:, 0]))
    np.testing.assert_array_equal(order, np.arange(len(b)))
    np.testing.assert_array_equal(s.bond_types, 1)


def test_geometry_paper_orientation():
    a = 1.3
    s = build_strip(StripParams(5, 6, a=a))
    n = 3 * 5 + 2  # i = 2, j = 3
    assert (s.column[n], s.row[n]) == (2, 3)
    np.testing.assert_allclose(s.positions[n], [2 * S * a, 3 * a], atol=1e-12)
    n = 1 * 5 + 3  # i = 3 (odd column, shifted by a/2), j = 1
    np.testing.assert_allclose(s.positions[n], [3 * S * a, 1.5 * a], atol=1e-12)
    # columns along y: vertical bonds exist
    i, j = s.bonds.T
    d = s.positions[j] - s.positions[i]
    assert np.any(np.abs(d[:, 0]) < 1e-12)
    assert not np.any(np.abs(d[:, 1]) < 1e-12)


def test_geometry_rotated_orientation():
    a = 1.3
    s = build_strip(StripParams(5, 6, a=a, orientation="rotated"))
    n = 3 * 5 + 2  # i = 2, j = 3 (odd row, shifted by a/2)
    np.testing.assert_allclose(s.positions[n], [2.5 * a, 3 * S * a], atol=1e-12)
    n = 2 * 5 + 4
    np.testing.assert_allclose(s.positions[n], [4 * a, 2 * S * a], atol=1e-12)
    # rows along x: horizontal bonds exist, no vertical ones
    i, j = s.bonds.T
    d = s.positions[j] - s.positions[i]
    assert np.any(np.abs(d[:, 1]) < 1e-12)
    assert not np.any(np.abs(d[:, 0]) < 1e-12)
    # W nodes across x in every row, L rows along y
    assert len(np.unique(np.round(s.positions[:, 1], 9))) == 6
    assert np.all(np.bincount(s.row) == 5)


def test_rotated_is_paper_turned_by_90_degrees():
    # rotated W x L node (i, j) is paper L x W node (j, i) with x and y swapped
    W, L = 6, 9
    r = build_strip(StripParams(W, L, orientation="rotated"))
    p = build_strip(StripParams(L, W, orientation="paper"))
    to_paper = r.column * L + r.row  # paper index of each rotated node
    np.testing.assert_array_equal(p.column[to_paper], r.row)
    np.testing.assert_array_equal(p.row[to_paper], r.column)
    np.testing.assert_allclose(
        r.reference_positions, p.reference_positions[to_paper][:, ::-1], atol=1e-12
    )
    mapped = {tuple(sorted(b)) for b in to_paper[r.bonds].tolist()}
    assert mapped == bond_set(p)


# --------------------------------------------------------------------- groups


@pytest.mark.parametrize("orientation", ORIENTATIONS)
@pytest.mark.parametrize("W,L,g", [(4, 4, 1), (7, 5, 2), (12, 9, 3), (10, 6, 4)])
def test_groups(W, L, g, orientation):
    s = build_strip(StripParams(W, L, orientation=orientation, grip_columns=g))
    i, j = s.column, s.row
    groups = s.groups
    assert set(groups) == set(lattice.ATOM_TYPES)
    expect = {
        "left_grip": i < g,
        "right_grip": i >= W - g,
        "bottom_edge": (j == 0) & (i >= g) & (i < W - g),
        "top_edge": (j == L - 1) & (i >= g) & (i < W - g),
        "bulk": (j > 0) & (j < L - 1) & (i >= g) & (i < W - g),
    }
    for name, mask in expect.items():
        np.testing.assert_array_equal(groups[name], np.flatnonzero(mask))
        np.testing.assert_array_equal(s.mask(name), mask)
        assert np.all(s.types[mask] == lattice.ATOM_TYPES[name])
    assert len(groups["left_grip"]) == len(groups["right_grip"]) == g * L
    assert len(groups["bottom_edge"]) == len(groups["top_edge"]) == W - 2 * g
    assert len(groups["bulk"]) == (W - 2 * g) * (L - 2)
    assert sum(len(v) for v in groups.values()) == W * L
    assert lattice.ATOM_TYPES == {
        "bulk": 1, "left_grip": 2, "right_grip": 3, "bottom_edge": 4, "top_edge": 5
    }
    # corners belong to the grips
    for n in (0, W - 1, (L - 1) * W, L * W - 1):
        assert s.types[n] in (2, 3)
    # the left grip is the leftmost columns, the right grip the rightmost
    x = s.reference_positions[:, 0]
    free = ~(s.mask("left_grip") | s.mask("right_grip"))
    assert x[s.mask("left_grip")].max() < x[free].min()
    assert x[s.mask("right_grip")].min() > x[free].max()
    with pytest.raises(ValueError, match="group 'grip'"):
        s.group("grip")


# ------------------------------------------------------------------ pre-strain


@pytest.mark.parametrize("orientation", ORIENTATIONS)
@pytest.mark.parametrize("eps", [1e-4, 0.02, 0.05, 0.09])
def test_prestrain_is_the_affine_map(eps, orientation):
    a = 1.2
    p = StripParams(10, 12, a=a, orientation=orientation, prestrain=eps, u_th=0.2)
    s = build_strip(p)
    ref = s.reference_positions
    x_c = 0.5 * (ref[:, 0].min() + ref[:, 0].max())
    assert s.centre_x == pytest.approx(x_c, abs=1e-15)
    assert lattice.centre_x(s) == s.centre_x
    np.testing.assert_allclose(s.positions[:, 0], x_c + (1 + eps) * (ref[:, 0] - x_c),
                               rtol=0, atol=1e-12)
    np.testing.assert_array_equal(s.positions[:, 1], ref[:, 1])
    # the reference state is still the unstrained lattice
    i, j = s.bonds.T
    np.testing.assert_allclose(np.linalg.norm(ref[j] - ref[i], axis=1), a, atol=1e-12)
    # bond stretch = a sqrt((1+eps)^2 nx^2 + ny^2) - a, with n the reference direction
    n = (ref[j] - ref[i]) / a
    expect = a * np.sqrt((1 + eps) ** 2 * n[:, 0] ** 2 + n[:, 1] ** 2) - a
    stretch = np.linalg.norm(s.positions[j] - s.positions[i], axis=1) - a
    np.testing.assert_allclose(stretch, expect, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        lattice.affine_bond_stretch(a, eps, n[:, 0] ** 2), expect, rtol=0, atol=1e-12
    )
    assert stretch.max() == pytest.approx(p.max_bond_stretch, abs=1e-12)
    if orientation == "rotated":  # bonds along x stretch by exactly a*eps
        assert p.max_bond_stretch == pytest.approx(a * eps, rel=1e-12)
    else:  # the diagonal bonds (n_x^2 = 3/4) stretch most
        nx2 = 0.75
        assert p.max_bond_stretch == pytest.approx(
            a * (math.sqrt(1 + (2 * eps + eps**2) * nx2) - 1), rel=1e-12
        )
    # small strain: stretch ~ a eps n_x^2
    np.testing.assert_allclose(stretch, a * eps * n[:, 0] ** 2, atol=a * eps**2)


@pytest.mark.parametrize("orientation", ORIENTATIONS)
def test_prestrain_bound(orientation):
    a, u_th = 1.0, 0.1
    eps_max = lattice.max_prestrain(a, u_th, orientation)
    nx2 = 0.75 if orientation == "paper" else 1.0
    assert lattice.affine_bond_stretch(a, eps_max, nx2) == pytest.approx(u_th, rel=1e-12)
    ok = StripParams(6, 6, orientation=orientation, prestrain=eps_max * (1 - 1e-9))
    assert ok.max_bond_stretch < u_th
    assert StripParams(6, 6, orientation=orientation).max_prestrain == eps_max
    with pytest.raises(ValueError, match=r"^StripParams\.prestrain = .*u_th"):
        StripParams(6, 6, orientation=orientation, prestrain=eps_max * (1 + 1e-9))


def test_box_contains_the_atoms_with_margin():
    for eps, orientation in [(0.0, "paper"), (0.08, "paper"), (0.05, "rotated")]:
        p = StripParams(8, 10, a=1.5, orientation=orientation, prestrain=eps,
                        box_margin=3.0)
        s = build_strip(p)
        lo, hi = s.positions.min(axis=0), s.positions.max(axis=0)
        np.testing.assert_allclose(s.box[:2, 0], lo - 4.5, atol=1e-12)
        np.testing.assert_allclose(s.box[:2, 1], hi + 4.5, atol=1e-12)
        np.testing.assert_array_equal(s.box[2], [-0.5, 0.5])


# --------------------------------------------------------------- seed bonds


@pytest.mark.parametrize("W,L,orientation", [(6, 5, "paper"), (50, 13, "paper"),
                                             (6, 7, "rotated"), (7, 7, "rotated")])
def test_seed_bond_type(W, L, orientation):
    s = build_strip(StripParams(W, L, orientation=orientation, seed_bond_type=True,
                                prestrain=0.03))
    idx = lattice.bonds_crossing_centre(s)
    assert len(idx) == 2 * L - 1
    x = s.positions[:, 0]
    side = np.sign(x[s.bonds[:, 0]] - s.centre_x) * np.sign(x[s.bonds[:, 1]] - s.centre_x)
    np.testing.assert_array_equal(idx, np.flatnonzero(side < 0))
    np.testing.assert_array_equal(np.flatnonzero(s.bond_types == 2), idx)
    assert set(np.unique(s.bond_types)) == {1, 2}
    # no node sits on the centre line
    assert np.min(np.abs(s.reference_positions[:, 0] - s.centre_x)) > 0.2
    # without the flag every bond is type 1, and the crossing set is the same
    s1 = build_strip(StripParams(W, L, orientation=orientation))
    np.testing.assert_array_equal(s1.bond_types, 1)
    np.testing.assert_array_equal(lattice.bonds_crossing_centre(s1), idx)


def test_odd_W_paper_has_no_crossing_bonds():
    s = build_strip(StripParams(7, 5))
    assert len(lattice.bonds_crossing_centre(s)) == 0
    with pytest.raises(ValueError, match=r"^StripParams\.W = 7 .*even W"):
        StripParams(7, 5, seed_bond_type=True)


# --------------------------------------------------------------- validation


@pytest.mark.parametrize(
    "kwargs,name,fragment",
    [
        (dict(W=3, L=10), "W", "W >= 4"),
        (dict(W=-5, L=10), "W", "W >= 4"),
        (dict(W=4.0, L=10), "W", "integer"),
        (dict(W=True, L=10), "W", "integer"),
        (dict(W=10, L=2), "L", "L >= 4"),
        (dict(W=10, L="12"), "L", "integer"),
        (dict(W=10, L=10, a=0.0), "a", "a > 0"),
        (dict(W=10, L=10, a=-1.0), "a", "a > 0"),
        (dict(W=10, L=10, a=float("nan")), "a", "a > 0"),
        (dict(W=10, L=10, orientation="diagonal"), "orientation", "paper"),
        (dict(W=10, L=10, grip_columns=0), "grip_columns", "<= (W - 2) // 2 = 4"),
        (dict(W=10, L=10, grip_columns=5), "grip_columns", "<= (W - 2) // 2 = 4"),
        (dict(W=5, L=10, grip_columns=2), "grip_columns", "<= (W - 2) // 2 = 1"),
        (dict(W=10, L=10, prestrain=-0.01), "prestrain", "0 <= prestrain <"),
        (dict(W=10, L=10, prestrain=0.2), "prestrain", "break at once"),
        (dict(W=10, L=10, prestrain=0.1, orientation="rotated"), "prestrain",
         "break at once"),
        (dict(W=10, L=10, prestrain=0.05, u_th=0.02), "prestrain", "u_th = 0.02"),
        (dict(W=10, L=10, prestrain=float("inf")), "prestrain", "0 <= prestrain <"),
        (dict(W=10, L=10, u_th=0.0), "u_th", "u_th > 0"),
        (dict(W=10, L=10, mass=0.0), "mass", "mass > 0"),
        (dict(W=10, L=10, seed_bond_type="yes"), "seed_bond_type", "True or False"),
        (dict(W=10, L=10, box_margin=0.0), "box_margin", "box_margin > 0"),
    ],
)
def test_validation_names_the_parameter(kwargs, name, fragment):
    with pytest.raises(ValueError) as info:
        StripParams(**kwargs)
    msg = str(info.value)
    assert msg.startswith(f"StripParams.{name} = "), msg
    assert fragment in msg, msg


def test_validation_message_format():
    with pytest.raises(ValueError) as info:
        StripParams(W=3, L=10)
    assert str(info.value) == "StripParams.W = 3 is out of range: need an integer W >= 4"


def test_params_normalised_and_frozen():
    p = StripParams(np.int64(6), 8, a=1, prestrain=0, mass=2)
    assert type(p.W) is int and type(p.a) is float and type(p.prestrain) is float
    assert p == StripParams(6, 8, a=1.0, mass=2.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.W = 10
    s = build_strip(p)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.positions = None
    with pytest.raises(ValueError):
        s.positions[0, 0] = 1.0
    with pytest.raises(TypeError):
        build_strip(dict(W=6, L=8))


# --------------------------------------------------------------- data files


def parse_data(path):
    """Minimal reader: header counts, box, and the Masses/Atoms/Bonds sections."""
    lines = Path(path).read_text().splitlines()
    head, sections, current = {}, {}, None
    for line in lines[1:]:
        body = line.partition("#")[0].strip()
        if not body:
            continue
        if body in ("Masses", "Atoms", "Bonds"):
            current = sections.setdefault(body, [])
            continue
        if current is None:
            words = body.split()
            if words[-1] in ("xhi", "yhi", "zhi"):
                head[words[-1]] = (float(words[0]), float(words[1]))
            else:
                head[" ".join(words[1:])] = int(words[0])
        else:
            current.append(body.split())
    return lines[0], head, sections


@pytest.mark.parametrize("orientation", ORIENTATIONS)
def test_write_data_contents(tmp_path, orientation):
    p = StripParams(8, 9, a=1.1, orientation=orientation, prestrain=0.0371,
                    seed_bond_type=True, mass=2.5)
    s = build_strip(p)
    path = datafile.write_data(s, tmp_path / "strip.data", comment="test run 1")
    assert path == tmp_path / "strip.data"
    title, head, sec = parse_data(path)
    assert title.startswith("# viscocrack") and title.endswith("| test run 1")
    assert head["atoms"] == s.n_atoms and head["bonds"] == s.n_bonds
    assert head["atom types"] == 5 and head["bond types"] == 2
    assert head["xhi"] == tuple(s.box[0]) and head["yhi"] == tuple(s.box[1])
    assert head["zhi"] == (-0.5, 0.5)
    assert sec["Masses"] == [[str(t), "2.5"] for t in range(1, 6)]
    atoms = np.array(sec["Atoms"], dtype=float)
    np.testing.assert_array_equal(atoms[:, 0], np.arange(1, s.n_atoms + 1))
    np.testing.assert_array_equal(atoms[:, 1], 1)
    np.testing.assert_array_equal(atoms[:, 2], s.types)
    np.testing.assert_array_equal(atoms[:, 3:5], s.positions)  # bit for bit
    np.testing.assert_array_equal(atoms[:, 5], 0.0)
    bonds = np.array(sec["Bonds"], dtype=np.int64)
    np.testing.assert_array_equal(bonds[:, 0], np.arange(1, s.n_bonds + 1))
    np.testing.assert_array_equal(bonds[:, 1], s.bond_types)
    np.testing.assert_array_equal(bonds[:, 2:], s.bonds + 1)
    assert np.all(bonds[:, 2] < bonds[:, 3])
    assert [f.name for f in tmp_path.iterdir()] == ["strip.data"]


def test_write_data_bond_types(tmp_path):
    s = build_strip(StripParams(6, 6))
    datafile.write_data(s, tmp_path / "a.data", bond_types=2)
    assert parse_data(tmp_path / "a.data")[1]["bond types"] == 2
    datafile.write_data(s, tmp_path / "b.data")
    assert parse_data(tmp_path / "b.data")[1]["bond types"] == 1
    seeded = build_strip(StripParams(6, 6, seed_bond_type=True))
    with pytest.raises(ValueError, match="bond_types = 1"):
        datafile.write_data(seeded, tmp_path / "c.data", bond_types=1)
    with pytest.raises(ValueError, match="bond_types = 4"):
        datafile.write_data(s, tmp_path / "c.data", bond_types=4)
    held = build_strip(StripParams(12, 6, held_columns=2, seed_bond_type=True))
    with pytest.raises(ValueError, match="bond_types = 2 is out of range"):
        datafile.write_data(held, tmp_path / "c.data", bond_types=2)
    with pytest.raises(ValueError, match="single line"):
        datafile.write_data(s, tmp_path / "c.data", comment="two\nlines")
    assert not (tmp_path / "c.data").exists()


def test_held_columns_mark_the_bonds_next_to_the_grips():
    """Every bond with an atom within held_columns of a grip is type 3, the crack line
    stays type 2, every other bond type 1."""
    p = StripParams(12, 8, grip_columns=1, held_columns=2, seed_bond_type=True)
    s = build_strip(p)
    col = s.column[s.bonds]                       # (M, 2) columns of the two atoms
    near = ((col < 3) | (col >= 9)).any(axis=1)
    crossing = np.zeros(len(s.bonds), bool)
    crossing[lattice.bonds_crossing_centre(s)] = True
    assert np.all(s.bond_types[crossing] == 2)
    assert np.all(s.bond_types[near & ~crossing] == 3)
    assert np.all(s.bond_types[~near & ~crossing] == 1)
    with pytest.raises(ValueError, match="held_columns = 4 is out of range"):
        StripParams(12, 8, held_columns=4)


def test_write_data_is_atomic(tmp_path, monkeypatch):
    s = build_strip(StripParams(6, 6))
    target = tmp_path / "strip.data"
    target.write_text("old contents\n")

    def boom(fd):
        raise OSError("disk full")

    from viscocrack.analysis import files
    monkeypatch.setattr(files.os, "fsync", boom)
    with pytest.raises(OSError, match="disk full"):
        datafile.write_data(s, target)
    # the old file is untouched and no temporary file is left behind
    assert target.read_text() == "old contents\n"
    assert [f.name for f in tmp_path.iterdir()] == ["strip.data"]
    monkeypatch.undo()
    datafile.write_data(s, target)
    assert parse_data(target)[1]["atoms"] == 36


@pytest.mark.parametrize("orientation", ORIENTATIONS)
def test_mdanalysis_reads_data_file(tmp_path, orientation):
    mda = pytest.importorskip("MDAnalysis")
    s = build_strip(StripParams(10, 14, orientation=orientation, prestrain=0.04,
                                seed_bond_type=True))
    path = datafile.write_data(s, tmp_path / "strip.data")
    u = mda.Universe(str(path), format="DATA")
    assert u.atoms.n_atoms == s.n_atoms
    assert len(u.bonds) == s.n_bonds
    np.testing.assert_array_equal(u.atoms.ids, s.ids)
    np.testing.assert_allclose(u.atoms.positions[:, :2], s.positions, atol=1e-4)
    np.testing.assert_allclose(u.atoms.positions[:, 2], 0.0, atol=1e-6)
    np.testing.assert_array_equal(u.atoms.types.astype(int), s.types)
    np.testing.assert_allclose(u.atoms.masses, 1.0)
    assert set(map(tuple, np.sort(u.bonds.indices, axis=1).tolist())) == bond_set(s)
    seed = {tuple(sorted(b.indices.tolist())) for b in u.bonds if b.type == "2"}
    assert seed == set(map(tuple, s.bonds[s.bond_types == 2].tolist()))


def test_lammps_read_data(tmp_path):
    """LAMMPS read_data reads the file back (the installed plugin's kelvin/break)."""
    from viscocrack.workflows import open_lammps

    p = StripParams(12, 16, prestrain=0.05, grip_columns=2, seed_bond_type=True)
    s = build_strip(p)
    path = datafile.write_data(s, tmp_path / "strip.data")

    lmp = open_lammps()
    try:
        for cmd in [
            "units lj",
            "dimension 2",
            "atom_style bond",
            "boundary f f p",
            "special_bonds lj/coul 1 1 1",
            "comm_modify vel yes",
            f"read_data {path}",
            "bond_style kelvin/break",
            "bond_coeff * 1.0 1.0 0.5 0.1",
        ]:
            lmp.command(cmd)
        assert lmp.get_natoms() == s.n_atoms
        assert lmp.extract_global("nbonds") == s.n_bonds
        assert lmp.extract_setting("ntypes") == 5
        assert lmp.extract_setting("nbondtypes") == 2
        assert lmp.extract_global("boxlo") == pytest.approx(list(s.box[:, 0]), abs=0)
        assert lmp.extract_global("boxhi") == pytest.approx(list(s.box[:, 1]), abs=0)
        # positions and types by atom ID (serial: all atoms are local)
        ids = np.array(lmp.numpy.extract_atom("id"))
        x = np.array(lmp.numpy.extract_atom("x"))[: len(ids)]
        t = np.array(lmp.numpy.extract_atom("type"))
        order = np.argsort(ids)
        np.testing.assert_array_equal(x[order, :2], s.positions)
        np.testing.assert_array_equal(t[order], s.types)
        # groups by type have the expected sizes
        for name, typ in lattice.ATOM_TYPES.items():
            lmp.command(f"group {name} type {typ}")
            lmp.command(f"variable n_{name} equal count({name})")
            assert lmp.extract_variable(f"n_{name}") == len(s.group(name))
        # bond type 2 holds the seed bonds
        lmp.command("compute bt all property/local btype")
        lmp.command("run 0")
        bt = np.array(lmp.numpy.extract_compute("bt", 2, 1))
        assert np.count_nonzero(bt == 2) == 2 * p.L - 1
        # the pre-strained lattice has the stretch the model predicts
        lmp.command("compute bl all bond/local dist")
        lmp.command("run 0")
        dist = np.array(lmp.numpy.extract_compute("bl", 2, 1))
        assert dist.max() - p.a == pytest.approx(p.max_bond_stretch, abs=1e-12)
    finally:
        lmp.close()
