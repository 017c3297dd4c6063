"""The benchmarks' floor (bond_style zero in the benchmark decks) and the arithmetic that
sets a bond style's time against it (benchmarks/bench_speed.py `reach`,
benchmarks/bench_plain.py `budget`)."""

from __future__ import annotations

import pathlib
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
    no bond list is rebuilt, and its ghost shell is kelvin/break's (the same
    communication as deck A)."""
    strip = build_strip(StripParams(W=8, L=20, prestrain=0.04, u_th=0.1, seed_bond_type=True))
    write_data(strip, tmp_path / "strained.data", bond_types=2)
    res, _ = _run(BENCH / "decks" / "in.floor.lmp", tmp_path, np_, data="strained.data",
                  steps=50, every=25)
    assert res["natoms"] == strip.n_atoms and res["steps"] == 50
    assert res["neigh_builds"] == 0
    assert float(res["thermo_last"]["KinEng"]) == 0.0
    assert int(res["thermo_last"]["Bonds"]) == strip.n_bonds
    (tmp_path / "kb").mkdir()
    kb, _ = _run(BENCH / "decks" / "in.kelvin_break.lmp", tmp_path / "kb", np_,
                 data="../strained.data", steps=2, every=1)
    assert res["nghost"] == kb["nghost"]
    if np_ > 1:
        assert res["nghost"] > 0


def test_the_plain_deck_has_a_floor(tmp_path):
    """decks/plain/in.kelvin_break.lmp with bond zero builds the same lattice and does not
    start it thermal; with kelvin/break it does."""
    deck = BENCH / "decks" / "plain" / "in.kelvin_break.lmp"
    floor, _ = _run(deck, tmp_path, nx=8, ny=6, steps=20, bond="zero")
    (tmp_path / "kb").mkdir()
    kb, _ = _run(deck, tmp_path / "kb", nx=8, ny=6, steps=20)
    assert floor["natoms"] == kb["natoms"] > 0
    assert float(floor["thermo_last"]["Temp"]) == 0.0
    assert float(kb["thermo_last"]["Temp"]) > 0.0
    assert floor["neigh_builds"] == 0


def _lammps_run(loop_s, bond_s):
    return {"loop_s": loop_s, "breakdown": {"Bond": {"avg_s": bond_s, "pct": 0.0}}}


def test_reach_sets_a_bond_style_against_the_floor_and_the_kernel():
    """Two rounds of 1000 atoms x 1000 steps (1 s = 1000 ns per atom-step)."""
    KB, FL, LB = bench_speed.KB, bench_speed.FLOOR, bench_speed.LB
    by = {(0, KB): _lammps_run(0.040, 0.030), (0, FL): _lammps_run(0.010, 0.0),
          (0, LB): {"loop_s": 0.025, "bond_s": 0.020},
          (1, KB): _lammps_run(0.044, 0.032), (1, FL): _lammps_run(0.012, 0.0),
          (1, LB): {"loop_s": 0.030, "bond_s": 0.024}}
    r = bench_speed.reach(by, [0, 1], 1000, 1000)
    assert r["kb"]["min"] == pytest.approx(40.0) and r["kb"]["max"] == pytest.approx(44.0)
    assert r["kb_rest"]["min"] == pytest.approx(10.0)
    # 25 / (10 + 20) and 30 / (12 + 24)
    assert r["attainable"]["min"] == pytest.approx(30 / 36)
    assert r["attainable"]["max"] == pytest.approx(25 / 30)
    # 25 / 0.8 - 10 = 21.25, 30 / 0.8 - 12 = 25.5; Bond 30 and 32 over them
    assert r["budget"]["min"] == pytest.approx(21.25)
    assert r["kb_bond_over_budget"]["max"] == pytest.approx(30 / 21.25)
    # a round without the floor is left out; none at all gives nothing
    del by[(1, FL)]
    assert bench_speed.reach(by, [0, 1], 1000, 1000)["kb"]["n"] == 1
    assert bench_speed.reach(by, [1], 1000, 1000) == {}


def test_budget_sets_kelvin_break_against_bpm_spring_over_the_floor():
    run = lambda loop, bond: {"natoms": 1000, "steps": 1000, **_lammps_run(loop, bond)}  # noqa: E731
    by = {bench_plain.PLAIN: [run(0.028, 0.018)], bench_plain.BPM: [run(0.036, 0.025)],
          bench_plain.FLOOR: [run(0.009, 0.0)]}
    b = bench_plain.budget(by)
    # ns per atom-step: 36 / 1.8 - 9 = 11; Bond 18 over it
    assert b["budget"]["median"] == pytest.approx(11.0)
    assert b["kb_bond_over_budget"]["median"] == pytest.approx(18 / 11)
    assert bench_plain.budget({bench_plain.PLAIN: by[bench_plain.PLAIN]}) == {}
