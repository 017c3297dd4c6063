"""The benchmarks' floor (bond_style zero in the benchmark decks) and the arithmetic that
sets a bond style's time against it (benchmarks/bench_speed.py `reach`,
benchmarks/bench_plain.py `budget`)."""

from __future__ import annotations

import pathlib
import re
import subprocess
import sys

import pytest

from viscocrack.workflows import launch
from viscocrack.workflows.datafile import write_data
from viscocrack.workflows.lattice import StripParams, build_strip

BENCH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCH))

import bench_plain  # noqa: E402
import bench_speed  # noqa: E402


def _run(deck, cwd, np_=1, **var):
    cmd = [launch.lmp_executable(), "-in", str(deck), "-log", "log.lammps", "-screen", "none",
           "-nocite"]
    for k, v in var.items():
        cmd += ["-var", k, str(v)]
    if np_ > 1:
        cmd = [launch.mpiexec(), "-n", str(np_)] + cmd
    proc = subprocess.run(cmd, cwd=cwd, env=launch.lammps_environment(), capture_output=True,
                          text=True, timeout=300)
    log = (cwd / "log.lammps").read_text()
    assert proc.returncode == 0, log[-2000:]
    return bench_speed.parse_log(log), log


@pytest.mark.parametrize("np_", [1, 2])
def test_the_floor_deck_runs_the_scene_without_moving_it(tmp_path, np_):
    """decks/in.floor.lmp reads a crack strip and steps it with no force: nothing moves,
    no bond list is rebuilt, and on 2 ranks its ghost shell is kelvin/break's (the same
    communication as deck A; a shell of 1.0 or 2.5 instead of 2.1 gives 8 or 20 ghosts
    instead of 16 here)."""
    strip = build_strip(StripParams(W=8, L=20, prestrain=0.04, u_th=0.1, seed_bond_type=True))
    write_data(strip, tmp_path / "strained.data", bond_types=2)
    res, _ = _run(BENCH / "decks" / "in.floor.lmp", tmp_path, np_, data="strained.data",
                  steps=50, every=25)
    assert res["natoms"] == strip.n_atoms and res["steps"] == 50
    assert res["neigh_builds"] == 0
    assert float(res["thermo_last"]["KinEng"]) == 0.0
    assert int(res["thermo_last"]["Bonds"]) == strip.n_bonds
    if np_ > 1:    # on 1 rank there are no ghosts (f f p, 2d)
        (tmp_path / "kb").mkdir()
        kb, _ = _run(BENCH / "decks" / "in.kelvin_break.lmp", tmp_path / "kb", np_,
                     data="../strained.data", steps=2, every=1)
        assert res["nghost"] == kb["nghost"] > 0


def test_the_plain_deck_has_a_floor(tmp_path):
    """decks/plain/in.kelvin_break.lmp with bond zero builds the same lattice and does not
    start it thermal; with kelvin/break it does."""
    deck = BENCH / "decks" / "plain" / "in.kelvin_break.lmp"
    floor, flog = _run(deck, tmp_path, nx=8, ny=6, steps=20, bond="zero")
    (tmp_path / "kb").mkdir()
    kb, klog = _run(deck, tmp_path / "kb", nx=8, ny=6, steps=20)
    # the log echoes the branch of the deck's if that ran
    assert re.search(r"^\s*bond_style zero\s*$", flog, re.M)
    assert not re.search(r"^\s*bond_style kelvin/break", flog, re.M)
    assert re.search(r"^\s*bond_style kelvin/break", klog, re.M)
    assert floor["natoms"] == kb["natoms"] > 0
    assert float(floor["thermo_last"]["Temp"]) == 0.0
    assert float(kb["thermo_last"]["Temp"]) > 0.0
    assert floor["neigh_builds"] == 0
    # and kelvin/break's ghost shell on 2 ranks (shrink-wrapped: 2 steps move nothing far)
    (tmp_path / "np2").mkdir()
    (tmp_path / "np2" / "kb").mkdir()
    f2, _ = _run(deck, tmp_path / "np2", 2, nx=8, ny=6, steps=2, bond="zero")
    k2, _ = _run(deck, tmp_path / "np2" / "kb", 2, nx=8, ny=6, steps=2)
    assert f2["nghost"] == k2["nghost"] > 0


def _lammps_run(loop_s, bond_s):
    return {"loop_s": loop_s, "breakdown": {"Bond": {"avg_s": bond_s, "pct": 0.0}}}


def test_reach_sets_a_bond_style_against_the_floor_and_the_kernel():
    """Two rounds of 1000 atoms x 1000 steps (1 s = 1000 ns per atom-step)."""
    KB, FL, LB = bench_speed.KB, bench_speed.FLOOR, bench_speed.LB
    by = {(0, KB): _lammps_run(0.040, 0.030), (0, FL): _lammps_run(0.010, 0.0),
          (0, LB): {"loop_s": 0.025, "bond_s": 0.020},
          (1, KB): _lammps_run(0.044, 0.032), (1, FL): _lammps_run(0.012, 0.0),
          (1, LB): {"loop_s": 0.030, "bond_s": 0.022}}
    r = bench_speed.reach(by, [0, 1], 1000, 1000)
    assert r["kb"]["min"] == pytest.approx(40.0) and r["kb"]["max"] == pytest.approx(44.0)
    assert r["kb_rest"]["min"] == pytest.approx(10.0)
    # per round, not from medians of the inputs: 25 / (10 + 20) and 30 / (12 + 22)
    assert r["attainable"]["min"] == pytest.approx(25 / 30)
    assert r["attainable"]["max"] == pytest.approx(30 / 34)
    # 25 / 0.8 - 10 = 21.25, 30 / 0.8 - 12 = 25.5; Bond 30 and 32 over them
    assert r["budget"]["min"] == pytest.approx(21.25)
    assert r["kb_bond_over_budget"]["max"] == pytest.approx(30 / 21.25)
    # a floor alone over the target
    slow = dict(by)
    slow[(0, FL)] = _lammps_run(0.040, 0.0)
    assert bench_speed.reach(slow, [0], 1000, 1000)["kb_bond_over_budget"]["max"] == float("inf")
    # a round without the floor is left out; none at all gives nothing
    del by[(1, FL)]
    assert bench_speed.reach(by, [0, 1], 1000, 1000)["kb"]["n"] == 1
    assert bench_speed.reach(by, [1], 1000, 1000) == {}


def test_budget_sets_kelvin_break_against_bpm_spring_over_the_floor():
    run = lambda loop, bond: {"natoms": 1000, "steps": 1000, **_lammps_run(loop, bond)}  # noqa: E731
    by = {bench_plain.PLAIN: [run(0.028, 0.018), run(0.030, 0.020)],
          bench_plain.BPM: [run(0.036, 0.025), run(0.045, 0.030)],
          bench_plain.FLOOR: [run(0.009, 0.0), run(0.010, 0.0)]}
    b = bench_plain.budget(by)
    # ns per atom-step, round by round: 36 / 1.8 - 9 = 11 and 45 / 1.8 - 10 = 15; Bond 18
    # and 20 over them
    assert b["budget"]["min"] == pytest.approx(11.0) and b["budget"]["max"] == pytest.approx(15.0)
    assert b["kb_bond_over_budget"]["max"] == pytest.approx(18 / 11)
    assert b["kb_bond_over_budget"]["min"] == pytest.approx(20 / 15)
    assert bench_plain.budget({bench_plain.PLAIN: by[bench_plain.PLAIN]}) == {}
