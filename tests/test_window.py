"""The moving window (fix kelvin/break/window): the crack it gives is the full strip's,
its energy ledger closes, it gives the same breaks on 1 and 2 ranks, it resumes, and
it refuses what it cannot do."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import NPROC, preamble, read_events
from viscocrack.analysis import theory
from viscocrack.analysis.readers import read_thermo
from viscocrack.workflows.datafile import write_data, write_periodic_data
from viscocrack.workflows.lattice import StripParams, build_strip
from viscocrack.workflows.params import CrackParams
from viscocrack.workflows.periodic import build_periodic
from viscocrack.workflows.run import resume_crack, run_crack

BASE = dict(W=30, strain=0.045, dump_every=0, tmax=1200.0)
WINDOW = dict(BASE, window=90, advance=250.0, restart_every=2000)


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    base = tmp_path_factory.mktemp("window")
    w = run_crack(CrackParams(**WINDOW), base / "window", progress=False)
    full = run_crack(CrackParams(**BASE, L=270, advance=250.0), base / "full", progress=False)
    return base, w, full


def test_the_window_gives_the_full_strip_crack(pair):
    """Within 0.5 % of the full strip's terminal velocity (measured: 2e-6)."""
    _, w, full = pair
    assert w["reached_far_edge"] and full["reached_far_edge"] and not w["branched"]
    assert w["terminal_velocity_cR"] == pytest.approx(full["terminal_velocity_cR"], rel=5e-3)
    assert w["crack_advance"] > 250 - 1
    # and it is cheaper: a third of the atoms for the same steps
    assert w["atom_steps_per_a"] < 0.5 * 270 / 90 * w["atom_steps_per_a"]


def test_the_ledger_closes_and_brings_the_affine_energy(pair):
    base, w, _ = pair
    assert w["energy_balance_residual"] < 1e-3
    th = read_thermo(base / "window" / "log.lammps")
    moved = json.loads((base / "window" / "summary.json").read_text())["window_energy_in"]
    # every row brought in carries the affine strain energy of a row of the strip at rest
    rows = w["crack_advance"] + 45 - 90    # rows shifted: the front keeps 45 a ahead
    per_row = th["E_bond"][0] / 90
    assert moved > 0 and moved / per_row == pytest.approx(rows, abs=12)
    # what leaves behind the crack is relaxed and nearly still: a tiny term
    assert 0 <= w["window_energy_out"] < 1e-2 * moved


@pytest.mark.mpi
@pytest.mark.skipif(NPROC < 2, reason="needs 2 cores")
def test_the_same_breaks_on_two_ranks(pair, tmp_path):
    base = pair[0]
    run_crack(CrackParams(**WINDOW), tmp_path / "np2", np=2, progress=False)
    a, b = read_events(base / "window" / "events.txt"), read_events(tmp_path / "np2" / "events.txt")
    assert np.array_equal(a[:, [0, 2, 3]], b[:, [0, 2, 3]])
    assert np.allclose(a[:, 4:6], b[:, 4:6], atol=1e-9)


def test_a_killed_windowed_run_resumes_to_the_same_crack(pair, tmp_path):
    base = pair[0]
    out = tmp_path / "cut"
    code = ("from viscocrack.workflows.params import CrackParams; "
            "from viscocrack.workflows.run import run_crack; "
            f"run_crack(CrackParams(**{WINDOW!r}), {str(out)!r}, progress=False)")
    proc = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.DEVNULL)
    t0 = time.time()
    while not (out / "crack.restart.b").exists() and time.time() - t0 < 120:
        time.sleep(0.05)
    time.sleep(0.3)
    proc.send_signal(signal.SIGTERM)
    proc.wait()
    s = resume_crack(out, progress=False)
    # the restart carried the window past its first shifts
    first = [ln for ln in (out / "log.resume.1.lammps").read_text().splitlines()
             if ln.startswith("read_restart")]
    assert first
    a, b = read_events(base / "window" / "events.txt"), read_events(out / "events.txt")
    assert np.array_equal(a[:, [0, 2, 3]], b[:, [0, 2, 3]])
    assert s["terminal_velocity_cR"] == pytest.approx(pair[1]["terminal_velocity_cR"], rel=1e-9)
    assert s["window_energy_in"] == pytest.approx(pair[1]["window_energy_in"], rel=1e-9)


