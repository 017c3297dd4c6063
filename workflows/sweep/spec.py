"""The sweep file: members from ``[base]``, ``[grid]`` and ``[[member]]``, their
stable ids, and the deck fingerprint that tells a stale member."""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import os
import pathlib
import types
import typing

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from ..deck import CRACK_DECK, deck_path
from ..params import CrackParams
from .common import HASH_FIELDS_V1, SEED_FIELDS, SWEEP_KEYS, TOP_KEYS, SweepError


# ---- the sweep file ---------------------------------------------------------------------
def param_fields() -> dict[str, dataclasses.Field]:
    return {f.name: f for f in dataclasses.fields(CrackParams)}


def _defaults() -> dict:
    return {name: f.default for name, f in param_fields().items()}


def param_hints() -> dict:
    return typing.get_type_hints(CrackParams)


def _allowed() -> str:
    return ", ".join(param_fields())


def _coerce(name: str, value, where: str):
    """Check a value's type against its CrackParams field (ints allowed for floats;
    the string "none" for an optional field); ranges are CrackParams's business."""
    if name not in param_fields():
        raise SweepError(f"{where}: unknown field {name!r}; CrackParams fields are: {_allowed()}")
    hint = param_hints()[name]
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
    return hashlib.sha256(deck_path(CRACK_DECK).read_bytes()).hexdigest()[:12]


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
    seed_field = next((f for f in SEED_FIELDS if f in param_fields()), None)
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
            if k not in param_fields():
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


