"""The sweep table: one row per member in ``table.h5`` and ``table.csv``."""

from __future__ import annotations

import csv
import io
import json
import math
import os
import pathlib
import time
import typing

from viscocrack.analysis.files import atomic_write
from viscocrack.analysis.hdf5 import open_h5

from .common import (DERIVED_COLUMNS, FAILED, FINISHED, MEMBER_COLUMNS, PENDING, SCHEMA,
                     SUMMARY_COLUMNS)
from .spec import Sweep, param_fields, param_hints


# ---- the table --------------------------------------------------------------------------
def _column_types(sweep: Sweep, records: dict) -> dict:
    cols = dict(MEMBER_COLUMNS)
    hints = param_hints()
    for name in param_fields():
        h = hints[name]
        args = typing.get_args(h)
        if args and type(None) in args:
            h = next(a for a in args if a is not type(None))
        cols[name] = h if h in (int, float, str, bool) else str
    for name in DERIVED_COLUMNS:
        cols[name] = float
    cols.update(SUMMARY_COLUMNS)
    extras: dict[str, list] = {}
    for rec in records.values():
        for k, v in (rec.get("summary") or {}).items():
            if k not in cols and (v is None or isinstance(v, (bool, int, float, str))):
                extras.setdefault(k, []).append(v)
    for k in sorted(extras):
        vals = [v for v in extras[k] if v is not None]
        if vals and all(isinstance(v, bool) for v in vals):
            cols[k] = bool
        elif vals and all(isinstance(v, int) and not isinstance(v, bool) for v in vals):
            cols[k] = int
        elif all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
            cols[k] = float
        else:
            cols[k] = str
    return cols


def _rows(sweep: Sweep, records: dict) -> list[dict]:
    rows = []
    for m in sweep.members:
        rec = records.get(m.id, {"status": PENDING, "summary": None, "error": None})
        row = {"index": m.index, "id": m.id, "status": rec["status"],
               "error": rec.get("error") or "", "dir": f"members/{m.id}"}
        row.update(m.values)
        if m.params is not None:
            d = m.params.as_dict()
            row.update({k: d[k] for k in DERIVED_COLUMNS})
        summary = rec.get("summary") or {}
        for k, v in summary.items():
            if k not in row:
                row[k] = v
        rows.append(row)
    return rows


def _missing(kind):
    return {float: math.nan, int: -1, bool: -1, str: ""}[kind]


def write_table(sweep: Sweep, records: dict) -> pathlib.Path:
    """Rewrite ``OUTPUT/table.h5`` and ``OUTPUT/table.csv`` (atomically) from the
    records (id -> {"status", "summary", "error"}); members without a record are
    pending."""
    import h5py
    import numpy as np

    cols = _column_types(sweep, records)
    rows = _rows(sweep, records)
    counts = {s: sum(r["status"] == s for r in rows) for s in (FINISHED, FAILED, PENDING)}

    def arrays():
        for name, kind in cols.items():
            vals = [r.get(name) for r in rows]
            miss = _missing(kind)
            if kind is str:
                data = np.array(["" if v is None else str(v) for v in vals], dtype=object)
                yield name, data, h5py.string_dtype(), None
            elif kind is bool:
                data = np.array([miss if v is None else int(bool(v)) for v in vals], dtype=np.int8)
                yield name, data, None, miss
            elif kind is int:
                data = np.array([miss if v is None else int(v) for v in vals], dtype=np.int64)
                yield name, data, None, miss
            else:
                data = np.array([miss if v is None else float(v) for v in vals], dtype=np.float64)
                yield name, data, None, miss

    def write_h5(p):
        with h5py.File(p, "w") as h5:
            h5.attrs["schema"] = SCHEMA
            h5.attrs["name"] = sweep.name
            h5.attrs["description"] = sweep.description
            h5.attrs["source_path"] = str(sweep.path)
            h5.attrs["source"] = sweep.text
            h5.attrs["varied"] = json.dumps(list(sweep.varied))
            h5.attrs["updated"] = time.strftime("%Y-%m-%dT%H:%M:%S%z")
            h5.attrs["n_members"] = len(rows)
            for s, n in counts.items():
                h5.attrs[f"n_{s}"] = n
            g = h5.create_group("members")
            g.attrs["columns"] = json.dumps(list(cols))
            for name, data, dtype, miss in arrays():
                ds = g.create_dataset(name, data=data, dtype=dtype)
                if name in param_fields():
                    ds.attrs["role"] = "param"
                elif name in DERIVED_COLUMNS:
                    ds.attrs["role"] = "derived"
                elif name in MEMBER_COLUMNS:
                    ds.attrs["role"] = "member"
                else:
                    ds.attrs["role"] = "summary"
                if cols[name] is bool:
                    ds.attrs["kind"] = "bool"
                if miss is not None:
                    ds.attrs["missing"] = miss

    def write_csv(p):
        buf = io.StringIO()
        w = csv.writer(buf)
        w.writerow(list(cols))
        for r in rows:
            out = []
            for name in cols:
                v = r.get(name)
                if v is None or (isinstance(v, float) and not math.isfinite(v)):
                    out.append("")
                elif isinstance(v, float):
                    out.append(repr(v))
                elif isinstance(v, str):
                    out.append(v.replace("\n", " | "))
                else:
                    out.append(str(v))
            w.writerow(out)
        pathlib.Path(p).write_text(buf.getvalue())

    atomic_write(sweep.output / "table.h5", write_h5, sync=True)
    atomic_write(sweep.output / "table.csv", write_csv, sync=True)
    return sweep.output / "table.h5"


def read_table(path: str | os.PathLike) -> dict:
    """The columns of a sweep's ``table.h5`` (file or output folder) as numpy arrays,
    in order; strings decoded, bool columns as int8 (1, 0, -1 missing)."""
    import h5py

    path = pathlib.Path(path)
    if path.is_dir():
        path = path / "table.h5"
    with open_h5(path, "sweep table") as h5:
        g = h5["members"]
        out = {}
        for name in json.loads(g.attrs["columns"]):
            ds = g[name]
            out[name] = ds.asstr()[:] if h5py.check_string_dtype(ds.dtype) else ds[:]
        return out


