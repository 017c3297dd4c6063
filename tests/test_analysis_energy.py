"""Energy budget, heat map and temperature rise: a real short crack run, moving grips,
the PMMA conversion, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import preamble
from viscocrack.analysis.energy import GripWork, energy_budget
from viscocrack.analysis.heat import PMMA_C_T, heat_map, heating_estimate, temperature_rise
from viscocrack.analysis.readers import read_events, read_thermo, universe
from viscocrack.analysis import theory
from viscocrack.workflows.lattice import StripParams, build_strip
from viscocrack.workflows.datafile import write_data
from viscocrack.workflows.run import run_crack
from viscocrack.workflows.params import CrackParams

_RUN = {}


def short_run(tmp_path_factory):
    """One default crack run on a short strip with atom dumps (~3 s), shared by the
    analysis tests of this process."""
    if "dir" not in _RUN:
        d = tmp_path_factory.mktemp("fields_run")
        run_crack(CrackParams(W=50, L=100, tmax=800.0, dump_every=1000), d, progress=False)
        _RUN["dir"] = d
    return _RUN["dir"]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return short_run(tmp_path_factory)


@pytest.fixture(scope="module")
def run_universe(run_dir):
    p = json.loads((run_dir / "params.json").read_text())
    return universe(run_dir / "strip.data", run_dir / "dump.atoms.lammpstrj", dt=p["dt"],
                    additional_columns=True)


def test_energy_budget_closes_on_a_real_run(run_dir):
    b = energy_budget(read_thermo(run_dir / "log.lammps"))
    assert b.released_max > 1.0                      # a crack ran through the strip
    assert b.residual_max < 1e-3, b.residual_max
    assert np.all(b.grip_work == 0) and b.grips.startswith("fixed")
    f = b.fractions()
    assert f["kinetic"] + f["dissipated"] + f["broken"] == pytest.approx(1.0, abs=1e-3)
    # a bond broken by its threshold carries away ~K u_th^2 / 2 = 0.005; the seed cuts
    # some bonds below it, so the mean is a little lower
    per_bond = b.broken[-1] / b.n_broken[-1]
    assert 0.004 < per_bond < 0.0056, per_bond
    assert np.all(np.diff(b.dissipated) >= 0)


def test_heat_map_integrates_to_the_dissipated_energy(run_dir, run_universe):
    """Every dump frame: the heat map sums to c_kb[1] of the same step (thermo, 8 digits)."""
    th = read_thermo(run_dir / "log.lammps")
    steps = th["Step"]
    n = run_universe.trajectory.n_frames
    assert n >= 5
    for k in range(n):
        hm = heat_map(run_universe, k)
        assert hm.mapped == pytest.approx(hm.total, rel=1e-12, abs=1e-15)
        row = np.flatnonzero(steps == hm.step)[0]
        assert hm.total == pytest.approx(th["c_kb[1]"][row], rel=1e-5, abs=1e-7)
    last = heat_map(run_universe, -1, tip=(21.0, 60.0))
    assert last.total > 1.0
    assert 0 < last.tip_heat.sum() <= last.total + 1e-12
    assert np.nanmax(last.delta_T_K) == pytest.approx(
        np.nanmax(temperature_rise(last.heat / np.maximum(last.count, 1))[1]), rel=1e-12)


def test_temperature_rise_conversion():
    """Delta T = Q / (2 k_B) in lattice units; (8/3) c_T^2 / c_e per unit Q/(K a^2) for PMMA,
    the same with the paper's mapping (K a^2 / m = 8 c_T^2 / 3 in both)."""
    assert PMMA_C_T == pytest.approx(928.7, abs=0.1)
    lat, kelvin = temperature_rise(1.0)
    c_e = theory.PMMA_TABLE_I["c_e"]
    assert lat == 0.5
    assert kelvin == pytest.approx(8 / 3 * PMMA_C_T**2 / c_e, rel=1e-12)
    assert kelvin == pytest.approx(1963.2, abs=0.5)
    for mapping in (theory.lattice_to_physical, theory.paper_lattice_to_physical):
        m, K, _ = mapping(rho=1200.0, c_T=PMMA_C_T, eta=1.0, a=59.3e-6, d=1e-3)
        assert K * (59.3e-6) ** 2 / m / c_e == pytest.approx(kelvin, rel=1e-9)


