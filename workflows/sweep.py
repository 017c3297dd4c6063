"""Sweeps: many crack runs from one file, serially or as an MPI ensemble, resumable.

A sweep file (TOML, or YAML with PyYAML installed) names the members: a ``[base]``
of :class:`~viscocrack.workflows.scene.CrackParams` fields shared by all, a
``[grid]`` of field -> list (the cartesian product; several ``[[grid]]`` tables: the
union of their products), and ``[[member]]`` tables of explicit extra members (see
``docs/sweeps.md``)::

    [sweep]
    name = "tiny"
    output = "runs/sweeps/tiny"      # relative to the current folder

    [base]
    L = 30
    tmax = 300.0
    dump_every = 0

    [grid]
    W = [12, 14, 16]
    strain = [0.07]

Each member gets a stable id, a hash of its resolved parameters (reordering the file
or writing a default explicitly reruns nothing), and the folder
``OUTPUT/members/<id>/``.  A member runs in ``OUTPUT/.work/<id>/``; when it is done
(``summary.json``, ``results.h5``, pictures written) or has failed (``failed.json``
with the message and traceback) the folder is synced and *renamed* to
``members/<id>/`` in one step, so a member folder is always complete and a killed
sweep leaves only ``.work/`` behind, which the next run clears and redoes.
``OUTPUT/table.h5`` (and ``table.csv``) gather one row per member; the manager
rewrites them atomically after every finished or failed member.

Serial mode (``viscocrack sweep FILE``) runs each member with
:func:`~viscocrack.workflows.run.run_crack` (LAMMPS as a child process, on
``--ranks-per-run`` ranks).  Ensemble mode (``mpiexec -n N viscocrack sweep FILE
--ranks-per-run k``) splits the N ranks into N/k groups; each group runs members
with LAMMPS in-process on its own sub-communicator, and a manager thread on rank 0
hands members out to group leaders as they ask for work.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import dataclasses
import hashlib
import io
import itertools
import json
import math
import os
import pathlib
import shutil
import signal
import sys
import tempfile
import threading
import time
import traceback
import types
import typing

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from .scene import CrackParams

__all__ = [
    "SweepError",
    "SweepInterrupted",
    "Member",
    "Sweep",
    "load_sweep",
    "member_id",
    "member_states",
    "run_sweep",
    "read_table",
    "add_sweep_parser",
    "sweep_main",
    "main",
]

SCHEMA = "viscocrack-sweep-1"

# The CrackParams fields of sweep schema 1.  A member id hashes every one of these
# (defaults included, so a changed default gives new ids and nothing stale is
# reused) plus any later field only when it differs from its default (so adding a
# field to CrackParams, e.g. noise = 0, keeps the ids of existing sweeps).
HASH_FIELDS_V1 = (
    "W", "L", "strain", "eta0", "u_th", "K", "dt", "integrator", "seed_speed",
    "seed_release", "seed_length", "tip_margin", "tmax", "grip_columns", "break_mode",
    "thermo_every", "dump_every", "events_every", "restart_every", "dt_force",
)

SWEEP_KEYS = ("name", "output", "description", "repeat")
SEED_FIELDS = ("noise_seed", "seed")  # the field `repeat` steps, the first CrackParams has
TOP_KEYS = ("sweep", "base", "grid", "member")

# summary.json scalars written by report.write_report, with their table types
SUMMARY_COLUMNS = {
    "terminal_velocity": float, "terminal_velocity_cR": float, "terminal_velocity_cT": float,
    "terminal_velocity_err_cR": float, "branched": bool, "n_tips": int,
    "n_side_branches": int, "broken_bonds": int, "crack_length": float,
    "reached_far_edge": bool, "energy_balance_residual": float, "c_R": float, "c_T": float,
    "wall_time_s": float, "matom_steps_per_s": float, "lammps_matom_steps_per_s": float,
    "steps": int, "np": int,
}
DERIVED_COLUMNS = ("delta", "dt_crit", "griffith_strain")
MEMBER_COLUMNS = {"index": int, "id": str, "status": str, "error": str, "dir": str}

FINISHED, FAILED, PENDING = "finished", "failed", "pending"


class SweepError(ValueError):
    """The sweep file or the sweep's setup is wrong; raised before anything runs."""


class SweepInterrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM stopped a serial sweep; the running member is left unfinished."""

    def __init__(self, signum: int):
        super().__init__(f"interrupted by {signal.Signals(signum).name}")
        self.signum = signum


# ---- the sweep file ---------------------------------------------------------------------
def _fields() -> dict[str, dataclasses.Field]:
    return {f.name: f for f in dataclasses.fields(CrackParams)}


def _defaults() -> dict:
    return {name: f.default for name, f in _fields().items()}


def _hints() -> dict:
    return typing.get_type_hints(CrackParams)


def _allowed() -> str:
    return ", ".join(_fields())


def _coerce(name: str, value, where: str):
    """Check a value's type against its CrackParams field (ints allowed for floats;
    the string "none" for an optional field); ranges are CrackParams's business."""
    if name not in _fields():
        raise SweepError(f"{where}: unknown field {name!r}; CrackParams fields are: {_allowed()}")
    hint = _hints()[name]
    args = typing.get_args(hint)
    optional = (typing.get_origin(hint) in (typing.Union, types.UnionType)
                and type(None) in args)
    if optional:
        if value is None or (isinstance(value, str) and value.lower() == "none"):
            return None
        hint = next(a for a in args if a is not type(None))
    if hint is bool:
        ok = isinstance(value, bool)
    elif hint is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif hint is float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        if ok:
            value = float(value)
            if not math.isfinite(value):
                raise SweepError(f"{where}: {name} = {value!r} must be a finite number")
    elif hint is str:
        ok = isinstance(value, str)
    else:  # a field type this module does not know: pass it through
        ok = True
    if not ok:
        kind = {bool: "true or false", int: "an integer", float: "a number",
                str: "a string"}[hint] + (" or \"none\"" if optional else "")
        raise SweepError(f"{where}: {name} = {value!r} is not {kind}")
    return value


