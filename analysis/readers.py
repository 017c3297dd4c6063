"""Readers of the files a viscocrack run writes.

* :func:`read_events` -- the broken-bond event file of ``fix kelvin/break/events``;
* :func:`read_thermo` -- the thermo blocks of a LAMMPS log file;
* :func:`universe` -- an MDAnalysis ``Universe`` from the lattice data file
  (atoms, bonds, atom types) and, optionally, a LAMMPS dump trajectory.

Every reader only reads: nothing is ever written, moved or truncated. A missing
file raises ``FileNotFoundError`` and a malformed one ``ValueError``; both
messages name the file (and, for a bad row, its line number).

Units are those of the run (lattice units: K = m = a = 1, time sqrt(m/K)).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .dump2d import _box_origin, _dump2d_reader
from .lammps_data import dimensions, read_data, topology

__all__ = [
    "EVENT_COLUMNS",
    "Events",
    "check_events",
    "read_events",
    "read_thermo",
    "read_thermo_runs",
    "universe",
    "bond_indices",
    "DATA_ATOM_STYLE",
]

#: Columns of a ``fix kelvin/break/events`` row, in file order.
EVENT_COLUMNS = ("step", "time", "id1", "id2", "x", "y", "z", "stretch")
_INT_COLUMNS = ("step", "id1", "id2")

#: MDAnalysis ``atom_style`` of the data files written by
#: :func:`viscocrack.workflows.lattice.write_data` (LAMMPS ``atom_style bond``).
DATA_ATOM_STYLE = "id resid type x y z"


def _need_file(path, what):
    """``Path(path)``, or FileNotFoundError naming the missing file."""
    p = Path(os.fspath(path))
    if not p.exists():
        raise FileNotFoundError(f"{what} {str(p)!r} does not exist")
    if not p.is_file():
        raise FileNotFoundError(f"{what} {str(p)!r} is not a regular file")
    return p


# ---------------------------------------------------------------------------
# broken-bond events
# ---------------------------------------------------------------------------


def _readonly(a, dtype):
    a = np.array(a, dtype=dtype, copy=True).reshape(-1)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Events:
    """Broken-bond events, one entry per broken bond, in file order.

    All arrays are read-only, one-dimensional and of the same length.

    Attributes
    ----------
    step : numpy.ndarray of int64
        Time step at which the bond broke.
    time : numpy.ndarray of float64
        Simulation time of the break (time units, sqrt(m/K) in lattice units).
    id1, id2 : numpy.ndarray of int64
        LAMMPS atom IDs of the two ends, ``id1 < id2``.
    x, y, z : numpy.ndarray of float64
        Bond midpoint at breaking (length units, a in lattice units).
    stretch : numpy.ndarray of float64
        ``r - r0`` at breaking (length units).
    source : str or None
        The file the events were read from, if any.
    """

    step: np.ndarray
    time: np.ndarray
    id1: np.ndarray
    id2: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    stretch: np.ndarray
    source: str | None = field(default=None)

    def __post_init__(self):
        n = None
        for name in EVENT_COLUMNS:
            dtype = np.int64 if name in _INT_COLUMNS else np.float64
            arr = _readonly(getattr(self, name), dtype)
            if n is None:
                n = arr.size
            elif arr.size != n:
                raise ValueError(
                    f"Events.{name} has {arr.size} entries, but Events.step has {n}: "
                    "every column needs one entry per broken bond"
                )
            object.__setattr__(self, name, arr)

    def __len__(self) -> int:
        return int(self.step.size)

    @property
    def xy(self) -> np.ndarray:
        """Midpoints in the plane, shape (n, 2) (length units)."""
        return np.column_stack([self.x, self.y])

    def subset(self, index) -> Events:
        """Events selected by a boolean mask or an index array (same order)."""
        kw = {name: getattr(self, name)[index] for name in EVENT_COLUMNS}
        return Events(**kw, source=self.source)

    @classmethod
    def empty(cls, source: str | None = None) -> Events:
        """No events."""
        return cls(*([()] * len(EVENT_COLUMNS)), source=source)


def check_events(events) -> Events:
    """``events``, or TypeError unless it is an :class:`Events`."""
    if not isinstance(events, Events):
        raise TypeError(f"need an Events (from read_events), got {type(events).__name__}")
    return events


_INT_RE = re.compile(r"[+-]?\d+\Z")


def read_events(path: str | os.PathLike, *, drop_truncated: bool = False) -> Events:
    """Read a broken-bond event file of ``fix kelvin/break/events``.

    The file starts with '#' comment lines (the fix writes two: a title and the
    column names ``step time id1 id2 x y z stretch``); every other non-blank
    line is one broken bond: ``step time id1 id2 x y z stretch`` with integer
    step and IDs, ``id1 < id2``, rows sorted by step. Blank lines and further
    '#' lines are skipped. A file with only the header is valid (no bond
    broke) and gives 0 events. The fix ends every row with a newline, so a
    last row without one was cut off by an interrupted write (even if its
    fields still parse: the last number may be cut short).

    Parameters
    ----------
    path : str or os.PathLike
        The event file.
    drop_truncated : bool, default False
        If True, drop a last row cut off by an interrupted write (no newline)
        instead of raising, to analyse the events of a run that died. Every
        other row must still be well formed.

    Returns
    -------
    Events
        Columns as numpy arrays; ``len(events)`` rows; ``events.source`` is
        ``str(path)``.

    Raises
    ------
    FileNotFoundError
        The file does not exist (the message names it).
    ValueError
        The file is empty (no header: the run died before the fix opened it),
        does not start with a '#' header, or a row is malformed: not 8
        fields, a non-integer step or ID, a non-number, ``id1 >= id2``, or a
        step smaller than the previous row's (rows not sorted), or the last
        row is cut off (no newline, unless ``drop_truncated``). The message
        names the file and the 1-based line number.
    """
    p = _need_file(path, "broken-bond event file")
    text = p.read_text(encoding="utf-8", errors="replace")
    where = str(p)
    if not text.strip():
        raise ValueError(
            f"broken-bond event file {where!r} is empty: no '#' header line "
            "(the run may have died before fix kelvin/break/events opened it)"
        )
    lines = text.splitlines()
    first = next(i for i, ln in enumerate(lines) if ln.strip())
    if not lines[first].lstrip().startswith("#"):
        raise ValueError(
            f"broken-bond event file {where!r}, line {first + 1}: expected the '#' "
            "header of fix kelvin/break/events, found "
            f"{lines[first][:60]!r}; is this an event file?"
        )
    ends_with_newline = text.endswith(("\n", "\r"))

    cols = {name: [] for name in EVENT_COLUMNS}
    last_step = None
    for k, line in enumerate(lines):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        lineno = k + 1
        cut_off = k == len(lines) - 1 and not ends_with_newline

        def bad(why):
            return ValueError(
                f"broken-bond event file {where!r}, line {lineno}: {why}; "
                f"need 8 fields 'step time id1 id2 x y z stretch', got {s[:80]!r}"
            )

        if cut_off:
            if drop_truncated:
                break
            raise bad("the last row has no newline: the file looks truncated (an "
                      "interrupted write?); read_events(..., drop_truncated=True) "
                      "drops it")
        tok = s.split()
        if len(tok) != 8:
            raise bad(f"{len(tok)} fields instead of 8")
        for name in _INT_COLUMNS:
            t = tok[EVENT_COLUMNS.index(name)]
            if not _INT_RE.match(t):
                raise bad(f"{name} = {t!r} is not an integer")
        try:
            vals = [float(t) for t in tok]
        except ValueError:
            raise bad("a field is not a number") from None
        step, id1, id2 = int(tok[0]), int(tok[2]), int(tok[3])
        if not id1 < id2:
            raise bad(f"id1 = {id1} is not smaller than id2 = {id2}")
        if last_step is not None and step < last_step:
            raise bad(f"step {step} after step {last_step}: rows are not sorted by step")
        if not all(math.isfinite(v) for v in vals[1:2] + vals[4:]):
            raise bad("time, position or stretch is not finite")
        last_step = step
        cols["step"].append(step)
        cols["id1"].append(id1)
        cols["id2"].append(id2)
        for name in ("time", "x", "y", "z", "stretch"):
            cols[name].append(vals[EVENT_COLUMNS.index(name)])
    return Events(**cols, source=where)


# ---------------------------------------------------------------------------
# thermo from a LAMMPS log
# ---------------------------------------------------------------------------

_INT_THERMO = ("Step", "Elapsed", "Elaplong")


def _is_number(tok):
    try:
        float(tok)
    except ValueError:
        return False
    return True


def read_positions(data: str | os.PathLike) -> np.ndarray:
    """Atom x, y (N, 2) of a LAMMPS data file (columns ``id mol type x y z``, atom_style
    bond) in atom-ID order -- the file's order for the files viscocrack writes --,
    without MDAnalysis (:func:`~viscocrack.analysis.lammps_data.read_data`)."""
    return read_data(_need_file(data, "LAMMPS data file"), atom_style=DATA_ATOM_STYLE
                     ).positions[:, :2]


def read_thermo_runs(logfile: str | os.PathLike) -> list[dict[str, np.ndarray]]:
    """The thermo blocks of a LAMMPS log file, one dict per run.

    A block is what LAMMPS prints between the line "Per MPI rank memory
    allocation ..." and "Loop time of ..." for ``thermo_style one`` or
    ``custom`` (the default ``thermo_modify line one``): a header line of
    column names, then rows of numbers. Within a block, lines that are not a
    complete row are skipped: ``WARNING:`` lines and other messages, and a
    last line cut off by an interrupted run (a row is complete when it has
    one number per column and ends with a newline). A block with no
    "Loop time" line (a run interrupted mid-block) keeps its complete rows.

    Parameters
    ----------
    logfile : str or os.PathLike
        A LAMMPS log file (``-log`` or ``log`` command, or captured screen
        output).

    Returns
    -------
    list of dict
        One dict per block that has at least a header, in file order:
        column name (as in the header, e.g. ``"Step"``, ``"KinEng"``,
        ``"c_kb[1]"``) -> numpy array. ``Step``, ``Elapsed`` and
        ``Elaplong`` are int64, everything else float64.

    Raises
    ------
    FileNotFoundError
        The log file does not exist.
    ValueError
        The log has no thermo block at all, or uses ``thermo_style multi``
        or ``yaml`` / ``thermo_modify line multi|yaml`` (not supported).
    """
    p = _need_file(logfile, "LAMMPS log file")
    text = p.read_text(encoding="utf-8", errors="replace")
    lines = text.splitlines()
    complete = len(lines) if text.endswith(("\n", "\r")) else len(lines) - 1

    blocks = []
    header = None
    rows = []
    expect_header = False
    for k, line in enumerate(lines):
        s = line.strip()
        if s.startswith("Per MPI rank memory allocation"):
            if header is not None:
                blocks.append((header, rows))
            header, rows, expect_header = None, [], True
            continue
        if expect_header:
            if not s or s.startswith(("WARNING", "For more information")):
                continue
            if s.startswith("---") or s.startswith("keywords:"):
                raise ValueError(
                    f"LAMMPS log file {str(p)!r}, line {k + 1}: thermo output in "
                    "multi or yaml format is not supported; use thermo_style "
                    "custom with thermo_modify line one"
                )
            tok = s.split()
            if any(_is_number(t) for t in tok):
                raise ValueError(
                    f"LAMMPS log file {str(p)!r}, line {k + 1}: expected a thermo "
                    f"header of column names, got {s[:80]!r}"
                )
            header, expect_header = tok, False
            continue
        if header is None:
            continue
        if s.startswith("Loop time of"):
            blocks.append((header, rows))
            header, rows = None, []
            continue
        tok = s.split()
        if k < complete and len(tok) == len(header) and all(_is_number(t) for t in tok):
            rows.append(tok)
    if header is not None:
        blocks.append((header, rows))
    if not blocks:
        raise ValueError(
            f"LAMMPS log file {str(p)!r} has no thermo block (no 'Per MPI rank "
            "memory allocation' line followed by a header): no run started?"
        )

    out = []
    for header, rows in blocks:
        table = np.array(rows, dtype=object).reshape(len(rows), len(header))
        d = {}
        for c, name in enumerate(header):
            col = table[:, c]
            if name in _INT_THERMO:
                d[name] = np.array([int(float(v)) for v in col], dtype=np.int64)
            else:
                d[name] = np.array([float(v) for v in col], dtype=np.float64)
        out.append(d)
    return out


def read_thermo(logfile: str | os.PathLike) -> dict[str, np.ndarray]:
    """Thermo output of a LAMMPS log: all blocks of all runs, concatenated.

    See :func:`read_thermo_runs` for what counts as a block and a row. Rows
    are concatenated in file order. Consecutive ``run`` commands each print
    their first step, so the last step of one run and the first of the next
    appear twice (the step where they meet). Blocks with different columns
    are aligned by column name; a column missing from a block is NaN there
    (and then stored as float64, even for ``Step``).

    Parameters
    ----------
    logfile : str or os.PathLike
        A LAMMPS log file.

    Returns
    -------
    dict of str to numpy.ndarray
        Column name -> values, all of the same length.

    Raises
    ------
    FileNotFoundError, ValueError
        As :func:`read_thermo_runs`.
    """
    runs = read_thermo_runs(logfile)
    names = []
    for r in runs:
        names += [n for n in r if n not in names]
    out = {}
    for n in names:
        parts = []
        for r in runs:
            length = len(next(iter(r.values())))
            parts.append(r[n] if n in r else np.full(length, np.nan))
        if all(n in r for r in runs):
            out[n] = np.concatenate(parts)
        else:
            out[n] = np.concatenate([np.asarray(q, dtype=float) for q in parts])
    return out


# ---------------------------------------------------------------------------
# MDAnalysis Universe
# ---------------------------------------------------------------------------


def _dump_columns(path):
    """Column names of the first ``ITEM: ATOMS`` line of a dump, and its box lo."""
    with open(path, encoding="utf-8", errors="replace") as fh:
        head = [fh.readline() for _ in range(9)]
    if not head[0].startswith("ITEM: TIMESTEP"):
        raise ValueError(
            f"LAMMPS dump file {str(path)!r} does not start with 'ITEM: TIMESTEP': "
            "need a text dump (dump atom or dump custom)"
        )
    if not head[8].startswith("ITEM: ATOMS"):
        raise ValueError(
            f"LAMMPS dump file {str(path)!r}: line 9 is not 'ITEM: ATOMS ...' "
            "(truncated first frame, or a triclinic/unsupported header?)"
        )
    return head[8].split()[2:]


def dump_periodicity(path) -> tuple[bool, bool, bool]:
    """Whether the box of a text dump is periodic along x, y, z (its first frame's
    ``ITEM: BOX BOUNDS`` flags: pp periodic, f/s/m not)."""
    with open(path, encoding="utf-8", errors="replace") as fh:
        for line in fh:
            if line.startswith("ITEM: BOX BOUNDS"):
                flags = [f for f in line.split()[3:] if len(f) == 2 and f.isalpha()]
                if len(flags) == 3:
                    return tuple(f == "pp" for f in flags)
                break
    return (True, True, True)


def _frame_origins(path, n_frames):
    """Box lower corner (xlo, ylo, zlo) of the first ``n_frames`` frames of a dump."""
    origins = []
    with open(path, encoding="utf-8", errors="replace") as fh:
        for line in fh:
            if line.startswith("ITEM: BOX BOUNDS"):
                origins.append(_box_origin([fh.readline() for _ in range(3)]))
                if len(origins) == n_frames:
                    break
    return np.array(origins, dtype=float).reshape(-1, 3)


class _ShiftToLammpsOrigin:
    """Undo MDAnalysis's shift of dump positions to the box corner.

    MDAnalysis's LAMMPSDUMP reader subtracts (xlo, ylo, zlo) of each frame from
    the positions; this transformation adds it back, so positions are in the
    run's (and the data file's, and the event file's) coordinates.
    """

    parallelizable = True

    def __init__(self, origins):
        self.origins = origins

    def __call__(self, ts):
        ts.positions = ts.positions + self.origins[ts.frame].astype(ts.positions.dtype)
        return ts


def universe(data, dump=None, *, dt=1.0, atom_style=DATA_ATOM_STYLE,
             additional_columns=None, **kwargs):
    """An MDAnalysis ``Universe`` of a lattice, optionally with its trajectory.

    The topology (atom IDs, types 1..5 -- bulk, left grip, right grip,
    bottom edge, top edge --, masses and bonds) and, without a dump, the
    coordinates come from the LAMMPS data file with ``atom_style="id resid type x
    y z"`` (the layout of LAMMPS ``atom_style bond``, as written by
    :func:`viscocrack.workflows.lattice.write_data`): the universe MDAnalysis's
    ``format="DATA"`` gives, read by :func:`~viscocrack.analysis.lammps_data.read_data`
    4-5 times faster. ``u.bonds`` are the bonds of the data file, i.e. the
    intact lattice.

    A dump with ``x y z`` columns is read by MDAnalysis's ``LAMMPSDUMP``
    reader (``Universe(topology, dump, format="LAMMPSDUMP")``). A 2D custom dump
    without ``z`` (e.g. ``id type x y vx vy``), which that reader refuses, is
    read here one frame at a time with z = 0 and vz = 0 (the frames are indexed
    by byte offset once; memory does not grow with the dump; a truncated last
    frame is dropped). Either way atoms are ordered by ID;
    positions are in the run's coordinates (MDAnalysis's shift of dump
    positions to the box corner is undone, so they match the data file and
    the broken-bond events); ``ts.data["step"]`` is the time step and
    ``ts.time = step * dt``; no unit conversion is done (LAMMPS ``units lj``).

    Parameters
    ----------
    data : str or os.PathLike
        LAMMPS data file with Atoms and Bonds sections.
    dump : str or os.PathLike, optional
        LAMMPS text dump (``dump atom`` or ``dump custom`` with an ``id``
        column), all frames with every atom.
    dt : float, default 1.0
        The run's time step (time units), so that ``ts.time`` is the
        simulation time.
    atom_style : str, default ``"id resid type x y z"``
        Column layout of the data file's Atoms section, for MDAnalysis.
    additional_columns : True or list of str, optional
        Further per-atom dump columns (e.g. ``["c_s[1]", "c_s[2]"]`` for a
        per-atom stress, or True for all) to put in ``ts.data[name]``, as
        MDAnalysis's ``additional_columns`` (for 2D dumps too).
    **kwargs
        Passed to MDAnalysis's ``LAMMPSDUMP`` reader (dumps with z only).

    Returns
    -------
    MDAnalysis.Universe

    Raises
    ------
    FileNotFoundError
        The data file or the dump does not exist (the message names it).
    ValueError
        A file that cannot be parsed (the message names it and says why).
    """
    import MDAnalysis as mda

    data = _need_file(data, "LAMMPS data file")
    if dump is not None:
        dump = _need_file(dump, "LAMMPS dump file")

    d = read_data(data, atom_style=atom_style)
    try:
        top = topology(d)
    except ValueError:    # already names the file
        raise
    except Exception as exc:
        raise ValueError(
            f"LAMMPS data file {str(data)!r} could not be read as atom_style "
            f"{atom_style!r} with bonds: {exc}"
        ) from exc
    if dump is None:
        # the data file's frame, as MDAnalysis's DATA reader gives it (float32)
        from MDAnalysis.coordinates.memory import MemoryReader

        u = mda.Universe(top)
        vel = None if d.velocities is None else d.velocities.astype(np.float32)[None]
        u.load_new(d.positions.astype(np.float32)[None], format=MemoryReader,
                   dimensions=dimensions(d), velocities=vel)
        return u

    cols = _dump_columns(dump)
    if "id" not in cols:
        raise ValueError(f"LAMMPS dump file {str(dump)!r} has no 'id' column (need one "
                         "to match atoms to the data file)")
    if all(c in cols for c in "xyz"):
        try:
            u = mda.Universe(top, str(dump), format="LAMMPSDUMP", dt=dt,
                             additional_columns=additional_columns, **kwargs)
            n_frames = u.trajectory.n_frames
        except Exception as exc:
            raise ValueError(
                f"LAMMPS dump file {str(dump)!r} could not be read with the data "
                f"file {str(data)!r}: {exc}"
            ) from exc
        if n_frames == 0:
            raise ValueError(f"LAMMPS dump file {str(dump)!r} has no complete frame")
        origins = _frame_origins(dump, n_frames)
        u.trajectory.add_transformations(_ShiftToLammpsOrigin(origins))
        u.periodic = dump_periodicity(dump)
        return u

    if kwargs:
        raise TypeError(f"universe(): {sorted(kwargs)} apply to MDAnalysis's LAMMPSDUMP "
                        f"reader only, but {str(dump)!r} is a 2D dump (no z column)")
    if not all(c in cols for c in "xy"):
        raise ValueError(
            f"LAMMPS dump file {str(dump)!r} has columns {cols}: need unscaled "
            "x y (and optionally z) positions"
        )
    u = mda.Universe(top)
    u.load_new(str(dump), format=_dump2d_reader(), step_dt=float(dt),
               additional_columns=additional_columns)
    u.periodic = dump_periodicity(dump)
    return u


def bond_indices(u) -> np.ndarray:
    """The atom indices of a universe's bonds, as ``u.bonds.indices`` gives them.

    Without the bond group that ``u.bonds`` builds (MDAnalysis makes a per-atom bond
    dictionary and sorts the bonds as Python tuples: 5 s for 480 000 bonds).

    Parameters
    ----------
    u : MDAnalysis.Universe

    Returns
    -------
    (B, 2) ndarray of int64
        One row per bond, lower index first, rows sorted and unique; (0, 2) when the
        universe has no bonds.

    Examples
    --------
    >>> import MDAnalysis as mda
    >>> u = mda.Universe.empty(4, trajectory=False)
    >>> u.add_TopologyAttr("bonds", [(2, 1), (0, 1), (2, 3)])
    >>> bond_indices(u).tolist()
    [[0, 1], [1, 2], [2, 3]]
    """
    try:
        values = u._topology.bonds.values    # the bonds as (i, j) tuples, i < j
    except AttributeError:                  # no bonds (or another layout of MDAnalysis)
        if not hasattr(u, "bonds"):
            return np.zeros((0, 2), dtype=np.int64)
        return np.asarray(u.bonds.indices, dtype=np.int64).reshape(-1, 2)
    if len(values) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    pairs = np.sort(np.asarray(values, dtype=np.int64).reshape(-1, 2), axis=1)
    return np.unique(pairs, axis=0)
