"""Member folders: each member runs in ``.work/<id>/`` and lands whole in
``members/<id>/`` in one rename, finished or failed."""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import time
import traceback

from viscocrack.analysis.files import fsync_dir, write_json

from ..run import prepare_inputs
from .common import FAILED, FINISHED, PENDING, SCHEMA
from .spec import Member, Sweep, deck_fingerprint


# ---- member folders ---------------------------------------------------------------------
def member_dir(out: pathlib.Path, mid: str) -> pathlib.Path:
    return out / "members" / mid


def work_dir(out: pathlib.Path, mid: str) -> pathlib.Path:
    return out / ".work" / mid


def member_state(d: pathlib.Path) -> str | None:
    if (d / "summary.json").is_file():
        return FINISHED
    if (d / "failed.json").is_file():
        return FAILED
    return None if d.exists() else PENDING


def member_states(sweep: Sweep) -> dict[str, str]:
    """id -> "finished" | "failed" | "pending" from the member folders on disk."""
    return {m.id: member_state(member_dir(sweep.output, m.id)) or PENDING for m in sweep.members}


def prepare_member(sweep: Sweep, member: Member, work: pathlib.Path, *, lammps_inputs: bool,
                   ranks: int = 1) -> None:
    """Make a fresh work folder for a member: ``member.json`` and, for an in-process
    run, the files :func:`~viscocrack.workflows.run.run_crack` writes before LAMMPS
    starts (``strip.data``, ``params.json``)."""
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    write_json(work / "member.json", {
        "schema": SCHEMA, "sweep": sweep.name, "id": member.id, "label": member.label,
        "overrides": member.overrides, "params": member.values, "ranks": ranks,
        "host": os.uname().nodename, "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "deck_sha256": deck_fingerprint()}, sync=True)
    if lammps_inputs:
        prepare_inputs(member.params, work)


def write_failed(work: pathlib.Path, member: Member, stage: str, exc: BaseException | None,
                  message: str | None = None) -> str:
    if message is None:
        message = f"{type(exc).__name__}: {exc}"
    tb = "".join(traceback.format_exception(exc)) if exc is not None else ""
    write_json(work / "failed.json", {
        "id": member.id, "status": FAILED, "stage": stage, "error": message, "traceback": tb,
        "params": member.values, "time": time.strftime("%Y-%m-%dT%H:%M:%S%z")}, sync=True)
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
        fsync_dir(dirpath)


def finalize(work: pathlib.Path, final: pathlib.Path) -> None:
    """Sync the member's files, then make it visible as ``members/<id>`` in one rename."""
    _fsync_tree(work)
    final.parent.mkdir(parents=True, exist_ok=True)
    os.rename(work, final)
    fsync_dir(final.parent)


def member_deck(d: pathlib.Path) -> str | None:
    """The deck fingerprint a member ran with (None if not recorded)."""
    try:
        return json.loads((d / "member.json").read_text()).get("deck_sha256")
    except (OSError, ValueError):
        return None


class BrokenRecord(ValueError):
    """A member's summary.json or failed.json cannot be read (the message names it)."""


def _read_object(path: pathlib.Path) -> dict:
    try:
        value = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise BrokenRecord(f"{path} cannot be read ({type(exc).__name__}: {exc})") from None
    if not isinstance(value, dict):
        raise BrokenRecord(f"{path} is not a JSON object (it holds a {type(value).__name__})")
    return value


def record_from_disk(d: pathlib.Path, state: str) -> dict:
    """The table record of a member folder; BrokenRecord if its file is damaged."""
    if state == FINISHED:
        return {"status": FINISHED, "summary": _read_object(d / "summary.json"), "error": None}
    info = _read_object(d / "failed.json")
    return {"status": FAILED, "summary": None, "error": str(info.get("error", ""))}


