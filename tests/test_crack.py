"""The crack scene end to end: deck, seed protocol, `viscocrack run`, rank counts."""

from __future__ import annotations

import json
import subprocess

import h5py
import numpy as np
import pytest

from conftest import NPROC, read_events
from viscocrack.analysis.readers import read_events as read_events_an, read_positions
from viscocrack.analysis.tips import tip_history
from viscocrack.workflows import launch
from viscocrack.workflows.deck import deck_path
from viscocrack.workflows.run import run_crack
from viscocrack.workflows.params import CrackParams, DtLimitError

SHORT = dict(W=50, L=100, tmax=800.0, dump_every=0)


@pytest.fixture(scope="module")
def short_runs(tmp_path_factory):
    """The default scene on a shorter strip, on 1 rank and (if possible) 2 ranks."""
    base = tmp_path_factory.mktemp("crack")
    out = {1: run_crack(CrackParams(**SHORT), base / "np1", progress=False)}
    if NPROC >= 2:
        out[2] = run_crack(CrackParams(**SHORT), base / "np2", np=2, progress=False)
    return base, out


def test_default_crack_runs_straight_to_the_far_end(short_runs):
    base, runs = short_runs
    s = runs[1]
    assert s["reached_far_edge"] and not s["branched"] and s["n_tips"] == 1
    assert s["ran_by_itself"] and s["seed_state"] == 1 and s["grip_breaks"] == 0
    ev = read_events(base / "np1" / "events.txt")
    centre = 0.5 * (ev[:, 4].min() + ev[:, 4].max())
    data_x = read_positions(base / "np1" / "strip.data")[:, 0]
    assert abs(centre - 0.5 * (data_x.min() + data_x.max())) < 0.5
    assert np.max(np.abs(ev[:, 4] - 0.5 * (data_x.min() + data_x.max()))) < 2.0
    # it ran by itself: the seed was released by the crack, long before the far edge
    log = (base / "np1" / "log.lammps").read_text()
    assert "Fix halt condition for fix-id stop met" in log
    assert 0.3 < s["terminal_velocity_cR"] < 0.9 and s["terminal_velocity_err_cR"] < 0.05
    assert s["energy_balance_residual"] < 1e-3
    for name in ("crack.png", "velocity.png", "summary.json", "results.h5"):
        assert (base / "np1" / name).stat().st_size > 0
    with h5py.File(base / "np1" / "results.h5") as h5:
        for g in ("tips", "velocity", "energy", "events", "params"):
            assert g in h5
    summary = json.loads((base / "np1" / "summary.json").read_text())
    for key in ("delta", "terminal_velocity_cR", "terminal_velocity_cT", "terminal_velocity_err_cR",
                "branched", "wall_time_s", "matom_steps_per_s"):
        assert key in summary


@pytest.mark.mpi
@pytest.mark.skipif(NPROC < 2, reason="needs 2 cores")
def test_one_and_two_ranks_agree_on_the_tip_history(short_runs):
    base, runs = short_runs
    t1, s1 = tip_history(read_events_an(base / "np1" / "events.txt"))
    t2, s2 = tip_history(read_events_an(base / "np2" / "events.txt"))
    assert runs[2]["broken_bonds"] == runs[1]["broken_bonds"]
    grid = np.linspace(s1[0], min(s1[-1], s2[-1]), 200)
    # time at which each tip position was reached
    at1 = t1[np.searchsorted(s1, grid)]
    at2 = t2[np.searchsorted(s2, grid)]
    assert np.max(np.abs(at1 - at2)) < 0.5  # within ten time steps of dt = 0.05
    assert runs[2]["terminal_velocity_cR"] == pytest.approx(runs[1]["terminal_velocity_cR"], rel=1e-3)


def test_below_griffith_the_crack_stops_with_the_seed(tmp_path):
    p = CrackParams(W=30, L=60, strain=0.02, seed_speed=0.2, seed_length=15.0, tmax=300.0,
                    dump_every=0)
    assert p.delta < 1
    s = run_crack(p, tmp_path, progress=False)
    ev = read_events(tmp_path / "events.txt")
    ystart = read_positions(tmp_path / "strip.data")[:, 1].min()
    assert np.max(ev[:, 5]) - ystart < 15.0 + 1.0
    assert not s["reached_far_edge"] and not s["ran_by_itself"] and s["seed_state"] == 2
    # nothing broke after the cut stopped (the cut front reaches 15 a at t = 75)
    assert np.max(ev[:, 1]) <= 15.0 / 0.2 + 0.05


@pytest.mark.parametrize("kwargs,message", [
    (dict(W=3), "CrackParams.W = 3 is out of range: need an integer 4 <= W <= 100000"),
    (dict(strain=0.0), "CrackParams.strain = 0.0 is out of range: need strain > 0"),
    (dict(strain=0.2), "CrackParams.strain = 0.2 is out of range"),
    (dict(eta0=-1.0), "CrackParams.eta0 = -1.0 is out of range: need eta0 >= 0"),
    (dict(seed_speed=0.5), "CrackParams.seed_speed = 0.5 is out of range: need 0 < seed_speed < c_T/2"),
    (dict(seed_length=500.0), "CrackParams.seed_length = 500.0 is out of range"),
    (dict(dt=0.2), "CrackParams.dt = 0.2 exceeds the verlet_predict stability limit dt_crit = 0.1602 for eta0 = 1.0"),
    (dict(dt=0.4, integrator="verlet"), "CrackParams.dt = 0.4 exceeds the verlet stability limit dt_crit = 0.2910 for eta0 = 1.0"),
    (dict(integrator="leapfrog"), "CrackParams.integrator = 'leapfrog'"),
])
def test_bad_parameters_fail_before_lammps(kwargs, message):
    with pytest.raises(ValueError) as err:
        CrackParams(**kwargs)
    assert message in str(err.value)


def test_dt_guard_is_a_dt_limit_error_and_can_be_forced():
    with pytest.raises(DtLimitError):
        CrackParams(dt=0.4)
    assert CrackParams(dt=0.4, dt_force=True).dt == 0.4


def test_cli_refuses_bad_dt_with_nonzero_exit(tmp_path):
    proc = subprocess.run([launch._bin_dir() / "viscocrack", "run", "--dt", "0.2", "-o",
                           str(tmp_path / "x")], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "exceeds the verlet_predict stability limit dt_crit = 0.1602" in proc.stderr
    assert not (tmp_path / "x").exists()


def test_deck_refuses_bad_dt(tmp_path):
    proc = subprocess.run([launch.lmp_executable(), "-in", str(deck_path("in.crack.lmp")),
                           "-var", "dt", "0.4", "-var", "integrator", "verlet", "-log",
                           "none"], cwd=tmp_path, capture_output=True, text=True,
                          env=launch.lammps_environment())
    assert proc.returncode != 0
    assert "ERROR: dt = 0.4 exceeds the verlet stability limit dt_crit = 0.2910" in proc.stdout


def test_a_run_that_blows_up_stops_with_a_clear_message(tmp_path):
    from viscocrack.workflows.run import RunFailed

    p = CrackParams(W=30, L=60, dt=0.32, dt_force=True, tmax=300.0, dump_every=0)
    with pytest.raises(RunFailed, match="the run blew up: its energy books drifted by more than 10 %") as err:
        run_crack(p, tmp_path, progress=False)
    assert "dt_crit = 0.1602: try a smaller dt" in str(err.value)
    # what was written stays
    assert (tmp_path / "log.lammps").stat().st_size > 0 and (tmp_path / "strip.data").exists()


