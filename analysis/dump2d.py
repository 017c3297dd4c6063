"""Reading 2D LAMMPS text dumps (x y, no z) for MDAnalysis one frame at a time.

MDAnalysis's LAMMPSDUMP reader needs a z column; the crack deck's dumps have none.
:func:`~viscocrack.analysis.readers.universe` reads them with the reader made here:
the frames are indexed once by their byte offsets (:func:`_index_dump`, line by
line) and each is parsed when visited, so neither the file nor its frames are held
in memory (the in-memory route it replaces took about 0.6 KB per atom and frame).
"""

from __future__ import annotations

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
    file's size): ``(line_no, offset, head, complete)`` for each, with ``head`` its 9
    header lines and ``complete`` True when all its rows are there and the last one
    ends, False when the file ends inside it, None when its header is malformed (no
    ``ITEM: TIMESTEP`` or no atom count).  The scan stops after a frame that is not
    complete."""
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
                yield line_no, offset, head, False    # cut inside the header
                return
            try:
                n = int(head[3]) if line.startswith(b"ITEM: TIMESTEP") else None
            except ValueError:
                n = None
            if n is None:
                yield line_no, offset, head, None
                return
            last = head[-1]
            for _ in range(n):
                last = fh.readline()
                if not last:
                    break
            complete = last.endswith(b"\n")
            yield line_no, offset, head, complete
            if not complete:
                return
            line_no += 8 + n


def _index_dump(path, n_atoms_data):
    """Byte offsets, steps and columns of the complete frames of a text dump
    (:func:`scan_frames`).  A truncated last frame is left out; a malformed one, or one
    with another atom count than the data file's, is an error that names the line."""
    offsets, steps, cols = [], [], None
    for line_no, offset, head, complete in scan_frames(path):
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
        steps.append(step)
        cols = names
    if not offsets:
        raise ValueError(f"LAMMPS dump file {str(path)!r} has no complete frame")
    return np.array(offsets, dtype=np.int64), np.array(steps, dtype=np.int64), cols


def _read_dump_frame(path, offset, n_atoms, frame):
    """One frame of a text dump at a byte offset: (column names, rows sorted by atom ID,
    box lower corner, box upper corner)."""
    with open(path, "rb") as fh:
        fh.seek(int(offset))
        head = [fh.readline() for _ in range(9)]
        body = b"".join(fh.readline() for _ in range(n_atoms))
    box = [ln.decode("utf-8", "replace") for ln in head[5:8]]
    lo = np.array(_box_origin(box))
    hi = np.array([float(ln.split()[1]) for ln in box])
    cols = head[8].decode("utf-8", "replace").split()[2:]
    # parsed in C, without a Python object per number as body.split() makes (a third
    # of the memory); numpy 2 raises on a malformed number, older numpy stops there and
    # the count below catches it
    try:
        values = np.fromstring(body, dtype=float, sep=" ")
    except ValueError as exc:
        raise ValueError(f"LAMMPS dump file {str(path)!r}, frame {frame}: malformed "
                         f"frame ({exc})") from None
    if values.size != n_atoms * len(cols):
        raise ValueError(f"LAMMPS dump file {str(path)!r}, frame {frame}: rows do not "
                         f"all have {len(cols)} columns")
    table = values.reshape(n_atoms, len(cols))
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

            def close(self):
                pass  # every frame opens and closes the file itself

        _DUMP2D_READER = Dump2DReader
    return _DUMP2D_READER