def member_id(values: dict) -> str:
    """Stable id of a member from its resolved parameters (all CrackParams fields).

    The sha256 of the canonical JSON (sorted keys) of the fields of
    :data:`HASH_FIELDS_V1` and of any other field that differs from its default;
    12 hex digits.
    """
    defaults = _defaults()
    key = {k: v for k, v in values.items()
           if k in HASH_FIELDS_V1 or k not in defaults or v != defaults[k]}
    blob = json.dumps({"scene": "crack", "params": key}, sort_keys=True,
                      separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(blob.encode()).hexdigest()[:12]


def deck_fingerprint() -> str:
    """sha256 (12 hex digits) of the installed crack deck, ``inputs/in.crack.lmp``.

    Recorded in every member's ``member.json``: a member id hashes the scene parameters
    only, so a finished member whose deck differs from the current one is *stale* --
    kept, reported on resume, rerun with ``rerun_stale``."""
    from .demo import deck_path

    return hashlib.sha256(deck_path("in.crack.lmp").read_bytes()).hexdigest()[:12]


@dataclasses.dataclass
class Member:
    """One run of a sweep.

    index : position in the expanded sweep (grid first, then ``[[member]]``);
    overrides : the fields the file sets for it (base + grid point or member table);
    values : every CrackParams field, resolved; params : the validated CrackParams,
    or None with ``error`` holding CrackParams's message (the member fails alone).
    """

    index: int
    id: str
    overrides: dict
    values: dict
    label: str
    params: CrackParams | None
    error: str | None = None


@dataclasses.dataclass
class Sweep:
    name: str
    path: pathlib.Path
    output: pathlib.Path
    text: str
    description: str
    varied: tuple[str, ...]
    members: list[Member]


def _read_file(path: pathlib.Path) -> tuple[dict, str]:
    try:
        text = path.read_text()
    except OSError as exc:
        raise SweepError(f"cannot read the sweep file {path}: {exc}") from None
    if path.suffix.lower() in (".yaml", ".yml"):
        try:
            import yaml
        except ModuleNotFoundError:
            raise SweepError(f"{path}: YAML sweep files need PyYAML (pip install pyyaml); "
                             "or write the sweep in TOML") from None
        try:
            data = yaml.safe_load(text) or {}
        except yaml.YAMLError as exc:
            raise SweepError(f"{path}: not valid YAML: {exc}") from None
    else:
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise SweepError(f"{path}: not valid TOML: {exc}") from None
    if not isinstance(data, dict):
        raise SweepError(f"{path}: the top level must be a table")
    return data, text


def load_sweep(path: str | os.PathLike, output: str | os.PathLike | None = None) -> Sweep:
    """Read and expand a sweep file.

    Unknown fields, wrong types and malformed tables raise :class:`SweepError`; a
    member whose values CrackParams refuses (e.g. strain = 0.5) is kept with its
    ``error`` and fails alone when the sweep runs.

    Parameters
    ----------
    path : path
        The sweep file (``.toml``; ``.yaml``/``.yml`` with PyYAML).
    output : path, optional
        Output folder; default ``[sweep] output``, else ``runs/sweeps/<name>``
        (relative paths are relative to the current folder).
    """
    path = pathlib.Path(path)
    data, text = _read_file(path)
    for key in data:
        if key not in TOP_KEYS:
            raise SweepError(f"{path}: unknown table [{key}]; allowed: "
                             + ", ".join(f"[{k}]" for k in TOP_KEYS[:3]) + ", [[member]]")
    head = data.get("sweep", {})
    if not isinstance(head, dict):
        raise SweepError(f"{path}: [sweep] must be a table")
    for key in head:
        if key not in SWEEP_KEYS:
            raise SweepError(f"{path}: unknown key {key!r} in [sweep]; allowed: "
                             + ", ".join(SWEEP_KEYS))
    name = head.get("name", path.stem)
    if not isinstance(name, str) or not name or "/" in name:
        raise SweepError(f"{path}: [sweep] name = {name!r} must be a non-empty string without '/'")
    description = str(head.get("description", ""))
    out = output if output is not None else head.get("output", f"runs/sweeps/{name}")
    if not isinstance(out, (str, os.PathLike)):
        raise SweepError(f"{path}: [sweep] output = {out!r} must be a string")
    repeat = head.get("repeat", 1)
    if not isinstance(repeat, int) or isinstance(repeat, bool) or repeat < 1:
        raise SweepError(f"{path}: [sweep] repeat = {repeat!r} must be an integer >= 1")
    seed_field = next((f for f in SEED_FIELDS if f in _fields()), None)
    if repeat > 1 and seed_field is None:
        raise SweepError(f"{path}: [sweep] repeat = {repeat} needs a seed field in "
                         f"CrackParams, which has none (fields: {_allowed()})")

    base = data.get("base", {})
    if not isinstance(base, dict):
        raise SweepError(f"{path}: [base] must be a table of CrackParams fields")
    base = {k: _coerce(k, v, f"{path} [base]") for k, v in base.items()}

    grids = data.get("grid", [])
    if isinstance(grids, dict):
        grids = [grids]  # [grid]: one product; [[grid]]: a union of products
    if not isinstance(grids, list) or not all(isinstance(g, dict) for g in grids):
        raise SweepError(f"{path}: [grid] must be a table of field = [values] "
                         "(or [[grid]] tables)")
    all_axes = []
    for n, grid in enumerate(grids):
        where = f"{path} [grid]" + (f" #{n + 1}" if len(grids) > 1 else "")
        axes = {}
        for k, vals in grid.items():
            if k not in _fields():
                raise SweepError(f"{where}: unknown field {k!r}; CrackParams fields are: "
                                 f"{_allowed()}")
            if k in base:
                raise SweepError(f"{where}: {k} is in both [base] and [grid]; keep it in one")
            if not isinstance(vals, list) or not vals:
                raise SweepError(f"{where}: {k} = {vals!r} must be a non-empty list")
            axes[k] = [_coerce(k, v, where) for v in vals]
        if axes:
            all_axes.append(axes)

    extra = data.get("member", [])
    if isinstance(extra, dict):
        extra = [extra]
    if not isinstance(extra, list) or not all(isinstance(m, dict) for m in extra):
        raise SweepError(f"{path}: [[member]] entries must be tables of CrackParams fields")
    extra = [{k: _coerce(k, v, f"{path} [[member]] #{i + 1}") for k, v in m.items()}
             for i, m in enumerate(extra)]

    points = []
    for axes in all_axes:
        names = list(axes)
        points += [dict(zip(names, combo)) for combo in itertools.product(*axes.values())]
    points += extra
    if not points:
        points = [{}]
    varied = tuple(dict.fromkeys([k for axes in all_axes for k in axes]
                                 + [k for m in extra for k in m]))
    if repeat > 1:  # seeds s, s + 1, ..., s + repeat - 1 from each point's own seed
        seed0 = _defaults()[seed_field]
        points = [p | {seed_field: (p.get(seed_field, base.get(seed_field, seed0)) or 0) + r}
                  for p in points for r in range(repeat)]
        varied = tuple(dict.fromkeys(varied + (seed_field,)))

    defaults = _defaults()
    members, seen = [], {}
    for point in points:
        overrides = base | point
        values = defaults | overrides
        mid = member_id(values)
        if mid in seen:
            continue  # the same run twice (a [[member]] on the grid): run it once
        try:
            params, error = CrackParams(**overrides), None
        except (ValueError, TypeError) as exc:
            params, error = None, f"{type(exc).__name__}: {exc}"
        label = " ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                         for k, v in point.items()) or "base"
        seen[mid] = Member(len(members), mid, overrides, values, label, params, error)
        members.append(seen[mid])
    return Sweep(name=name, path=path.resolve(), output=pathlib.Path(out).resolve(), text=text,
                 description=description, varied=varied, members=members)


# ---- member folders ---------------------------------------------------------------------
def _member_dir(out: pathlib.Path, mid: str) -> pathlib.Path:
    return out / "members" / mid


def _work_dir(out: pathlib.Path, mid: str) -> pathlib.Path:
    return out / ".work" / mid


def _state(d: pathlib.Path) -> str | None:
    if (d / "summary.json").is_file():
        return FINISHED
    if (d / "failed.json").is_file():
        return FAILED
    return None if d.exists() else PENDING


def member_states(sweep: Sweep) -> dict[str, str]:
    """id -> "finished" | "failed" | "pending" from the member folders on disk."""
    return {m.id: _state(_member_dir(sweep.output, m.id)) or PENDING for m in sweep.members}


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_umask()


def _atomic(path: pathlib.Path, writer) -> None:
    """Write ``path`` through ``writer(tmp_name)`` on a hidden temporary name in the same
    folder, synced, then renamed over ``path``: readers see the old or the new file."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name + ".", suffix=".tmp")
    os.close(fd)
    try:
        writer(tmp)
        os.chmod(tmp, _FILE_MODE)  # mkstemp makes 0600; files get the usual mode
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _write_json(path: pathlib.Path, obj) -> None:
    text = json.dumps(obj, indent=2, default=str) + "\n"
    _atomic(path, lambda p: pathlib.Path(p).write_text(text))


def prepare_member(sweep: Sweep, member: Member, work: pathlib.Path, *, lammps_inputs: bool,
                   ranks: int = 1) -> None:
    """Make a fresh work folder for a member: ``member.json`` and, for an in-process
    run, the files :func:`~viscocrack.workflows.run.run_crack` writes before LAMMPS
    starts (``strip.data``, ``params.json``)."""
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    _write_json(work / "member.json", {
        "schema": SCHEMA, "sweep": sweep.name, "id": member.id, "label": member.label,
        "overrides": member.overrides, "params": member.values, "ranks": ranks,
        "host": os.uname().nodename, "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "deck_sha256": deck_fingerprint()})
    if lammps_inputs:
        from .lattice import build_strip, write_data

        write_data(build_strip(member.params.strip_params()), work / "strip.data")
        (work / "params.json").write_text(json.dumps(member.params.as_dict(), indent=2) + "\n")


def _write_failed(work: pathlib.Path, member: Member, stage: str, exc: BaseException | None,
                  message: str | None = None) -> str:
    if message is None:
        message = f"{type(exc).__name__}: {exc}"
    tb = "".join(traceback.format_exception(exc)) if exc is not None else ""
    _write_json(work / "failed.json", {
        "id": member.id, "status": FAILED, "stage": stage, "error": message, "traceback": tb,
        "params": member.values, "time": time.strftime("%Y-%m-%dT%H:%M:%S%z")})
    return message


def _fsync_tree(root: pathlib.Path) -> None:
    for dirpath, _, names in os.walk(root):
        for n in names:
            try:
                fd = os.open(os.path.join(dirpath, n), os.O_RDONLY)
            except OSError:
                continue
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        _fsync_dir(pathlib.Path(dirpath))


def _fsync_dir(d: pathlib.Path) -> None:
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


def _finalize(work: pathlib.Path, final: pathlib.Path) -> None:
    """Sync the member's files, then make it visible as ``members/<id>`` in one rename."""
    _fsync_tree(work)
    final.parent.mkdir(parents=True, exist_ok=True)
    os.rename(work, final)
    _fsync_dir(final.parent)


def _member_deck(d: pathlib.Path) -> str | None:
    """The deck fingerprint a member ran with (None if not recorded)."""
    try:
        return json.loads((d / "member.json").read_text()).get("deck_sha256")
    except (OSError, ValueError):
        return None


def _record_from_disk(d: pathlib.Path, state: str) -> dict:
    if state == FINISHED:
        return {"status": FINISHED, "summary": json.loads((d / "summary.json").read_text()),
                "error": None}
    info = json.loads((d / "failed.json").read_text())
    return {"status": FAILED, "summary": None, "error": info.get("error", "")}


# ---- the table --------------------------------------------------------------------------
def _column_types(sweep: Sweep, records: dict) -> dict:
    cols = dict(MEMBER_COLUMNS)
    hints = _hints()
    for name in _fields():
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
                if name in _fields():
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

    _atomic(sweep.output / "table.h5", write_h5)
    _atomic(sweep.output / "table.csv", write_csv)
    return sweep.output / "table.h5"


def read_table(path: str | os.PathLike) -> dict:
    """The columns of a sweep's ``table.h5`` (file or output folder) as numpy arrays,
    in order; strings decoded, bool columns as int8 (1, 0, -1 missing)."""
    import h5py

    path = pathlib.Path(path)
    if path.is_dir():
        path = path / "table.h5"
    with h5py.File(path, "r") as h5:
        g = h5["members"]
        out = {}
        for name in json.loads(g.attrs["columns"]):
            ds = g[name]
            out[name] = ds.asstr()[:] if h5py.check_string_dtype(ds.dtype) else ds[:]
        return out


# ---- progress ---------------------------------------------------------------------------
def _hms(s: float) -> str:
    s = int(round(s))
    if s >= 3600:
        return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"
    return f"{s // 60}:{s % 60:02d}"


class SweepProgress:
    """Members done / failed / running / pending and time left, on one line of stderr
    (redrawn in place on a terminal; a line every ``every`` seconds otherwise), with a
    line for every member that ends."""

    def __init__(self, name: str, total: int, slots: int, *, enabled: bool = True,
                 stream=None, every: float = 30.0):
        self.name, self.total, self.slots = name, total, max(1, slots)
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.tty = enabled and self.stream.isatty()
        self.every = every
        self.done = self.failed = 0
        self.running: dict[str, float] = {}
        self.times: list[float] = []     # member wall times seen in this sweep run
        self.prior: list[float] = []     # wall_time_s of members finished before
        self.t0 = time.perf_counter()
        self.last = -math.inf
        self.lock = threading.RLock()
        self._stop = threading.Event()
        self._thread = None

    @property
    def pending(self) -> int:
        return self.total - self.done - self.failed - len(self.running)

    def time_left(self) -> float | None:
        times = self.times or self.prior
        if not times:
            return None
        mean = sum(times) / len(times)
        now = time.perf_counter()
        work = self.pending * mean + sum(max(mean - (now - t), 0.0) for t in self.running.values())
        return work / self.slots

    def line(self) -> str:
        n = self.done + self.failed
        frac = n / self.total if self.total else 1.0
        bar = "#" * int(24 * frac) + "-" * (24 - int(24 * frac))
        left = self.time_left()
        return (f"sweep {self.name} [{bar}] {n}/{self.total}: done {self.done}, failed "
                f"{self.failed}, running {len(self.running)}, pending {self.pending}; "
                f"elapsed {_hms(time.perf_counter() - self.t0)}, left "
                + (f"~{_hms(left)}" if left is not None else "?"))

    def _emit(self, text: str | None = None, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if self.tty:
            if text:
                print("\r\x1b[K" + text, file=self.stream)
            print("\r\x1b[K" + self.line(), end="", file=self.stream, flush=True)
        else:
            if text:
                print(text, file=self.stream, flush=True)
            if force or now - self.last >= self.every:
                print(self.line(), file=self.stream, flush=True)
                self.last = now

    def note(self, text: str) -> None:
        with self.lock:
            self._emit(text)

    def start(self, mid: str) -> None:
        with self.lock:
            self.running[mid] = time.perf_counter()
            self._emit()

    def finish(self, mid: str, status: str, text: str) -> None:
        with self.lock:
            t = self.running.pop(mid, None)
            if t is not None:
                self.times.append(time.perf_counter() - t)
                text = f"{text}  ({_hms(self.times[-1])})"
            if status == FINISHED:
                self.done += 1
            else:
                self.failed += 1
            self._emit(text)

    def tick(self) -> None:
        with self.lock:
            if self.tty:
                self._emit()
            elif time.perf_counter() - self.last >= self.every:
                self._emit()

    def __enter__(self):
        if self.enabled:
            self._thread = threading.Thread(target=self._run, name="sweep-progress", daemon=True)
            self._thread.start()
        return self

    def _run(self):
        while not self._stop.wait(1.0):
            self.tick()

    def __exit__(self, *exc):
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        with self.lock:
            self._emit(force=not self.tty)
            if self.tty:
                print(file=self.stream, flush=True)


def _headline(error: str) -> str:
    """The telling line of an error message: LAMMPS's ERROR line if there is one."""
    lines = [ln.strip() for ln in error.splitlines() if ln.strip()]
    for ln in lines:
        if "ERROR" in ln:
            return ln[ln.index("ERROR"):][:200]
    return lines[0][:200] if lines else ""


# ---- the sweep's bookkeeping (the manager) ------------------------------------------------
class _Book:
    """The manager's view: records, the queue of members to run, the table."""

    def __init__(self, sweep: Sweep, retry_failed: bool, progress: SweepProgress | None,
                 rerun_stale: bool = False):
        self.sweep = sweep
        self.out = sweep.output
        self.retry_failed = retry_failed
        self.rerun_stale = rerun_stale
        self.records: dict[str, dict] = {}
        self.queue: list[Member] = []
        self.progress = progress
        self.lock = threading.RLock()
        self.lockfile = None

    # -- start: lock the folder, clear what a killed run left, read what is done --
    def open(self) -> None:
        out = self.out
        out.mkdir(parents=True, exist_ok=True)
        self._lock()
        work = out / ".work"
        if work.exists():
            shutil.rmtree(work)
        for stale in out.glob(".*.tmp"):  # a table or file copy a kill cut short
            stale.unlink(missing_ok=True)
        (out / "members").mkdir(exist_ok=True)
        _atomic(out / ("sweep" + (self.sweep.path.suffix or ".toml")),
                lambda p: pathlib.Path(p).write_text(self.sweep.text))
        deck = deck_fingerprint()
        stale = []
        for m in self.sweep.members:
            d = _member_dir(out, m.id)
            state = _state(d)
            if state is None:  # a member folder with neither marker: not ours to trust
                shutil.rmtree(d)
                state = PENDING
            if state == FINISHED and _member_deck(d) != deck:
                stale.append(m.id)
            if (state == FAILED and self.retry_failed) or (
                    state == FINISHED and self.rerun_stale and m.id in stale):
                trash = _work_dir(out, m.id + ".old")
                trash.parent.mkdir(exist_ok=True)
                os.rename(d, trash)
                shutil.rmtree(trash)
                state = PENDING
            if state == PENDING:
                self.queue.append(m)
            else:
                self.records[m.id] = _record_from_disk(d, state)
        kept = [s for s in stale if s in self.records]
        if kept:
            msg = (f"sweep {self.sweep.name}: {len(kept)} finished member(s) ran with another "
                   f"in.crack.lmp than this one, or did not record it (deck {deck}; e.g. "
                   f"{kept[0]}); their results are kept -- rerun them with --rerun-stale")
            if self.progress is not None:
                self.progress.note(msg)
            else:
                print(msg, file=sys.stderr)
        if self.progress is not None:
            for rec in self.records.values():
                if rec["status"] == FINISHED:
                    self.progress.done += 1
                    wall = (rec["summary"] or {}).get("wall_time_s")
                    if isinstance(wall, (int, float)):
                        self.progress.prior.append(float(wall))
                else:
                    self.progress.failed += 1
        write_table(self.sweep, self.records)
        # members CrackParams refused fail here, before anything runs
        for m in [m for m in self.queue if m.error is not None]:
            self.queue.remove(m)
            work = _work_dir(out, m.id)
            prepare_member(self.sweep, m, work, lammps_inputs=False)
            _write_failed(work, m, "validate", None, m.error)
            _finalize(work, _member_dir(out, m.id))
            self.record(m, {"status": FAILED, "summary": None, "error": m.error})

    def _lock(self) -> None:
        import fcntl

        f = open(self.out / ".lock", "a+")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.seek(0)
            who = f.read().strip()
            f.close()
            raise SweepError(f"another sweep is running in {self.out} ({who}); wait for it "
                             "or stop it") from None
        f.seek(0)
        f.truncate()
        f.write(f"pid {os.getpid()} on {os.uname().nodename}\n")
        f.flush()
        self.lockfile = f

    def close(self) -> None:
        with contextlib.suppress(OSError):
            (self.out / ".work").rmdir()  # only if empty: nothing is left half-done
        if self.lockfile is not None:
            self.lockfile.close()
            self.lockfile = None

    def next(self) -> Member | None:
        with self.lock:
            if not self.queue:
                return None
            m = self.queue.pop(0)
            if self.progress is not None:
                self.progress.start(m.id)
            return m

    def record(self, m: Member, result: dict) -> None:
        with self.lock:
            self.records[m.id] = result
            write_table(self.sweep, self.records)
            if self.progress is not None:
                s = result["status"]
                msg = f"  {m.id} {s:8s} {m.label}"
                summ = result.get("summary") or {}
                if s == FINISHED and summ.get("terminal_velocity_cR") is not None:
                    msg += f"  v = {summ['terminal_velocity_cR']:.3f} c_R"
                if s == FAILED:
                    msg += "  " + _headline(result.get("error") or "")
                self.progress.finish(m.id, s, msg)


# ---- serial mode --------------------------------------------------------------------------
def _descendants(pid: int) -> list[int]:
    """Process ids below ``pid`` (Linux /proc; empty elsewhere)."""
    parent: dict[int, list[int]] = {}
    try:
        entries = os.listdir("/proc")
    except OSError:
        return []
    for e in entries:
        if not e.isdigit():
            continue
        try:
            with open(f"/proc/{e}/stat") as f:
                stat = f.read()
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        parent.setdefault(ppid, []).append(int(e))
    out, todo = [], [pid]
    while todo:
        kids = parent.get(todo.pop(), [])
        out += kids
        todo += kids
    return out


def _terminate_children() -> None:
    # the wheel's `lmp` is a Python wrapper around the real binary, and mpiexec has
    # proxies and ranks: end the whole tree below this process
    for pid in _descendants(os.getpid()):
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGTERM)


class _Interrupts:
    """SIGINT/SIGTERM: end the child LAMMPS, then raise SweepInterrupted (deferred
    while a member folder is being finalized or the table written)."""

    def __init__(self):
        self.signum: int | None = None
        self._defer = 0
        self._old = {}

    def install(self) -> None:
        if threading.current_thread() is not threading.main_thread():
            return
        for s in (signal.SIGINT, signal.SIGTERM):
            self._old[s] = signal.signal(s, self._handler)

    def restore(self) -> None:
        for s, h in self._old.items():
            signal.signal(s, h)
        self._old = {}

    def _handler(self, signum, frame):
        self.signum = signum
        _terminate_children()
        if not self._defer:
            raise SweepInterrupted(signum)

    @contextlib.contextmanager
    def critical(self):
        self._defer += 1
        try:
            yield
        finally:
            self._defer -= 1
        if self.signum is not None and not self._defer:
            raise SweepInterrupted(self.signum)


def _run_serial(sweep: Sweep, k: int, retry_failed: bool, progress: bool,
                rerun_stale: bool = False) -> None:
    from .run import run_crack

    intr = _Interrupts()
    bar = SweepProgress(sweep.name, len(sweep.members), 1, enabled=progress)
    book = _Book(sweep, retry_failed, bar, rerun_stale)
    intr.install()
    try:
        with intr.critical():
            book.open()
        with bar:
            while (m := book.next()) is not None:
                work, final = _work_dir(sweep.output, m.id), _member_dir(sweep.output, m.id)
                prepare_member(sweep, m, work, lammps_inputs=False, ranks=k)
                try:
                    run_crack(m.params, work, np=k, progress=False)
                    failed = None
                except SweepInterrupted:
                    raise
                except Exception as exc:
                    if intr.signum is not None:  # LAMMPS died of our signal
                        raise SweepInterrupted(intr.signum) from None
                    failed = exc
                with intr.critical():
                    if failed is not None:
                        msg = _write_failed(work, m, "run", failed,
                                            f"{type(failed).__name__}: {failed}"
                                            .replace(str(work), str(final)))
                        _finalize(work, final)
                        book.record(m, {"status": FAILED, "summary": None, "error": msg})
                    else:
                        _finalize(work, final)
                        book.record(m, _record_from_disk(final, FINISHED))
    except SweepInterrupted:
        bar.note(f"sweep {sweep.name}: interrupted; rerun to resume (finished members are kept)")
        raise
    finally:
        intr.restore()
        book.close()


# ---- ensemble mode ------------------------------------------------------------------------
TAG_ASK, TAG_TASK, TAG_GROUP = 701, 702, 703
_POLL = 0.005


def _under_mpi() -> bool:
    """Started by mpiexec/srun (MPICH, Open MPI, PMIx): run in-process on MPI."""
    return any(v in os.environ for v in ("PMI_RANK", "PMI_SIZE", "PMIX_RANK",
                                         "OMPI_COMM_WORLD_SIZE", "MPI_LOCALNRANKS"))


def launcher_rank0() -> bool:
    """True unless mpiexec/srun started this process as a rank other than 0."""
    return all(os.environ.get(v, "0") in ("", "0")
               for v in ("PMI_RANK", "PMIX_RANK", "OMPI_COMM_WORLD_RANK"))


def _wait_message(comm, source: int, tag: int):
    while not comm.iprobe(source=source, tag=tag):
        time.sleep(_POLL)
    return comm.recv(source=source, tag=tag)


def _wait_request(req) -> None:
    while not req.Test():
        time.sleep(_POLL)


def _run_inprocess(sweep: Sweep, m: Member, sub, world) -> dict | None:
    """One member on the group's communicator ``sub``; returns the result on the
    group's rank 0 (None elsewhere)."""
    from .demo import deck_path
    from .lammps_env import open_lammps
    from .run import last_step

    leader = sub.Get_rank() == 0
    work, final = _work_dir(sweep.output, m.id), _member_dir(sweep.output, m.id)
    args = ["-screen", "lammps.out", "-var", "data", "strip.data"]
    for key, val in m.params.deck_vars().items():
        args += ["-var", key, val]
    home = os.getcwd()
    error, n_atoms = None, 0
    t0 = time.perf_counter()
    _chdir(work)  # the deck writes events.txt and restarts here: on every rank
    lmp = None
    try:
        lmp = open_lammps(args, comm=sub, log=work / "log.lammps")
        lmp.file(str(deck_path("in.crack.lmp")))
        n_atoms = int(lmp.get_natoms())
    except Exception as exc:
        error = exc
        if type(exc).__name__ == "MPIAbortException" and sub.Get_size() > 1:
            # an error on one rank: the others of the group are stuck in LAMMPS and
            # only MPI_Abort ends them; record the member as failed first
            msg = f"{type(exc).__name__}: {exc}"
            with contextlib.suppress(Exception):
                _write_failed(work, m, "run", exc)
                _finalize(work, final)
            print(f"sweep {sweep.name}: member {m.id} stopped LAMMPS on one rank ({msg}); "
                  "aborting the ensemble: rerun to resume, the member is recorded as failed",
                  file=sys.stderr, flush=True)
            world.Abort(3)
    finally:
        if lmp is not None:
            with contextlib.suppress(Exception):
                lmp.close()
        os.chdir(home)
    wall = time.perf_counter() - t0
    errors = sub.gather(None if error is None else f"{type(error).__name__}: {error}", root=0)
    if not leader:
        return None
    msgs = [e for e in errors if e]
    if msgs:
        from .run import explain_failure

        screen = (work / "lammps.out").read_text() if (work / "lammps.out").is_file() else ""
        msg = _write_failed(work, m, "run", error,
                            explain_failure(screen + "\n" + msgs[0], m.params, final))
        _finalize(work, final)
        return {"status": FAILED, "summary": None, "error": msg}
    try:
        from .report import write_report

        steps = last_step(work / "log.lammps")
        _write_json(work / "run.json", {
            "wall_time_s": wall, "steps": steps, "n_atoms": n_atoms, "np": sub.Get_size(),
            "matom_steps_per_s": n_atoms * steps / wall / 1e6 if wall > 0 else math.nan})
        write_report(work)
    except Exception as exc:
        msg = _write_failed(work, m, "report", exc)
        _finalize(work, final)
        return {"status": FAILED, "summary": None, "error": msg}
    _finalize(work, final)
    return _record_from_disk(final, FINISHED)


def _run_ensemble(sweep: Sweep, k: int, retry_failed: bool, progress: bool,
                  rerun_stale: bool = False) -> None:
    from mpi4py import MPI  # before lammps (the wheel's liblammps needs MPICH loaded)

    world = MPI.COMM_WORLD
    rank, size = world.Get_rank(), world.Get_size()
    if k < 1 or size % k:
        raise SweepError(f"--ranks-per-run {k} does not divide the {size} MPI ranks: "
                         f"use mpiexec -n N with N a multiple of {k}")
    n_groups = size // k
    threads_ok = MPI.Query_thread() == MPI.THREAD_MULTIPLE
    # without MPI_THREAD_MULTIPLE rank 0's group only manages (its ranks idle)
    dedicated = n_groups > 1 and not threads_ok
    slots = n_groups - 1 if dedicated else n_groups
    bar = SweepProgress(sweep.name, len(sweep.members), slots,
                        enabled=progress and rank == 0)
    book = _Book(sweep, retry_failed, bar, rerun_stale) if rank == 0 else None
    err = None
    if rank == 0:
        try:
            book.open()
        except Exception as exc:  # noqa: BLE001 - every rank must hear about it
            err = exc
    err_msg = world.bcast(None if err is None else str(err), root=0)
    if err_msg is not None:
        if book is not None:
            book.close()
        if err is not None:
            raise err
        raise SweepError(err_msg)
    if dedicated and rank == 0:
        bar.note(f"sweep {sweep.name}: MPI without MPI_THREAD_MULTIPLE: rank 0's group of {k} "
                 "only hands out members")
    color = rank // k
    sub = world.Split(color, rank)
    leader = sub.Get_rank() == 0
    index = {m.id: m for m in sweep.members}
    manager = None
    try:
        with bar:
            if rank == 0 and n_groups > 1:
                manager = _Manager(book, world, [g * k for g in range(1, n_groups)])
                if threads_ok:
                    manager.start()
            if dedicated and rank == 0:
                manager.serve()
            elif not (dedicated and color == 0):
                result, current = None, None
                while True:
                    if leader:
                        if rank == 0:
                            if current is not None:
                                book.record(current, result)
                            current = book.next()
                        else:
                            world.send((_mid(current), result), dest=0, tag=TAG_ASK)
                            mid = _wait_message(world, 0, TAG_TASK)
                            current = None if mid is None else index[mid]
                        result = None
                        if current is not None:
                            result = _prepare_or_fail(sweep, current, k)
                            if result is not None:
                                continue  # could not even set it up: report, ask again
                        for r in range(1, sub.Get_size()):
                            sub.send(_mid(current), dest=r, tag=TAG_GROUP)
                    else:
                        mid = _wait_message(sub, 0, TAG_GROUP)
                        current = None if mid is None else index[mid]
                    if current is None:
                        break
                    result = _run_inprocess(sweep, current, sub, world)
            if manager is not None:
                manager.join()
            if rank == 0:
                write_table(sweep, book.records)
            _wait_request(world.Ibarrier())  # idle ranks sleep instead of spinning
        sub.Free()
    finally:
        if book is not None:
            book.close()


def _prepare_or_fail(sweep: Sweep, m: Member, k: int) -> dict | None:
    """Set up a member's work folder on the group leader; a failure there fails the
    member (recorded) instead of the whole ensemble."""
    work, final = _work_dir(sweep.output, m.id), _member_dir(sweep.output, m.id)
    try:
        prepare_member(sweep, m, work, lammps_inputs=True, ranks=k)
        return None
    except Exception as exc:
        work.mkdir(parents=True, exist_ok=True)
        msg = _write_failed(work, m, "prepare", exc)
        _finalize(work, final)
        return {"status": FAILED, "summary": None, "error": msg}


def _chdir(d: pathlib.Path, timeout: float = 30.0) -> None:
    """chdir into a folder another rank just made (a network file system may show it
    late)."""
    t0 = time.perf_counter()
    while True:
        try:
            os.chdir(d)
            return
        except FileNotFoundError:
            if time.perf_counter() - t0 > timeout:
                raise
            time.sleep(0.1)


def _mid(m: Member | None) -> str | None:
    return None if m is None else m.id


class _Manager:
    """Rank 0's thread that hands members to the remote group leaders."""

    def __init__(self, book: _Book, world, leaders: list[int]):
        self.book, self.world, self.leaders = book, world, set(leaders)
        self.index = {m.id: m for m in book.sweep.members}
        self.thread = None

    def start(self) -> None:
        self.thread = threading.Thread(target=self._guarded, name="sweep-manager", daemon=True)
        self.thread.start()

    def join(self) -> None:
        if self.thread is not None:
            self.thread.join()

    def _guarded(self) -> None:
        try:
            self.serve()
        except BaseException:  # noqa: BLE001 - a dead manager would hang every group
            traceback.print_exc()
            sys.stderr.flush()
            self.world.Abort(4)

    def serve(self) -> None:
        from mpi4py import MPI

        status = MPI.Status()
        active = set(self.leaders)
        while active:
            if not self.world.iprobe(source=MPI.ANY_SOURCE, tag=TAG_ASK, status=status):
                time.sleep(_POLL)
                continue
            src = status.Get_source()
            done_id, result = self.world.recv(source=src, tag=TAG_ASK)
            if done_id is not None:
                self.book.record(self.index[done_id], result)
            nxt = self.book.next()
            self.world.send(None if nxt is None else nxt.id, dest=src, tag=TAG_TASK)
            if nxt is None:
                active.discard(src)


# ---- entry points -------------------------------------------------------------------------
def run_sweep(path: str | os.PathLike, ranks_per_run: int = 1, retry_failed: bool = False,
              progress: bool = True, *, output: str | os.PathLike | None = None,
              mode: str = "auto", rerun_stale: bool = False) -> pathlib.Path:
    """Run (or resume) a sweep; returns its output folder (``table.h5`` in it).

    Parameters
    ----------
    path : path
        The sweep file.
    ranks_per_run : int
        MPI ranks of each member: serial mode runs ``mpiexec -n k lmp`` per member;
        ensemble mode splits the job's ranks into groups of k.
    retry_failed : bool
        Rerun members recorded as failed (default: keep their record).
    progress : bool
        Progress line on stderr (rank 0).
    output : path, optional
        Output folder instead of the file's ``[sweep] output``.
    mode : "auto" | "serial" | "mpi"
        "auto": ensemble mode when started by mpiexec (PMI variables), else serial.
    rerun_stale : bool
        Rerun finished members that ran with another ``in.crack.lmp`` than the
        installed one (default: keep them and say so; see :func:`deck_fingerprint`).

    Raises
    ------
    SweepError
        A bad sweep file or setup, before anything runs.
    SweepInterrupted
        SIGINT/SIGTERM in serial mode (finished members are kept; rerun to resume).
    """
    if not isinstance(ranks_per_run, int) or ranks_per_run < 1:
        raise SweepError(f"ranks_per_run = {ranks_per_run!r} is out of range: need an integer >= 1")
    if mode not in ("auto", "serial", "mpi"):
        raise SweepError(f"mode = {mode!r}: need 'auto', 'serial' or 'mpi'")
    sweep = load_sweep(path, output)
    if mode == "mpi" or (mode == "auto" and _under_mpi()):
        _run_ensemble(sweep, ranks_per_run, retry_failed, progress, rerun_stale)
    else:
        _run_serial(sweep, ranks_per_run, retry_failed, progress, rerun_stale)
    return sweep.output


def add_sweep_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``sweep`` command to a ``viscocrack`` subparsers object."""
    p = subparsers.add_parser(
        "sweep", help="run or resume a sweep file (serially, or under mpiexec as an ensemble)",
        description="Run the members of a sweep file (TOML; see docs/sweeps.md), skipping the "
                    "ones already finished or failed.  Under `mpiexec -n N` the members run "
                    "in-process on groups of --ranks-per-run ranks.")
    _add_arguments(p)
    return p


def _add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="sweep file (.toml; .yaml with PyYAML)")
    p.add_argument("-o", "--output", default=None,
                   help="output folder (default: the file's [sweep] output, else "
                        "runs/sweeps/NAME)")
    p.add_argument("--ranks-per-run", type=int, default=1, metavar="K",
                   help="MPI ranks per member (ensemble: the job's ranks must be a multiple of K)")
    p.add_argument("--retry-failed", action="store_true", help="rerun members that failed before")
    p.add_argument("--rerun-stale", action="store_true",
                   help="rerun finished members that ran with another in.crack.lmp")
    p.add_argument("--mode", choices=("auto", "serial", "mpi"), default="auto",
                   help="auto (default): ensemble when started by mpiexec, else serial")
    p.add_argument("--list", action="store_true",
                   help="list the members, their ids and states, and run nothing")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress line")


def _list(sweep: Sweep) -> None:
    states = member_states(sweep)
    print(f"sweep {sweep.name}: {len(sweep.members)} members, output {sweep.output}")
    for m in sweep.members:
        note = f"  ({m.error})" if m.error else ""
        print(f"  {m.id}  {states[m.id]:8s}  {m.label}{note}")


def sweep_main(args: argparse.Namespace) -> int:
    """Run the ``sweep`` command; returns the exit status: 0 all members finished,
    1 some failed (recorded in the table), 2 bad sweep file or setup, 128 + signal
    when interrupted."""
    rank0 = launcher_rank0()
    try:
        if args.list:
            sweep = load_sweep(args.file, args.output)
            if rank0:
                _list(sweep)
            return 0
        out = run_sweep(args.file, args.ranks_per_run, args.retry_failed, not args.quiet,
                        output=args.output, mode=args.mode, rerun_stale=args.rerun_stale)
    except SweepError as exc:
        if rank0:
            print(f"viscocrack sweep: {exc}", file=sys.stderr)
        return 2
    except SweepInterrupted as exc:
        return 128 + exc.signum
    table = read_table(out)
    n_fail = int((table["status"] == FAILED).sum())
    n_done = int((table["status"] == FINISHED).sum())
    if rank0:
        print(f"sweep: {n_done} finished, {n_fail} failed of {len(table['id'])}; "
              f"table {out / 'table.h5'}")
    return 1 if n_fail else 0


def main(argv: list[str] | None = None) -> int:
    """``python -m viscocrack.workflows.sweep FILE ...`` (same options as
    ``viscocrack sweep``)."""
    parser = argparse.ArgumentParser(prog="python -m viscocrack.workflows.sweep",
                                     description=__doc__.split("\n\n")[0])
    _add_arguments(parser)
    return sweep_main(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
