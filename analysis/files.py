"""Writing result files so that an interrupted write never leaves half a file."""

from __future__ import annotations

import os
import pathlib
import tempfile

__all__ = ["atomic_write", "atomic_savefig"]


def atomic_write(path, writer) -> pathlib.Path:
    """Call ``writer(tmp)`` on a temporary file beside ``path``, then rename it to
    ``path`` (mode 0644); on failure the old ``path`` is left as it was."""
    path = pathlib.Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name + ".", suffix=".tmp")
    os.close(fd)
    try:
        writer(tmp)
        os.chmod(tmp, 0o644)  # mkstemp makes 0600
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def atomic_savefig(fig, path, dpi: int = 120) -> pathlib.Path:
    """``fig.savefig`` as PNG through :func:`atomic_write`."""
    return atomic_write(path, lambda p: fig.savefig(p, dpi=dpi, format="png"))
