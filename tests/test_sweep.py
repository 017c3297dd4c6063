"""Sweeps: the file format, serial and MPI-ensemble runs giving the same table, a killed
sweep resuming without redoing anything, a bad member failing alone."""

from __future__ import annotations

import fcntl
import io
import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from conftest import NPROC
from viscocrack.workflows import launch
from viscocrack.workflows.sweep import (SweepError, SweepProgress, deck_fingerprint, load_sweep,
                                        member_id, read_table, run_sweep)

TINY = pathlib.Path(__file__).resolve().parent.parent / "inputs" / "sweeps" / "tiny.toml"
GOOD = 3  # tiny.toml: W = 12, 14, 16 finish; strain 0.5 and dt 0.6 fail
KILL_SWEEP = """
[sweep]
name = "kill"
[base]
L = 30
strain = 0.07
seed_release = 2.0
tmax = 300.0
dump_every = 0
[grid]
W = [12, 14, 16, 18]
"""


def sweep_cmd(*args, np_: int = 0) -> list[str]:
    cmd = [sys.executable, "-m", "viscocrack.workflows.cli", "sweep", *map(str, args)]
    return [launch.mpiexec(), "-n", str(np_)] + cmd if np_ else cmd


def write(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def mtimes(out: pathlib.Path) -> dict:
    """Modification times of the member files, keyed by (member id, ...) paths."""
    root = out / "members"
    return {p.relative_to(root): p.stat().st_mtime_ns for p in root.rglob("*") if p.is_file()}


def lammps_below(out: pathlib.Path) -> list[int]:
    """Processes whose working folder is inside ``out`` (a LAMMPS left running)."""
    pids = []
    for e in os.listdir("/proc"):
        if e.isdigit():
            try:
                if str(out) in os.readlink(f"/proc/{e}/cwd"):
                    pids.append(int(e))
            except OSError:
                pass
    return pids


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "serial"
    t0 = time.perf_counter()
    assert run_sweep(TINY, output=out, progress=False) == out.resolve()
    return out, time.perf_counter() - t0


# ---- the file ----------------------------------------------------------------------------
@pytest.mark.parametrize("text,message", [
    ("[grid]\nWW = [1, 2]\n", "unknown field 'WW'"),
    ("[base]\nnoise = 1.0\n", "unknown field 'noise'"),
    ("[[member]]\nstrian = 0.05\n", "unknown field 'strian'"),
    ("[grid]\nW = 12\n", "[grid]: W = 12 must be a non-empty list"),
    ("[base]\nW = 12.5\n", "W = 12.5 is not an integer"),
    ("[grid]\ntmax = [100.0, inf]\n", "tmax = inf must be a finite number"),
    ("[base]\nW = 12\n[grid]\nW = [12, 14]\n", "W is in both [base] and [grid]"),
    ("[grids]\nW = [12]\n", "unknown table [grids]"),
    ("[sweep]\nrepeats = 2\n", "unknown key 'repeats' in [sweep]"),
])
def test_bad_file_is_refused_before_anything_runs(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(SweepError) as err:
        run_sweep(path, output=tmp_path / "out", progress=False)
    assert message in str(err.value)
    if "unknown field" in message:
        assert "CrackParams fields are: W, L, strain, eta0" in str(err.value)
    assert not (tmp_path / "out").exists()


def test_cli_refuses_a_bad_file_with_exit_2(tmp_path):
    path = write(tmp_path, "[grid]\nW = [12]\nstrain = [0.06]\nnoise = [1.0]\n")
    proc = subprocess.run(sweep_cmd(path, "-o", tmp_path / "out"), capture_output=True, text=True)
    assert proc.returncode == 2
    assert "unknown field 'noise'; CrackParams fields are: W, L, strain" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_ids_do_not_depend_on_order_or_on_spelling_out_defaults(tmp_path):
    a = load_sweep(write(tmp_path, "[base]\nL = 30\n[grid]\nW = [12, 14]\nstrain = [0.06, 0.07]\n"
                         "[[member]]\nW = 20\neta0 = 2\n", "a.toml"))
    b = load_sweep(write(tmp_path, "[base]\nL = 30\neta0 = 1.0\nu_th = 0.1\n[grid]\n"
                         "strain = [0.07, 0.06]\nW = [14, 12]\n[[member]]\neta0 = 2.0\nW = 20\n",
                         "b.toml"))
    assert len(a.members) == 5
    assert sorted(m.id for m in a.members) == sorted(m.id for m in b.members)
    assert len({m.id for m in a.members}) == 5
    # the id is a hash of the resolved parameters, nothing else
    assert a.members[0].id == member_id(a.members[0].values)
    assert a.members[0].values["dt"] == 0.05 and a.members[-1].values["eta0"] == 2.0
    # a grid point repeated as a [[member]] runs once
    c = load_sweep(write(tmp_path, "[grid]\nW = [12, 14]\n[[member]]\nW = 14\n", "c.toml"))
    assert len(c.members) == 2


def test_repeat_steps_the_noise_seed_and_grids_can_be_a_union(tmp_path):
    s = load_sweep(write(tmp_path, "[sweep]\nrepeat = 3\n[base]\nnoise_xi = 0.01\n"
                         "[[grid]]\nW = [12]\nstrain = [0.07]\n[[grid]]\nW = [25]\n"
                         "strain = [0.05, 0.06]\n"))
    assert [(m.values["W"], m.values["noise_seed"]) for m in s.members][:4] == [
        (12, 20001), (12, 20002), (12, 20003), (25, 20001)]
    assert len(s.members) == 9 and len({m.id for m in s.members}) == 9


def test_yaml_sweep_file(tmp_path):
    pytest.importorskip("yaml")
    y = load_sweep(write(tmp_path, "base: {L: 30}\ngrid: {W: [12, 14]}\n", "s.yaml"))
    t = load_sweep(write(tmp_path, "[base]\nL = 30\n[grid]\nW = [12, 14]\n", "s.toml"))
    assert [m.id for m in y.members] == [m.id for m in t.members]


def test_progress_line_counts_and_time_left():
    buf = io.StringIO()
    bar = SweepProgress("demo", 4, 2, stream=buf, every=0.0)
    bar.start("a")
    bar.start("b")
    bar.finish("a", "finished", "a finished")
    bar.finish("b", "failed", "b failed")
    bar.start("c")
    line = bar.line()
    assert "2/4: done 1, failed 1, running 1, pending 1" in line and "left ~0:" in line
    assert "a finished" in buf.getvalue() and "b failed" in buf.getvalue()


def test_a_second_sweep_on_the_same_folder_is_refused(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    with open(out / ".lock", "a+") as f:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with pytest.raises(SweepError, match="another sweep is running"):
            run_sweep(write(tmp_path, "[grid]\nW = [12]\n"), output=out, progress=False)


# ---- running ---------------------------------------------------------------------------
def test_bad_member_fails_alone_with_its_message(serial):
    out, _ = serial
    t = read_table(out)
    assert list(t["status"]) == ["finished"] * GOOD + ["failed", "failed"]
    assert list(t["W"][:GOOD]) == [12, 14, 16]
    v = t["terminal_velocity_cR"]
    assert np.all((v[:GOOD] > 0.3) & (v[:GOOD] < 0.9)) and np.isnan(v[GOOD:]).all()
    assert np.all(t["broken_bonds"][:GOOD] > 20) and np.all(t["error"][:GOOD] == "")
    # refused by CrackParams: recorded, never started
    assert t["strain"][GOOD] == 0.5
    assert "CrackParams.strain = 0.5 is out of range" in t["error"][GOOD]
    bad = out / t["dir"][GOOD]
    assert json.loads((bad / "failed.json").read_text())["stage"] == "validate"
    assert not (bad / "log.lammps").exists()
    # stopped by LAMMPS: recorded with LAMMPS's message and the traceback
    assert "the run blew up" in t["error"][GOOD + 1] and "try a smaller dt" in t["error"][GOOD + 1]
    info = json.loads((out / t["dir"][GOOD + 1] / "failed.json").read_text())
    assert info["stage"] == "run" and "Traceback" in info["traceback"]
    assert (t["broken_bonds"][GOOD:] == -1).all()
    for d in t["dir"][:GOOD]:
        for name in ("summary.json", "results.h5", "crack.png", "events.txt", "run.json"):
            assert (out / d / name).stat().st_size > 0
    with h5py.File(out / "table.h5") as h5:
        assert h5.attrs["n_finished"] == GOOD and h5.attrs["n_failed"] == 2
        assert h5.attrs["schema"] == "viscocrack-sweep-1" and "[grid]" in h5.attrs["source"]
    csv = (out / "table.csv").read_text().splitlines()
    assert len(csv) == 1 + 5 and csv[0].startswith("index,id,status,error,dir,W,L,strain")
    assert not (out / ".work").exists()


def test_rerun_redoes_nothing_and_retry_failed_only_the_failed(serial, tmp_path):
    out = tmp_path / "copy"
    shutil.copytree(serial[0], out)
    before = mtimes(out)
    proc = subprocess.run(sweep_cmd(TINY, "-o", out), capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1, proc.stderr  # 1: the sweep holds failed members
    assert "3 finished, 2 failed of 5" in proc.stdout
    assert mtimes(out) == before
    run_sweep(TINY, output=out, retry_failed=True, progress=False)
    after = mtimes(out)
    t = read_table(out)
    for mid, status in zip(t["id"], t["status"]):
        files = [k for k in before if k.parts[0] == mid]
        assert files, mid
        assert all((after.get(k) == before[k]) == (status == "finished") for k in files), mid
    assert list(t["status"]) == ["finished"] * GOOD + ["failed", "failed"]


def test_members_run_with_another_deck_are_kept_reported_and_rerun_on_request(serial, tmp_path):
    out = tmp_path / "stale"
    shutil.copytree(serial[0], out)
    t = read_table(out)
    first = out / t["dir"][0]
    info = json.loads((first / "member.json").read_text())
    assert info["deck_sha256"] == deck_fingerprint()
    info["deck_sha256"] = "0" * 12    # as if run before a change of in.crack.lmp
    (first / "member.json").write_text(json.dumps(info))
    before = mtimes(out)
    proc = subprocess.run(sweep_cmd(TINY, "-o", out), capture_output=True, text=True, timeout=120)
    assert "1 finished member(s) ran with another in.crack.lmp" in proc.stderr, proc.stderr
    assert "--rerun-stale" in proc.stderr and mtimes(out) == before    # kept, nothing rerun
    run_sweep(TINY, output=out, rerun_stale=True, progress=False)
    after = mtimes(out)
    rerun = {k.parts[0] for k in before if after.get(k) != before[k]}
    assert rerun == {t["id"][0]}
    assert json.loads((first / "member.json").read_text())["deck_sha256"] == deck_fingerprint()
    assert list(read_table(out)["status"]) == ["finished"] * GOOD + ["failed", "failed"]


@pytest.mark.mpi
@pytest.mark.skipif(NPROC < 2, reason="needs 2 cores")
def test_mpi_ensemble_gives_the_serial_table(serial, tmp_path):
    out = tmp_path / "mpi"
    t0 = time.perf_counter()
    proc = subprocess.run(sweep_cmd(TINY, "-o", out, "--ranks-per-run", 1, np_=2),
                          capture_output=True, text=True, timeout=300)
    wall = time.perf_counter() - t0
    assert proc.returncode == 1, proc.stdout + proc.stderr
    ref, t = read_table(serial[0]), read_table(out)
    for col in ("index", "id", "status", "dir", "W", "L", "strain", "dt", "delta",
                "broken_bonds", "n_tips", "branched", "reached_far_edge", "steps", "np"):
        np.testing.assert_array_equal(t[col], ref[col], err_msg=col)
    for col in ("terminal_velocity_cR", "terminal_velocity_err_cR", "crack_length",
                "energy_balance_residual"):
        np.testing.assert_allclose(t[col], ref[col], rtol=1e-6, err_msg=col)
    assert t["error"][GOOD] == ref["error"][GOOD]
    assert "the run blew up" in t["error"][GOOD + 1]
    # the members really ran in-process on the sub-communicators
    assert "lammps.out" in os.listdir(out / t["dir"][0])
    print(f"serial {serial[1]:.1f} s, mpiexec -n 2 {wall:.1f} s")
    # the job's rank count must be a multiple of --ranks-per-run
    bad = subprocess.run(sweep_cmd(TINY, "-o", tmp_path / "x", "--ranks-per-run", 3, np_=2),
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "--ranks-per-run 3 does not divide the 2 MPI ranks" in bad.stderr
    assert not (tmp_path / "x").exists()


def _start_and_kill(cmd, out, timeout=90.0):
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.perf_counter()
    while not list((out / "members").glob("*/summary.json")):
        assert proc.poll() is None, proc.communicate()
        assert time.perf_counter() - t0 < timeout
        time.sleep(0.01)
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=60)
    return proc.returncode, stderr


def _check_killed(out, n):
    finished = {p.parent.name for p in (out / "members").glob("*/summary.json")}
    assert 1 <= len(finished) < n
    assert not list((out / "members").glob("*/failed.json"))  # killed is not failed
    t = read_table(out)  # a valid table, never a half-written one
    assert set(t["status"]) <= {"finished", "pending"}
    assert set(t["id"][t["status"] == "finished"]) <= finished
    return finished


def test_killed_sweep_resumes_without_redoing_finished_members(tmp_path):
    path, out = write(tmp_path, KILL_SWEEP), tmp_path / "out"
    rc, stderr = _start_and_kill(sweep_cmd(path, "-o", out), out)
    assert rc == 128 + signal.SIGTERM, stderr
    assert "interrupted; rerun to resume" in stderr
    time.sleep(0.2)
    assert lammps_below(out) == []  # the member's LAMMPS went with the sweep
    finished = _check_killed(out, 4)
    before = {m: (out / "members" / m / "summary.json").stat().st_mtime_ns for m in finished}
    proc = subprocess.run(sweep_cmd(path, "-o", out), capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    for m, ns in before.items():
        assert (out / "members" / m / "summary.json").stat().st_mtime_ns == ns
    t = read_table(out)
    assert list(t["status"]) == ["finished"] * 4 and list(t["W"]) == [12, 14, 16, 18]
    with h5py.File(out / "table.h5") as h5:
        assert h5.attrs["n_finished"] == 4 and h5["members/broken_bonds"].shape == (4,)
    assert not (out / ".work").exists() and not list(out.glob(".*.tmp"))


def test_sigterm_during_lammps_ends_lammps_and_leaves_the_member_unfinished(tmp_path):
    # below Griffith with a slow seed cut: LAMMPS would run for minutes
    path = write(tmp_path, "[base]\nW = 12\nL = 30\nstrain = 0.03\nseed_speed = 0.001\n"
                           "tmax = 100000.0\ndump_every = 0\n")
    out = tmp_path / "out"
    proc = subprocess.Popen(sweep_cmd(path, "-o", out), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    t0 = time.perf_counter()
    while not (out / ".work").is_dir() or not lammps_below(out / ".work"):
        assert proc.poll() is None and time.perf_counter() - t0 < 60, proc.communicate()
        time.sleep(0.02)
    time.sleep(0.3)  # well inside the run
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=30)
    assert proc.returncode == 128 + signal.SIGTERM, stderr
    time.sleep(0.2)
    assert lammps_below(out) == []
    assert list((out / "members").iterdir()) == []  # neither finished nor failed
    assert list(read_table(out)["status"]) == ["pending"]


@pytest.mark.mpi
@pytest.mark.skipif(NPROC < 2, reason="needs 2 cores")
def test_killed_ensemble_resumes(tmp_path):
    path, out = write(tmp_path, KILL_SWEEP), tmp_path / "out"
    rc, stderr = _start_and_kill(sweep_cmd(path, "-o", out, "-q", np_=2), out)
    assert rc != 0
    finished = _check_killed(out, 4)
    before = {m: (out / "members" / m / "summary.json").stat().st_mtime_ns for m in finished}
    proc = subprocess.run(sweep_cmd(path, "-o", out, "-q", np_=2), capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert all((out / "members" / m / "summary.json").stat().st_mtime_ns == ns
               for m, ns in before.items())
    assert list(read_table(out)["status"]) == ["finished"] * 4