def test_heating_estimate_of_the_run(run_universe, run_dir):
    ev = read_events(run_dir / "events.txt")
    h = heating_estimate(run_universe, events=ev, eta0=1.0, u_th=0.1)
    assert 0 < h["delta_T_faces_mean_K"] <= h["delta_T_max_K"] < 1e3
    assert h["n_face_atoms"] > 150
    assert h["peclet"] > 1e3                        # adiabatic: heat stays where it is made
    assert h["steady_delta_T_K_paper_scale"] > 100 * h["delta_T_max_K"]
    assert h["heat_per_length_over_gamma"] > 1      # more heat than surface energy here
    # the measured power: the largest per-atom heat gain between the last two frames
    traj = run_universe.trajectory
    n = traj.n_frames
    q0, t0 = traj[n - 2].data["c_kba[1]"].copy(), traj[n - 2].time
    q1, t1 = traj[n - 1].data["c_kba[1]"].copy(), traj[n - 1].time
    traj[0]
    h = heating_estimate(run_universe, events=ev, eta0=1.0, u_th=0.1)
    assert h["power_measured_lattice"] == pytest.approx((q1 - q0).max() / (t1 - t0), rel=1e-12)
    assert traj.ts.frame == n - 1 and h["frame_time"] == t1     # left at the frame it read


def test_fixed_grips_do_no_work(run_universe, run_dir):
    r = GripWork(run_universe, events=read_events(run_dir / "events.txt")).run().results
    t, w, moved = r.time, r.work, r.moved
    assert not moved and np.all(w == 0) and len(t) == run_universe.trajectory.n_frames


def test_moving_grips_work_closes_the_budget(lmp, tmp_path):
    """Grips pulled apart at constant speed (fix move): without their work the books are
    off by the work itself; with the work from the dump they close to 1e-3 of it."""
    strip = build_strip(StripParams(W=12, L=16, prestrain=0.01))
    data = write_data(strip, tmp_path / "g.data")
    vg = 0.002
    lmp.command(f"log {tmp_path / 'log.lammps'}")
    lmp.commands_list(preamble("f f p"))
    lmp.command(f"read_data {data}")
    lmp.command("bond_style kelvin/break break off")
    lmp.command("bond_coeff * 1.0 1.0 0.5 0.1")
    xlo, xhi = strip.positions[:, 0].min(), strip.positions[:, 0].max()
    lmp.command(f"velocity all ramp vx {-vg} {vg} x {xlo} {xhi} sum no units box")
    for cmd in ("group left type 2", "group right type 3", "group grips union left right",
                "group mobile subtract all grips", "fix nve mobile nve",
                f"fix mvl left move linear {-vg} 0 0", f"fix mvr right move linear {vg} 0 0",
                "fix 2d all enforce2d", "compute kb all kelvin/break",
                "compute s all stress/atom NULL bond", "compute kba all kelvin/break/atom",
                "thermo_style custom step time ke ebond c_kb[1] c_kb[2] c_kb[3]",
                "thermo_modify norm no", "thermo 10",
                f"dump d all custom 10 {tmp_path / 'g.lammpstrj'} id type x y vx vy c_s[1] "
                "c_s[2] c_s[4] c_kba[1] c_kba[4] c_kba[5] c_kba[6]",
                "dump_modify d format float %.16g", "timestep 0.02", "run 2000"):
        lmp.command(cmd)
    lmp.command("log none")
    u = universe(data, tmp_path / "g.lammpstrj", dt=0.02, additional_columns=True)
    r = GripWork(u, K=1.0, eta0=0.5).run().results
    t, w, moved = r.time, r.work, r.moved
    assert moved and w[-1] > 0
    th = read_thermo(tmp_path / "log.lammps")
    work = np.interp(th["Time"], t, w)
    no_work = energy_budget(th)
    with_work = energy_budget(th, grip_work=work)
    drift = np.abs(with_work.total - with_work.total[0]).max()
    assert np.abs(no_work.total - no_work.total[0]).max() > 0.5 * w[-1]
    assert drift < 1e-3 * w[-1], (drift, w[-1])


def test_energy_budget_bad_input(run_dir):
    th = read_thermo(run_dir / "log.lammps")
    bad = {k: v for k, v in th.items() if k != "c_kb[2]"}
    with pytest.raises(ValueError, match=r"c_kb\[2\]"):
        energy_budget(bad)
    with pytest.raises(ValueError, match="grip_work has 3 values"):
        energy_budget(th, grip_work=[0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="not in the thermo"):
        energy_budget(th, grip_work="f_nope")
    with pytest.raises(FileNotFoundError, match="nope.lammps"):
        energy_budget(run_dir / "nope.lammps")
