"""LAMMPS data files (``atom_style bond``) of the lattices: the strip of the crack
scene and the fully periodic lattice of the bulk tests.  Coordinates are written with
Python's round-trip ``repr`` (they read back bit for bit) and every file is written
atomically.
"""

from __future__ import annotations

import os
import pathlib
from pathlib import Path

from viscocrack.analysis.files import atomic_write

from .lattice import ATOM_TYPES, N_ATOM_TYPES, Strip
from .periodic import PeriodicLattice

__all__ = ["data_bond_types", "write_data", "write_periodic_data"]


def _write(path, text: str) -> Path:
    return atomic_write(path, lambda p: pathlib.Path(p).write_text(text, encoding="utf-8"),
                        sync=True)


def _data_text(strip, n_bond_types, comment):
    p = strip.params
    title = (
        f"# viscocrack triangular strip: W={p.W} L={p.L} a={p.a!r} "
        f"orientation={p.orientation} grip_columns={p.grip_columns} "
        f"prestrain={p.prestrain!r} seed_bond_type={p.seed_bond_type} "
        f"box_margin={p.box_margin!r}"
    )
    if comment:
        title += f" | {comment}"
    (xlo, xhi), (ylo, yhi), (zlo, zhi) = strip.box.tolist()
    names = {t: name for name, t in ATOM_TYPES.items()}
    out = [
        title,
        "",
        f"{strip.n_atoms} atoms",
        f"{N_ATOM_TYPES} atom types",
        f"{strip.n_bonds} bonds",
        f"{n_bond_types} bond types",
        "",
        f"{xlo!r} {xhi!r} xlo xhi",
        f"{ylo!r} {yhi!r} ylo yhi",
        f"{zlo!r} {zhi!r} zlo zhi",
        "",
        "Masses",
        "",
    ]
    out += [f"{t} {p.mass!r}  # {names[t]}" for t in range(1, N_ATOM_TYPES + 1)]
    out += ["", "Atoms  # bond", ""]
    out += [
        f"{n + 1} 1 {t} {x!r} {y!r} 0.0"
        for n, (t, (x, y)) in enumerate(zip(strip.types.tolist(), strip.positions.tolist()))
    ]
    out += ["", "Bonds", ""]
    out += [
        f"{b + 1} {t} {u + 1} {v + 1}"
        for b, (t, (u, v)) in enumerate(zip(strip.bond_types.tolist(), strip.bonds.tolist()))
    ]
    out.append("")
    return "\n".join(out)


def data_bond_types(strip) -> int:
    """The bond types :func:`write_data` declares for ``strip`` by default: its largest
    type, and 2 for a strip with a seed bond type."""
    return max(1, int(strip.bond_types.max()) if strip.n_bonds else 1,
               2 if strip.params.seed_bond_type else 1)


def write_data(
    strip: Strip,
    path: str | os.PathLike,
    *,
    bond_types: int | None = None,
    comment: str | None = None,
) -> Path:
    """Write ``strip`` as a LAMMPS data file for ``atom_style bond``.

    Atoms lines are ``atom-ID molecule-ID atom-type x y z`` with molecule-ID 1
    and z = 0; Bonds lines are ``bond-ID bond-type atom1 atom2`` with
    ``atom1 < atom2``. Coordinates are written with Python's round-trip
    ``repr``, so they read back bit for bit. The box is ``strip.box``; read
    it with ``dimension 2`` and ``boundary f f p``. The file is written to a
    temporary file in the same directory and moved into place with
    ``os.replace``, so an interrupted write leaves no partial file. The new
    file has mode 0o644.

    Parameters
    ----------
    strip : Strip
        The strip to write.
    path : str or os.PathLike
        Destination file.
    bond_types : {1, 2, 3}, optional
        Number of bond types in the header; at least the largest type of the strip
        (2 with ``seed_bond_type``, 3 with ``held_columns``).  Default: that type.
    comment : str, optional
        A single line appended to the title line. The title line always
        records the strip parameters.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    top = data_bond_types(strip)
    if bond_types is None:
        bond_types = top
    if isinstance(bond_types, bool) or bond_types not in (1, 2, 3):
        raise ValueError(f"write_data: bond_types = {bond_types!r} is not allowed: need 1, 2 or 3")
    if bond_types < top:
        raise ValueError(
            f"write_data: bond_types = {bond_types} is out of range: the strip has "
            f"bonds of type {top} (seed_bond_type / held_columns); need {top} or more")
    if comment is not None and ("\n" in comment or "\r" in comment):
        raise ValueError("write_data: comment must be a single line")

    return _write(path, _data_text(strip, bond_types, comment))


def write_periodic_data(lat: PeriodicLattice, path: str | os.PathLike, mass: float = 1.0
                        ) -> pathlib.Path:
    """Write an ``atom_style bond`` data file of a periodic lattice (x y, 2D)."""
    n, m = len(lat.positions), len(lat.bonds)
    lines = [
        f"# periodic triangular lattice nx={lat.nx} ny={lat.ny} a={lat.a!r}",
        "",
        f"{n} atoms",
        "1 atom types",
        f"{m} bonds",
        "1 bond types",
        "",
        f"0 {lat.box[0]!r} xlo xhi",
        f"0 {lat.box[1]!r} ylo yhi",
        "-0.5 0.5 zlo zhi",
        "",
        "Masses",
        "",
        f"1 {mass!r}",
        "",
        "Atoms # bond",
        "",
    ]
    lines += [f"{k + 1} 1 1 {x!r} {y!r} 0.0" for k, (x, y) in enumerate(lat.positions.tolist())]
    lines += ["", "Bonds", ""]
    lines += [f"{k + 1} 1 {b0 + 1} {b1 + 1}" for k, (b0, b1) in enumerate(lat.bonds.tolist())]
    return _write(path, "\n".join(lines) + "\n")
