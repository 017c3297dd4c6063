"""Writing result files so that an interrupted write never leaves half a file: the one
atomic writer of the package (run folders, sweep tables, figures, JSON records).

Examples
--------
>>> import pathlib, tempfile
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> write_json(d / "x.json", {"a": 1}).read_text()
'{\\n  "a": 1\\n}\\n'
"""

from __future__ import annotations

import json
import os
import pathlib
import tempfile

__all__ = ["atomic_write", "atomic_savefig", "write_json", "fsync_dir"]


def _file_mode() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


_FILE_MODE = _file_mode()


def atomic_write(path, writer, *, sync: bool = False) -> pathlib.Path:
    """Call ``writer(tmp)`` on a hidden temporary file beside ``path``, then rename it
    over ``path``: readers see the old file or the new one, never a part.  On failure
    the temporary file is removed and ``path`` is left as it was.  ``sync`` also
    flushes the data to disk before the rename (sweep records)."""
    path = pathlib.Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name + ".", suffix=".tmp")
    os.close(fd)
    try:
        writer(tmp)
        os.chmod(tmp, _FILE_MODE)  # mkstemp makes 0600; files get the usual mode
        if sync:
            with open(tmp, "rb+") as f:
                os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def write_json(path, obj, *, sync: bool = False) -> pathlib.Path:
    """``obj`` as indented JSON through :func:`atomic_write`."""
    text = json.dumps(obj, indent=2, default=str) + "\n"
    return atomic_write(path, lambda p: pathlib.Path(p).write_text(text), sync=sync)


def atomic_savefig(fig, path, dpi: int = 120) -> pathlib.Path:
    """``fig.savefig`` as PNG through :func:`atomic_write`."""
    return atomic_write(path, lambda p: fig.savefig(p, dpi=dpi, format="png"))


def fsync_dir(d) -> None:
    """Flush a folder's entries (a rename into it) to disk, where the OS allows."""
    try:
        fd = os.open(d, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
