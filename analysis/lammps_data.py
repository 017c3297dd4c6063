"""Reading LAMMPS data files fast, and the MDAnalysis topology of one.

MDAnalysis's ``DATA`` parser splits every line in Python and reads the file twice
(topology, then coordinates): about 35 us per atom of a strip (atoms and three bonds
each), the largest per-atom part of ``viscocrack analyze`` (benchmarks/ANALYSIS.md).
:func:`read_data` reads the file once and parses each section's numbers in one piece
with the C++ parser built with the plugin (native/dumpparse.cpp; numpy when it is
absent). :func:`topology` turns the result into the ``Topology`` MDAnalysis's parser
gives -- the same atom IDs, types, residues, masses and bonds, atoms sorted by ID --
so ``Universe(topology(d), ...)`` is the universe of ``Universe(path,
format="DATA")`` without its cost.

Velocities are kept as written, matched to atoms by ID (MDAnalysis's DATA reader takes
them as A/fs and multiplies by 1000, and orders them as the Atoms rows, which is
wrong when the two sections list atoms in different orders).

Sections read: Masses, Atoms, Velocities, Bonds; the others (coefficients, angles, ...)
are skipped. Comments (``#`` to the end of a line) are allowed anywhere.
"""

from __future__ import annotations

import dataclasses
import gc
import os
import re

import numpy as np

from .dump2d import _parse_rows

__all__ = ["LammpsData", "read_data", "topology", "atom_style_columns"]

# a section's keyword line: after the title line, every line that starts with a letter
# (a newline first: 5 times faster than a multiline ^, which is tried at every byte)
_KEYWORD = re.compile(rb"\n[ \t]*([A-Za-z][^\n]*)")
_COMMENT = re.compile(rb"#[^\n]*")
_NONBLANK = re.compile(rb"\S")
_COUNTS = {"atoms": "atoms", "bonds": "bonds", "atom types": "atom_types",
           "bond types": "bond_types"}
_BOX = ("xlo xhi", "ylo yhi", "zlo zhi")


def atom_style_columns(atom_style: str) -> dict[str, int]:
    """Column of each field of an Atoms row, from an MDAnalysis ``atom_style`` string.

    Parameters
    ----------
    atom_style : str
        Field names in the order of the columns, as MDAnalysis takes them; ``id``,
        ``type``, ``x``, ``y``, ``z`` are needed, ``resid`` and ``charge`` optional.

    Returns
    -------
    dict
        Field name -> column index.

    Examples
    --------
    >>> atom_style_columns("id resid type x y z")
    {'id': 0, 'resid': 1, 'type': 2, 'x': 3, 'y': 4, 'z': 5}
    """
    names = atom_style.split()
    cols = {n: names.index(n) for n in ("id", "resid", "type", "charge", "x", "y", "z")
            if n in names}
    missing = [n for n in ("id", "type", "x", "y", "z") if n not in cols]
    if missing:
        raise ValueError(f"atom_style {atom_style!r} misses the field(s) "
                         f"{', '.join(missing)} (needs id, type, x, y, z)")
    return cols


@dataclasses.dataclass(frozen=True)
class LammpsData:
    """The atoms and bonds of a LAMMPS data file, atoms sorted by ID.

    Attributes
    ----------
    path : str
    box : (3, 2) ndarray
        (lo, hi) along x, y, z (length).
    tilt : (3,) ndarray or None
        xy xz yz of a triclinic box.
    ids : (N,) ndarray of int64
        Atom IDs, ascending.
    types : (N,) ndarray of int64
    resids : (N,) ndarray of int64 or None
        The molecule column (``resid`` of the atom_style), if it has one.
    charges : (N,) ndarray or None
    positions : (N, 3) ndarray
        As written (length); bit for bit what the file's decimal text gives.
    velocities : (N, 3) ndarray or None
        From a Velocities section (length/time).
    masses : dict
        Atom type -> mass (Masses section; empty without one).
    bond_types : (B,) ndarray of int64
    bonds : (B, 2) ndarray of int64
        The atom *indices* (rows of the arrays above) of each bond, in file order.
    """

    path: str
    box: np.ndarray
    tilt: np.ndarray | None
    ids: np.ndarray
    types: np.ndarray
    resids: np.ndarray | None
    charges: np.ndarray | None
    positions: np.ndarray
    velocities: np.ndarray | None
    masses: dict
    bond_types: np.ndarray
    bonds: np.ndarray

    @property
    def n_atoms(self) -> int:
        return len(self.ids)


