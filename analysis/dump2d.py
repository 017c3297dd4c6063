"""Reading 2D LAMMPS text dumps (x y, no z) for MDAnalysis one frame at a time.

MDAnalysis's LAMMPSDUMP reader needs a z column; the crack deck's dumps have none.
:func:`~viscocrack.analysis.readers.universe` reads them with the reader made here:
the frames are indexed once by their byte offsets (:func:`_index_dump`, line by
line) and each is parsed when visited, so neither the file nor its frames are held
in memory (the in-memory route it replaces took about 0.6 KB per atom and frame).
A frame is read in one piece and its numbers parsed by the C++ parser built with the
plugin (native/dumpparse.cpp: about 50 ns per number), else by numpy's loadtxt (300 ns).
"""

from __future__ import annotations

import io
import os

import numpy as np


def _box_origin(bound_lines):
    """Box lower corner from the three lines after ``ITEM: BOX BOUNDS``, as
    MDAnalysis's LAMMPSDUMP reader computes it (triclinic bounds included)."""
    rows = [[float(v) for v in ln.split()] for ln in bound_lines]
    if all(len(r) >= 3 for r in rows):          # xlo_bound xhi_bound xy, ...
        xy, xz, yz = rows[0][2], rows[1][2], rows[2][2]
        return [rows[0][0] - min(0.0, xy, xz, xy + xz), rows[1][0] - min(0.0, yz),
                rows[2][0]]
    return [r[0] for r in rows]


def scan_frames(path):
    """The frames a text dump starts, read line by line (memory independent of the
    file's size): ``(line_no, offset, head, end, complete)`` for each, with ``head`` its
    9 header lines, ``end`` the byte offset after its last row read, and ``complete``
    True when all its rows are there and the last one ends, False when the file ends
    inside it, None when its header is malformed (no ``ITEM: TIMESTEP`` or no atom
    count).  The scan stops after a frame that is not complete."""
    with open(path, "rb") as fh:
        line_no = 0
        while True:
            offset = fh.tell()
            line = fh.readline()
            if not line:
                return
            line_no += 1
            if not line.strip():
                continue
            head = [line] + [fh.readline() for _ in range(8)]
            if not head[-1].endswith(b"\n"):
                yield line_no, offset, head, fh.tell(), False    # cut inside the header
                return
            try:
                n = int(head[3]) if line.startswith(b"ITEM: TIMESTEP") else None
            except ValueError:
                n = None
            if n is None:
                yield line_no, offset, head, fh.tell(), None
                return
            last = head[-1]
            for _ in range(n):
                last = fh.readline()
                if not last:
                    break
            complete = last.endswith(b"\n")
            yield line_no, offset, head, fh.tell(), complete
            if not complete:
                return
            line_no += 8 + n


_LAYOUTS: dict = {}


def frame_layout(path):
    """:func:`scan_frames` of a dump as a tuple, kept while the file keeps its size and
    modification time (a report and its analysis read the layout three times; a scan
    of a 645 MB dump takes 2 s).  The last four files scanned are kept."""
    st = os.stat(path)
    key = (os.path.realpath(path), st.st_ino, st.st_size, st.st_mtime_ns)
    if key not in _LAYOUTS:
        while len(_LAYOUTS) >= 4:
            _LAYOUTS.pop(next(iter(_LAYOUTS)))
        _LAYOUTS[key] = tuple(scan_frames(path))
    return _LAYOUTS[key]