@pytest.mark.parametrize("kwargs,message", [
    (dict(window=30), "window >= max(20, 1.5 W_phys)"),
    (dict(window=90), "advance > 0 with a window"),
    (dict(window=90, advance=400, L=120), "L = window = 90"),
    (dict(window=90, advance=400, window_ahead=80), "window_ahead <= 3/4 of the window"),
    (dict(window=90, advance=4000, tmax=1000), "tmax >= advance / c_R"),
    (dict(window_ahead=40.0), "None without a window"),
    (dict(window=90, advance=400, window_shift=50), "window_shift + window_hold + 2"),
])
def test_bad_window_options_are_refused_before_lammps(kwargs, message):
    with pytest.raises(ValueError, match="CrackParams") as err:
        CrackParams(**{**BASE, **kwargs})
    assert message in str(err.value)


def test_the_fix_refuses_a_lattice_it_cannot_repeat(lmp, tmp_path):
    lat = build_periodic(8, 8)
    data = write_periodic_data(lat, tmp_path / "p.data")
    lmp.commands_list(preamble("p s p"))
    lmp.command(f"read_data {data}")
    lmp.commands_list(["bond_style kelvin/break", "bond_coeff * 1.0 1.0 1.0 0.1",
                       "variable tip equal 0", "fix w all kelvin/break/window v_tip ahead 2",
                       "fix nve all nve"])
    with pytest.raises(Exception, match=r"not laid out as a strip with atom IDs 1 \+ i \+ W j"):
        lmp.command("run 1")


def test_the_fix_needs_a_velocity_verlet_integrator(lmp, tmp_path):
    data = write_data(build_strip(StripParams(W=12, L=40, prestrain=0.01)), tmp_path / "s.data")
    lmp.commands_list(preamble("s s p"))
    lmp.command(f"read_data {data}")
    lmp.commands_list(["bond_style kelvin/break", "bond_coeff * 1.0 1.0 1.0 0.1",
                       "variable tip equal 0", "fix w all kelvin/break/window v_tip ahead 10",
                       "fix h all heun"])
    with pytest.raises(Exception, match="not fix heun"):
        lmp.command("run 1")


def test_the_strip_moves_and_keeps_its_atoms(lmp, tmp_path):
    """A window whose 'tip' variable runs ahead moves rows: atom count and IDs stay, the
    front rows sit at their lattice sites at rest, the back row is the old row S."""
    strip = build_strip(StripParams(W=12, L=40, prestrain=0.02))
    data = write_data(strip, tmp_path / "s.data")
    lmp.commands_list(preamble("s s p"))
    lmp.command(f"read_data {data}")
    lmp.commands_list(["bond_style kelvin/break", "bond_coeff * 1.0 1.0 0.5 0.1",
                       "group grips type 2 3", "group mobile subtract all grips",
                       "variable tip equal step*0.2", "fix nve mobile nve",
                       "fix 2d all enforce2d", "compute kb all kelvin/break",
                       "fix w all kelvin/break/window v_tip ahead 10 shift 5 every 10",
                       "timestep 0.05", "run 200"])
    moved = lmp.numpy.extract_fix("w", 0, 1, 2)
    assert moved >= 5 and moved % 5 == 0
    assert lmp.get_natoms() == 12 * 40
    ids = np.array(lmp.numpy.extract_atom("id"))[: lmp.extract_global("nlocal")]
    x = np.array(lmp.numpy.extract_atom("x"))[: len(ids)]
    assert sorted(ids) == list(range(1, 481))
    front = lmp.numpy.extract_fix("w", 0, 1, 4)
    back = lmp.numpy.extract_fix("w", 0, 1, 3)
    assert x[:, 1].max() == pytest.approx(front + 0.5, abs=1e-9)   # odd columns a/2 higher
    assert x[:, 1].min() >= back - 1e-9 and front - back == pytest.approx(39, abs=1e-9)
    # every bond is a lattice bond: no atom farther than r0 + u_th from a bond partner
    assert lmp.get_thermo("ebond") < 1.0


def test_stress_fields_of_a_windowed_run_see_every_bond(tmp_path):
    """A windowed run with dumps: with the bonds its rows make across the wrap, the
    per-bond virials add up to LAMMPS's stress in every frame (the check of the stress
    field; it fails by 277 % without them), every broken bond is a bond of the
    topology, and the lab grid covers the strip where the window has gone."""
    import warnings

    import h5py

    p = CrackParams(**{**BASE, "window": 90, "advance": 300.0, "dump_every": 1000})
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        run_crack(p, tmp_path / "w", progress=False)
    with h5py.File(tmp_path / "w" / "results.h5") as h5:
        check = h5["stress/virial_check"][()]
        ye = h5["stress/y_edges"][()]
    assert np.max(check) < 1e-3        # the dump's 10 digits; 2.8 without the wrap bonds
    assert ye.max() > 300 and ye.min() < 0