def _sections(text, where):
    """(header lines, {keyword: (body start, body end)}) of a data file's bytes."""
    first = text.find(b"\n") + 1    # the title line, whatever it says
    marks = [(m.group(1).partition(b"#")[0].strip().decode("utf-8", "replace"), m.start() + 1,
              m.end()) for m in _KEYWORD.finditer(text, first - 1)]
    head_end = marks[0][1] if marks else len(text)
    header = [ln.partition("#")[0].strip()
              for ln in text[first:head_end].decode("utf-8", "replace").splitlines()]
    spans = {}
    for n, (name, _, end) in enumerate(marks):
        stop = marks[n + 1][1] if n + 1 < len(marks) else len(text)
        if name in spans:
            raise ValueError(f"{where}: section {name!r} appears twice")
        spans[name] = (end, stop)
    return [ln for ln in header if ln], spans


def _header(lines, where):
    counts, box, tilt = {}, {}, None
    for ln in lines:
        words = ln.split()
        ln = " ".join(words)    # LAMMPS takes any blanks between the words
        for key, name in _COUNTS.items():
            if ln.endswith(" " + key) and len(words) == len(key.split()) + 1:
                counts[name] = int(words[0])
        for key in _BOX:
            if ln.endswith(key):
                box[key] = [float(w) for w in words[:2]]
        if ln.endswith("xy xz yz"):
            tilt = np.array([float(w) for w in words[:3]])
    if "atoms" not in counts:
        raise ValueError(f"{where}: no 'N atoms' line in the header")
    missing = [k for k in _BOX if k not in box]
    if missing:
        raise ValueError(f"{where}: the header has no {' / '.join(missing)} line")
    return counts, np.array([box[k] for k in _BOX]), tilt


def _table(text, span, n_rows, where, name, native):
    """The (n_rows, columns) numbers of a section body, parsed in place (a view of the
    file's bytes; a copy only to drop comments); columns from its first row."""
    body = memoryview(text)[span[0]:span[1]]
    if text.find(b"#", span[0], span[1]) >= 0:
        body = _COMMENT.sub(b"", body)
    first = _NONBLANK.search(body)
    if first is None:
        raise ValueError(f"{where}: section {name!r} is empty, the header says {n_rows} rows")
    n_cols = len(bytes(body[first.start():first.start() + 4096]).split(b"\n", 1)[0].split())
    try:
        return _parse_rows(body, n_rows, n_cols, f"{where}, section {name!r}", native=native)
    except ValueError as exc:
        raise ValueError(f"{exc} (the header says {n_rows} rows of {n_cols} numbers)") from None


def _rows_of(ids, wanted):
    """Rows of the sorted ``ids`` holding ``wanted`` (any shape), and where one is missing."""
    rows = np.searchsorted(ids, wanted)
    missing = (rows >= len(ids)) | (ids[np.minimum(rows, len(ids) - 1)] != wanted)
    return rows, missing


def _integers(col, where, what):
    out = col.astype(np.int64)
    if not np.array_equal(out, col):
        raise ValueError(f"{where}: {what} must be integers")
    return out