def _index_dump(path, n_atoms_data):
    """Byte offsets (start, end), steps and columns of the complete frames of a text
    dump (:func:`scan_frames`).  A truncated last frame is left out; a malformed one, or
    one with another atom count than the data file's, is an error that names the line."""
    offsets, ends, steps, cols = [], [], [], None
    for line_no, offset, head, end, complete in frame_layout(path):
        if complete is False:
            break  # truncated last frame: keep the complete ones
        try:
            if not head[0].startswith(b"ITEM: TIMESTEP"):
                raise ValueError("expected 'ITEM: TIMESTEP'")
            step = int(head[1])
            n = int(head[3])
            names = head[8].decode("utf-8", "replace").split()[2:]
        except (ValueError, IndexError) as exc:
            raise ValueError(
                f"LAMMPS dump file {str(path)!r}, line {line_no}: malformed frame ({exc})"
            ) from None
        if n != n_atoms_data:
            raise ValueError(
                f"LAMMPS dump file {str(path)!r}, frame at line {line_no}: {n} atoms, "
                f"but the data file has {n_atoms_data}"
            )
        offsets.append(offset)
        ends.append(end)
        steps.append(step)
        cols = names
    if not offsets:
        raise ValueError(f"LAMMPS dump file {str(path)!r} has no complete frame")
    frames = np.array([offsets, ends], dtype=np.int64).T
    return frames, np.array(steps, dtype=np.int64), cols


_NATIVE = None


def _native_parser():
    """The C++ number parser built with the plugin (analysis/native/dumpparse.cpp), or
    None when it is not there (a source tree that was not built)."""
    global _NATIVE
    if _NATIVE is None:
        import ctypes

        try:
            import viscocrack

            lib = ctypes.CDLL(os.path.join(os.path.dirname(viscocrack.__file__), "native",
                                           "dumpparse.so"))
            fn = lib.vc_parse_doubles
        except (OSError, AttributeError, ImportError):
            fn = False
        else:
            fn.restype = ctypes.c_long
            fn.argtypes = [ctypes.c_void_p, ctypes.c_long, ctypes.c_void_p, ctypes.c_long,
                           ctypes.POINTER(ctypes.c_long)]
        _NATIVE = fn
    return _NATIVE or None


def _parse_rows(body, n_atoms, n_cols, where, native=True):
    """The (n_atoms, n_cols) numbers of a frame's rows (bytes, or a memoryview of them:
    parsed in place), by the C++ parser when it is there and ``native``, else by numpy's
    loadtxt: the same correctly rounded doubles.  A token that is no number, or rows of
    another length, is an error that names ``where``."""
    fn = _native_parser() if native else None
    if fn is not None:
        import ctypes

        buf = np.frombuffer(body, dtype=np.uint8).ctypes.data if isinstance(body, memoryview) else body
        out = np.empty(n_atoms * n_cols)
        stop = ctypes.c_long(0)
        n = fn(buf, len(body), out.ctypes.data, out.size, ctypes.byref(stop))
        if n == -1:
            token = bytes(body[stop.value:stop.value + 40]).split()[0].decode("utf-8", "replace")
            row = bytes(body[:stop.value]).count(b"\n")
            raise ValueError(f"{where}: malformed frame (could not convert string "
                             f"{token!r} to float64 at row {row})")
        if n != out.size:
            raise ValueError(f"{where}: rows do not all have {n_cols} columns")
        return out.reshape(n_atoms, n_cols)
    try:
        table = np.loadtxt(io.BytesIO(body), dtype=float, ndmin=2, comments=None)
    except ValueError as exc:
        if "number of columns" in str(exc):
            raise ValueError(f"{where}: rows do not all have {n_cols} columns") from None
        raise ValueError(f"{where}: malformed frame ({exc})") from None
    if table.shape != (n_atoms, n_cols):
        raise ValueError(f"{where}: rows do not all have {n_cols} columns")
    return table


def _read_dump_frame(path, span, n_atoms, frame, usecols=None, native=True):
    """One frame of a text dump at byte offsets ``span = (start, end)``: (column names,
    rows sorted by atom ID, box lower corner, box upper corner).  ``usecols``: only
    these columns (names; ``id`` is added)."""
    start, end = (int(v) for v in span)
    with open(path, "rb") as fh:
        fh.seek(start)
        head = [fh.readline() for _ in range(9)]
        body = fh.read(end - fh.tell())    # one read: a loop over lines cost more than parsing
    box = [ln.decode("utf-8", "replace") for ln in head[5:8]]
    lo = np.array(_box_origin(box))
    hi = np.array([float(ln.split()[1]) for ln in box])
    cols = head[8].decode("utf-8", "replace").split()[2:]
    table = _parse_rows(body, n_atoms, len(cols), f"LAMMPS dump file {str(path)!r}, "
                        f"frame {frame}", native=native)
    if usecols is not None:
        names = ["id"] + [c for c in usecols if c != "id"]
        table = table[:, [cols.index(c) for c in names]]
        cols = names
    table = table[np.argsort(table[:, cols.index("id")], kind="stable")]
    return cols, table, lo, hi


