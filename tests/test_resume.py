"""A killed run resumes from its newest restart file: it reads that file (not the data
file), starts at its step, runs only the steps left, and its report covers the whole
run.  Each check fails if the deck reruns from step 0."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import read_events
from viscocrack.workflows.params import CrackParams
from viscocrack.workflows.run import resume_crack, run_crack
from viscocrack.workflows.rundir import (RunDirError, first_step, last_step, restart_files,
                                         restart_step)

P = dict(W=50, L=100, tmax=800.0, dump_every=1000, restart_every=1000)


def _kill_after_restart(out, name="crack.restart.b", timeout=120):
    """Start the run in a child process and SIGTERM it once ``name`` exists."""
    code = ("from viscocrack.workflows.params import CrackParams; "
            "from viscocrack.workflows.run import run_crack; "
            f"run_crack(CrackParams(**{P!r}), {str(out)!r}, progress=False)")
    proc = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.DEVNULL)
    t0 = time.time()
    while not (out / name).exists() and time.time() - t0 < timeout:
        time.sleep(0.05)
    time.sleep(0.3)               # let LAMMPS run past the restart step
    proc.send_signal(signal.SIGTERM)  # SIGINT may be ignored in a background job (CI)
    proc.wait()


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("resume")
    ref = run_crack(CrackParams(**P), base / "ref", progress=False)
    _kill_after_restart(base / "cut")
    killed_at = last_step(base / "cut" / "log.lammps")
    # the steps of the restart files the kill left (None: cut while being written); the
    # resumed run overwrites them
    left = [restart_step(f) for f in restart_files(base / "cut")]
    resumed = resume_crack(base / "cut", progress=False)
    return base, ref, resumed, (killed_at, left)


def test_the_resumed_part_reads_the_restart_and_starts_at_its_step(runs):
    base, ref, s, (killed_at, left) = runs
    cut = base / "cut"
    log = (cut / "log.resume.1.lammps").read_text()
    commands = [ln.split()[0] for ln in log.splitlines() if ln.strip()]
    assert "read_restart" in commands and "read_data" not in commands
    start = first_step(cut / "log.resume.1.lammps")
    assert start > 0 and start % P["restart_every"] == 0
    assert start <= killed_at < last_step(cut / "log.resume.1.lammps")
    # the file it read is the newest readable one the kill left: at the last restart step
    # before the kill, or the one before it if the kill cut that file while it was written
    part = json.loads((cut / "run.json").read_text())["segments"][1]
    assert part["resumed_from"] == start and part["restart"].startswith("crack.restart.")
    assert start == max(step for step in left if step is not None)
    every = P["restart_every"]
    assert killed_at // every * every - every <= start


def test_the_resumed_run_runs_only_the_steps_left_and_counts_them_once(runs):
    base, ref, s, (killed_at, _) = runs
    cut = base / "cut"
    run = json.loads((cut / "run.json").read_text())
    assert len(run["segments"]) == 2
    start = run["segments"][1]["first_step"]
    assert run["segments"][1]["last_step"] - start == ref["steps"] - start
    assert run["segments"][0]["killed"] and run["segments"][0]["wall_time_s"] is None
    assert run["steps"] == ref["steps"] == s["steps"]            # each step of the run once
    assert run["steps_integrated"] == ref["steps"] + killed_at - start   # what LAMMPS did
    # the speed: every integrated step over the wall time of both parts, not inflated
    assert 0.5 < run["wall_time_s"] / ref["wall_time_s"] < 3
    assert s["matom_steps_per_s"] == pytest.approx(
        run["n_atoms"] * run["steps_integrated"] / run["wall_time_s"] / 1e6)


def test_the_resumed_run_is_the_uninterrupted_crack(runs):
    base, ref, s, _ = runs
    a, b = read_events(base / "ref" / "events.txt"), read_events(base / "cut" / "events.txt")
    assert np.array_equal(a[:, [0, 2, 3]], b[:, [0, 2, 3]])      # no event twice, none lost
    assert s["terminal_velocity_cR"] == pytest.approx(ref["terminal_velocity_cR"], rel=1e-9)
    # the report covers every log part: energy released and heat of the whole run
    assert s["energy_released"] == pytest.approx(ref["energy_released"], rel=1e-9)
    assert s["heat_total"] == pytest.approx(ref["heat_total"], rel=1e-6)
    assert s["energy_balance_residual"] < 1e-3
    # the dump has each frame once
    steps = []
    lines = (base / "cut" / "dump.atoms.lammpstrj").read_text().splitlines()
    for i, ln in enumerate(lines):
        if ln.startswith("ITEM: TIMESTEP"):
            steps.append(int(lines[i + 1]))
    assert steps == sorted(set(steps)) and steps[0] == 0


def test_a_finished_run_has_nothing_to_resume(runs):
    base = runs[0]
    with pytest.raises(RunDirError, match="has finished"):
        resume_crack(base / "ref", progress=False)