def read_data(path: str | os.PathLike, *, atom_style: str = "id resid type x y z",
              native: bool = True) -> LammpsData:
    """Read the atoms, velocities, masses and bonds of a LAMMPS data file.

    Parameters
    ----------
    path : str or os.PathLike
    atom_style : str, default ``"id resid type x y z"``
        The columns of the Atoms rows (LAMMPS ``atom_style bond``: id mol type x y z,
        optionally followed by image flags), as MDAnalysis takes them.
    native : bool, default True
        Parse numbers with the C++ parser when it is there (numpy's loadtxt else; the
        same doubles).

    Returns
    -------
    LammpsData

    Raises
    ------
    FileNotFoundError
        No such file.
    ValueError
        A header without atom count or box, a section whose rows are not as many as
        the header says or hold something else than numbers, a bond to an atom ID that
        is not in the Atoms section (the message names the file and the section).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "two.data"
    >>> _ = p.write_text("two atoms\\n\\n2 atoms\\n1 bonds\\n0 2 xlo xhi\\n0 1 ylo yhi\\n"
    ...                  "-0.5 0.5 zlo zhi\\n\\nMasses\\n\\n1 1.0\\n\\nAtoms # bond\\n\\n"
    ...                  "2 1 1 1.0 0.5 0.0\\n1 1 1 0.0 0.5 0.0\\n\\nBonds\\n\\n1 1 1 2\\n")
    >>> d = read_data(p)
    >>> d.ids.tolist(), d.positions[:, 0].tolist(), d.bonds.tolist()
    ([1, 2], [0.0, 1.0], [[0, 1]])
    """
    path = os.fspath(path)
    where = f"LAMMPS data file {path!r}"
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{where} does not exist")
    with open(path, "rb") as fh:
        text = fh.read()
    header, spans = _sections(text, where)
    counts, box, tilt = _header(header, where)
    cols = atom_style_columns(atom_style)
    n = counts["atoms"]

    masses = {}
    if "Masses" in spans:
        body = text[slice(*spans["Masses"])].decode("utf-8", "replace")
        for ln in body.splitlines():
            words = ln.partition("#")[0].split()
            if words:
                masses[int(words[0])] = float(words[1])

    if n == 0:
        raise ValueError(f"{where}: the header says 0 atoms")
    if "Atoms" not in spans:
        raise ValueError(f"{where}: no Atoms section")
    table = _table(text, spans["Atoms"], n, where, "Atoms", native)
    if table.shape[1] <= max(cols.values()):
        raise ValueError(f"{where}: Atoms rows have {table.shape[1]} columns, atom_style "
                         f"{atom_style!r} needs {max(cols.values()) + 1}")
    ids_file = _integers(table[:, cols["id"]], where, "atom IDs")
    order = np.argsort(ids_file, kind="stable")
    ids = ids_file[order]
    if n > 1 and np.any(ids[1:] == ids[:-1]):
        dup = int(ids[1:][ids[1:] == ids[:-1]][0])
        raise ValueError(f"{where}: atom ID {dup} appears twice in the Atoms section")
    positions = table[np.ix_(order, [cols["x"], cols["y"], cols["z"]])]
    types = _integers(table[order, cols["type"]], where, "atom types")
    resids = (_integers(table[order, cols["resid"]], where, "molecule IDs")
              if "resid" in cols else None)
    charges = table[order, cols["charge"]] if "charge" in cols else None
    del table

    velocities = None
    if "Velocities" in spans:
        vt = _table(text, spans["Velocities"], n, where, "Velocities", native)
        vid = _integers(vt[:, 0], where, "Velocities IDs")
        idx, missing = _rows_of(ids, vid)
        if np.any(missing):
            raise ValueError(f"{where}: section 'Velocities' names atom IDs not in Atoms")
        if len(np.unique(idx)) != n:
            raise ValueError(f"{where}: section 'Velocities' lists an atom ID twice")
        velocities = np.zeros((n, 3))
        velocities[idx] = vt[:, 1:4]

    nb = counts.get("bonds", 0)
    bond_types = np.zeros(0, dtype=np.int64)
    bonds = np.zeros((0, 2), dtype=np.int64)
    if nb:
        if "Bonds" not in spans:
            raise ValueError(f"{where}: the header says {nb} bonds but there is no Bonds section")
        bt = _table(text, spans["Bonds"], nb, where, "Bonds", native)
        if bt.shape[1] < 4:
            raise ValueError(f"{where}: Bonds rows need 4 columns (id type atom1 atom2)")
        bond_types = _integers(bt[:, 1], where, "bond types")
        ends = _integers(bt[:, 2:4], where, "bond atom IDs")
        bond_ids = bt[:, 0]
        del bt
        bonds, bad = _rows_of(ids, ends)
        if np.any(bad):
            row = int(np.nonzero(bad.any(axis=1))[0][0])
            raise ValueError(f"{where}: bond {int(bond_ids[row])} (row {row + 1} of Bonds) "
                             f"names atom IDs {ends[row].tolist()}, not all in Atoms")

    return LammpsData(
        path=path, box=box, tilt=tilt, ids=ids,
        types=types, resids=resids, charges=charges,
        positions=positions, velocities=velocities, masses=masses,
        bond_types=bond_types, bonds=bonds,
    )