_DUMP2D_READER = None


def _dump2d_reader():
    """An MDAnalysis reader of 2D LAMMPS text dumps (x y, no z), one frame at a time.

    Made on first use (MDAnalysis is imported lazily). It defines no ``format``, so it
    is not registered with MDAnalysis and replaces nothing. Frames are indexed once by
    their byte offsets and parsed when visited, so memory does not grow with the dump.
    """
    global _DUMP2D_READER
    if _DUMP2D_READER is None:
        from MDAnalysis.coordinates.base import ReaderBase

        class Dump2DReader(ReaderBase):
            """Frames of a 2D LAMMPS dump: z = 0 and vz = 0, atoms by ID,
            ``ts.data['step']`` the dump's step, ``ts.time = step * step_dt`` and the
            extra per-atom columns in ``ts.data``."""

            units = {"time": None, "length": None, "velocity": None}
            _KNOWN = {"id", "type", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz"}

            def __init__(self, filename, n_atoms=None, step_dt=1.0, additional_columns=None,
                         format=None, **kwargs):
                super().__init__(filename, **kwargs)
                self._offsets, self._steps, cols = _index_dump(self.filename, n_atoms)
                self.n_atoms = int(n_atoms)
                self._step_dt = float(step_dt)
                self._has_v = any(c in cols for c in ("vx", "vy", "vz"))
                if additional_columns is True:
                    self._extra = [c for c in cols if c not in self._KNOWN]
                else:
                    self._extra = [c for c in (additional_columns or ()) if c in cols]
                self.ts = self._Timestep(self.n_atoms, velocities=self._has_v,
                                         **self._ts_kwargs)
                self._read_frame(0)

            @property
            def n_frames(self):
                return len(self._offsets)

            def _reopen(self):
                self.ts.frame = -1

            def _read_next_timestep(self, ts=None):
                if self.ts.frame + 1 >= self.n_frames:
                    raise EOFError
                return self._read_frame(self.ts.frame + 1)

            def _read_frame(self, frame):
                cols, t, lo, hi = _read_dump_frame(self.filename, self._offsets[frame],
                                                   self.n_atoms, frame)
                c = {name: i for i, name in enumerate(cols)}
                ts = self.ts
                ts.frame = frame
                pos = np.zeros((self.n_atoms, 3), dtype=np.float32)
                vel = np.zeros((self.n_atoms, 3), dtype=np.float32)
                for d, name in enumerate("xyz"):
                    if name in c:
                        pos[:, d] = t[:, c[name]]
                    if "v" + name in c:
                        vel[:, d] = t[:, c["v" + name]]
                ts.positions = pos
                if self._has_v:
                    ts.velocities = vel
                ts.dimensions = [*(hi - lo), 90.0, 90.0, 90.0]
                ts.data["step"] = int(self._steps[frame])
                ts.time = float(self._steps[frame]) * self._step_dt
                for key in self._extra:
                    ts.data[key] = t[:, c[key]].copy()
                return ts

            def xy_bounds(self, frames=slice(None)):
                """Lowest and highest (x, y) over the given frames, as their positions
                hold them (float32), without setting up a time step per frame."""
                lo = hi = None
                for frame in range(self.n_frames)[frames]:
                    _, t, _, _ = _read_dump_frame(self.filename, self._offsets[frame],
                                                  self.n_atoms, frame, usecols=("x", "y"))
                    xy = t[:, 1:3].astype(np.float32)
                    a, b = xy.min(axis=0), xy.max(axis=0)
                    lo = a if lo is None else np.minimum(lo, a)
                    hi = b if hi is None else np.maximum(hi, b)
                return lo, hi

            def close(self):
                pass  # every frame opens and closes the file itself

        _DUMP2D_READER = Dump2DReader
    return _DUMP2D_READER
