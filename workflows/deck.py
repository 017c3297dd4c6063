"""The crack deck's interface, written once: where the decks are, the ``-var``
arguments a run passes to ``inputs/in.crack.lmp`` (its parameters from
:class:`~viscocrack.workflows.params.CrackParams`, its geometry from the strip as
built), and the thermo line it prints (the columns are
:mod:`viscocrack.analysis.columns`).  ``tests/test_deck.py`` holds the deck's
variables, thermo and dump columns against this module.

Examples
--------
>>> from viscocrack.workflows.lattice import build_strip
>>> from viscocrack.workflows.params import CrackParams
>>> p = CrackParams(W=30, L=120, strain=0.045)
>>> g = crack_geometry(build_strip(p.strip_params()), p)
>>> round(g["xcut"], 4), g["ycut"], g["ystop"]
(12.5574, 0.0, 116.5)
"""

from __future__ import annotations

import pathlib
import re

from viscocrack.analysis.columns import THERMO_COLUMNS

from .datafile import data_bond_types

__all__ = ["CRACK_DECK", "DECK_ONLY", "TIP_BAND", "deck_path", "crack_geometry", "crack_deck_args",
           "parse_thermo", "deck_defaults"]

#: the crack scene's deck
CRACK_DECK = "in.crack.lmp"
#: breaks within this distance of a grip [a] do not move the crack tip (the grips
#: failing is not the crack running)
TIP_BAND = 3.0
#: the crack deck's variables that are not CrackParams fields: the run sets them
#: (:func:`crack_deck_args`) or leaves their defaults
DECK_ONLY = {
    "data": "the lattice data file (none: in.strip.lmp builds the strip in LAMMPS)",
    "strip_deck": "the path of in.strip.lmp",
    "resume": "1: continue from the restart file `restart`",
    "restart": "the restart file to continue from",
    "xcut": "x of the seed line (default: mid strip)",
    "ycut": "y where the seed cut starts (default: the lower edge)",
    "ystop": "stop when the tip passes this y (default: far edge - tip_margin)",
    "band": "breaks farther than this from the seed line do not move the tip",
    "tip_band": "the grip margin of that band (default TIP_BAND)",
    "blowup_tol": "energy drift, relative to the stored energy, that stops the run",
    "window_every": "steps between two looks of the moving window at the tip",
    "plugin": "a plugin file the deck loads itself (a LAMMPS that does not autoload it)",
    "nprocs": "MPI ranks (0: extract_setting(), which LAMMPS before 2023 lacks)",
    "nbondtypes": "bond types of the data file (0: extract_setting())",
}


def deck_path(name: str = CRACK_DECK) -> pathlib.Path:
    """An input deck of the package: ``inputs/`` beside the ``workflows`` folder, which
    is the installed ``viscocrack/inputs`` and, in an editable install, the source
    tree's ``inputs/`` (so an edited deck is the one that runs)."""
    path = pathlib.Path(__file__).resolve().parent.parent / "inputs" / name
    if not path.is_file():
        raise FileNotFoundError(f"input deck {name} not found at {path}: reinstall viscocrack "
                                "(pip install .)")
    return path


def crack_geometry(strip, params) -> dict[str, float]:
    """The seed line, its start, the stop and the tip band, from the strip as built.

    The run stops when the tip passes ``ystop``: ``tip_margin`` before the far edge,
    or ``advance`` beyond the lower edge when that is given (a windowed run has no far
    edge).  A resumed run passes the same numbers (its atoms have moved since), so
    they come from the data file's strip, not from the atoms LAMMPS reads back.
    """
    x, y = strip.positions[:, 0], strip.positions[:, 1]
    ystop = (y.min() + params.advance) if params.advance > 0 else (y.max() - params.tip_margin)
    return {"xcut": float(0.5 * (x.min() + x.max())), "ycut": float(y.min()),
            "ystop": float(ystop), "band": float(0.5 * (x.max() - x.min()) - TIP_BAND)}


def crack_deck_args(params, strip, *, data: str = "strip.data",
                    restart: str | None = None) -> list[str]:
    """``-var NAME VALUE`` arguments of one crack run (plus ``restart`` to resume); the
    run adds ``nprocs``.  ``nbondtypes`` is given, not asked of LAMMPS, so that the deck
    runs on LAMMPS without extract_setting() too."""
    values = {"data": data, **params.deck_vars(),
              **{k: repr(v) for k, v in crack_geometry(strip, params).items()},
              "nbondtypes": str(data_bond_types(strip))}
    if restart is not None:
        values.update(resume="1", restart=restart)
    out = []
    for k, v in values.items():
        out += ["-var", k, v]
    return out


def parse_thermo(line: str) -> dict | None:
    """One thermo row of the crack deck as {header: value}, or None for other lines."""
    parts = line.split()
    if len(parts) != len(THERMO_COLUMNS):
        return None
    try:
        return dict(zip(THERMO_COLUMNS, map(float, parts)))
    except ValueError:
        return None


_VAR = re.compile(r"^variable\s+(\S+)\s+index\s+(\S+)", re.M)


def deck_defaults(name: str = CRACK_DECK) -> dict[str, str]:
    """The ``variable NAME index DEFAULT`` lines of a deck: its ``-var`` interface."""
    return dict(_VAR.findall(deck_path(name).read_text()))