def dimensions(d: LammpsData) -> np.ndarray:
    """The box as MDAnalysis's DATA reader gives it: [lx, ly, lz, alpha, beta, gamma]
    (float32, lengths from the float32 bounds as it computes them)."""
    lo, hi = d.box.astype(np.float32).T
    if d.tilt is None:
        return np.array([*(hi - lo), 90.0, 90.0, 90.0], dtype=np.float32)
    from MDAnalysis.lib.mdamath import triclinic_box

    xy, xz, yz = d.tilt.astype(np.float32)
    lx, ly, lz = hi - lo
    return triclinic_box(np.array([lx, 0, 0], dtype=np.float32),
                         np.array([xy, ly, 0], dtype=np.float32),
                         np.array([xz, yz, lz], dtype=np.float32))


def _bonds(cls, pairs, types):
    """``cls(values, types)`` for index pairs, the lower index first as MDAnalysis keeps
    them.  Its constructor checks each pair in Python (a second per 600 000 bonds);
    the pairs here are integers by construction, so the checked constructor's inner
    one is called when MDAnalysis exposes it."""
    pairs = np.sort(np.asarray(pairs, dtype=np.int64).reshape(-1, 2), axis=1)
    # one int object per atom, shared by its bonds (as MDAnalysis's parser shares them):
    # half the memory of an int per bond end
    index = list(range(int(pairs.max()) + 1 if len(pairs) else 0))
    values = list(zip(map(index.__getitem__, pairs[:, 0].tolist()),
                      map(index.__getitem__, pairs[:, 1].tolist())))
    inner = getattr(cls.__init__, "__wrapped__", None)
    if inner is None:
        return cls(values, types)
    attr = cls.__new__(cls)
    inner(attr, values, types)
    return attr


def topology(d: LammpsData):
    """The MDAnalysis ``Topology`` of a data file, as MDAnalysis's DATA parser makes it.

    Atom IDs, types (strings, as in the file), residues from the molecule column
    (``resid``; one residue without it), segment ``SYSTEM``, masses by type (if the
    file has a Masses section), charges (if the atom_style has them), bonds with their
    types, and empty angles, dihedrals and impropers.

    Parameters
    ----------
    d : LammpsData

    Returns
    -------
    MDAnalysis.core.topology.Topology
    """
    # millions of small tuples: the cyclic collector, run again and again while they
    # are made, would cost twice the making (and finds no cycles in them)
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        return _topology(d)
    finally:
        if was_enabled:
            gc.enable()


def _topology(d):
    from MDAnalysis.core import topologyattrs as ta
    from MDAnalysis.core.topology import Topology
    from MDAnalysis.topology.base import squash_by

    n = d.n_atoms
    type_names = {t: str(t) for t in np.unique(d.types).tolist()}
    names = np.array([type_names[t] for t in d.types.tolist()], dtype=object)
    attrs = [ta.Atomtypes(names)]
    if d.charges is not None:
        attrs.append(ta.Charges(d.charges.astype(np.float32)))
    if d.masses:
        missing = sorted(set(type_names) - set(d.masses))
        if missing:
            raise ValueError(f"LAMMPS data file {d.path!r}: no mass for atom type(s) {missing}")
        lut = {t: d.masses[t] for t in type_names}
        attrs.append(ta.Masses(np.array([lut[t] for t in d.types.tolist()], dtype=np.float64)))
    resids = (d.resids if d.resids is not None else np.ones(n, dtype=np.int64)).astype(np.int32)
    residx, res, _ = squash_by(resids)
    attrs += [ta.Atomids(d.ids.astype(np.int32)), ta.Resids(res), ta.Resnums(res.copy()),
              ta.Segids(np.array(["SYSTEM"], dtype=object))]
    top = Topology(n, len(res), 1, attrs=attrs, atom_resindex=residx)
    bond_names = {t: str(t) for t in np.unique(d.bond_types).tolist()}
    top.add_TopologyAttr(_bonds(ta.Bonds, d.bonds,
                                [bond_names[t] for t in d.bond_types.tolist()]))
    for attr in (ta.Angles, ta.Dihedrals, ta.Impropers):
        top.add_TopologyAttr(attr((), ()))
    return top
