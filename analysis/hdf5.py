"""HDF5 groups of a results file: ``{dataset: array, ..., "attrs": {...}}`` dicts
written into and read from an open ``h5py.File`` (the layout of each group is in
``docs/results_schema.md``)."""

from __future__ import annotations

import numpy as np

__all__ = ["write_h5_groups", "read_h5_group", "open_h5"]


def open_h5(path, what: str = "results file"):
    """``h5py.File(path, "r")``, or a ValueError that names the file and what to do
    (h5py says only "unable to open file" for a file cut short or not HDF5)."""
    import h5py

    try:
        return h5py.File(path, "r")
    except FileNotFoundError:
        raise ValueError(f"{path} is missing") from None
    except OSError as exc:
        raise ValueError(f"{path} is not a readable {what} ({exc}); it was cut short or is not "
                         "HDF5: rewrite it (viscocrack analyze RUN_DIR for a run's results.h5)"
                         ) from None


def write_h5_groups(h5, groups: dict) -> None:
    """Write ``{group name: {dataset: array, ..., "attrs": {...}}}`` into an open
    ``h5py.File`` (groups must not exist yet)."""
    for name, content in groups.items():
        g = h5.create_group(name)
        for key, val in content.items():
            if key == "attrs":
                for ak, av in val.items():
                    g.attrs[ak] = "None" if av is None else av
            else:
                g.create_dataset(key, data=np.asarray(val))


def read_h5_group(h5, name: str) -> dict | None:
    """The inverse of :func:`write_h5_groups` for one group of an open ``h5py.File``:
    ``{dataset: numpy array, ..., "attrs": {...}}``, or None if there is no such group."""
    if name not in h5:
        return None
    g = h5[name]
    out = {key: g[key][()] for key in g}
    out["attrs"] = {k: (None if isinstance(v, str) and v == "None" else v)
                    for k, v in g.attrs.items()}
    return out
