"""fix kelvin/noise: the paper's random force per node, <g_i . g_j> = xi T delta_ij."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import NPROC, books, energy_thermo, run_lmp
from test_bond_lattice import lattice_deck
from viscocrack.workflows.periodic import build_periodic
from viscocrack.workflows.datafile import write_periodic_data


def noise_samples(lmp, tmp_path, xi, T, kind="step", seed=7, nsteps=40, dt=0.05):
    """In an unstrained lattice at rest the bond forces vanish, so f = g exactly."""
    lattice_deck(lmp, tmp_path, nx=20, ny=20, dt=dt)
    lmp.command("fix nve all nve")
    lmp.command(f"fix noise all kelvin/noise {xi} {T} {seed} {kind}")
    out = []
    for step in range(nsteps):
        lmp.command(f"reset_timestep {step * 13}")
        lmp.command("run 0 post no")
        n = lmp.extract_global("nlocal")
        out.append(np.array(lmp.numpy.extract_atom("f"))[:n, :2].copy())
    return np.array(out)  # (steps, atoms, 2)


@pytest.mark.parametrize("kind,per_step", [("step", 1.0), ("white", 1 / 0.05)])
def test_zero_mean_and_stated_variance(lmp, tmp_path, kind, per_step):
    xi, T = 2e-7, 100.0
    g = noise_samples(lmp, tmp_path, xi, T, kind=kind)
    n = g.shape[0] * g.shape[1]
    target = xi * T * per_step  # <g . g> per step
    sq = (g ** 2).sum(axis=2)
    # mean of |g|^2 (chi-square with 2 dof: relative sd 1/sqrt(n))
    assert sq.mean() == pytest.approx(target, rel=5 / np.sqrt(n))
    # zero mean, per component
    assert np.all(np.abs(g.reshape(-1, 2).mean(axis=0)) < 5 * np.sqrt(target / 2 / n))
    # independent components, atoms and steps
    flat = g.reshape(-1, 2)
    assert abs(np.corrcoef(flat[:, 0], flat[:, 1])[0, 1]) < 5 / np.sqrt(n)
    assert abs(np.corrcoef(g[:, :-1, 0].ravel(), g[:, 1:, 0].ravel())[0, 1]) < 5 / np.sqrt(n)
    assert abs(np.corrcoef(g[:-1, :, 0].ravel(), g[1:, :, 0].ravel())[0, 1]) < 5 / np.sqrt(n)
    # Gaussian: the fourth moment of a component is 3 sigma^4
    s2 = flat.var()
    assert (flat ** 4).mean() / s2 ** 2 == pytest.approx(3.0, rel=0.1)


def test_same_seed_same_forces_other_seed_other_forces(lmp, tmp_path):
    a = noise_samples(lmp, tmp_path, 1e-7, 100.0, seed=11, nsteps=3)
    lmp.command("clear")
    b = noise_samples(lmp, tmp_path, 1e-7, 100.0, seed=11, nsteps=3)
    lmp.command("clear")
    c = noise_samples(lmp, tmp_path, 1e-7, 100.0, seed=12, nsteps=3)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


def test_noise_work_closes_the_energy_books(lmp, tmp_path):
    """kinetic + elastic + dissipated - noise work is constant up to the quadratic
    variation of the noise kicks in the dashpot books (an Ito term, relative size
    O(dt): 0.7 % here at dt = 0.01, eta0 = 0.5); most of the work is the mean heating
    dt^2 <g^2> / (2m) of the kicks."""
    lattice_deck(lmp, tmp_path, nx=16, ny=16, eta0=0.5, dt=0.01, style_args="break off")
    lmp.command("fix nve all nve")
    lmp.command("fix 2d all enforce2d")
    lmp.command("fix noise all kelvin/noise 1e-4 100 3 step")
    energy_thermo(lmp)
    lmp.command("thermo_style custom step ke ebond c_kb[1] c_kb[2] f_noise")
    lmp.command("thermo_modify norm no")
    lmp.command("run 3000")
    from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR

    work = lmp.numpy.extract_fix("noise", LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR)
    d = books(lmp)
    e = lmp.get_thermo("ke") + lmp.get_thermo("ebond") + d[0] + d[1]
    assert work > 0 and d[0] > 0.5 * work  # heated and dissipated
    assert e == pytest.approx(work, rel=1.5e-2)


DECK = """
units lj
dimension 2
atom_style bond
boundary p p p
special_bonds lj/coul 1 1 1
comm_modify vel yes
newton on off
read_data lat.data
bond_style kelvin/break
bond_coeff 1 1.0 1.0 0.5 0.1
fix nve all nve
fix 2d all enforce2d
fix noise all kelvin/noise 2e-5 100 99 step
fix ev all kelvin/break/events 100 events.txt
compute kb all kelvin/break
thermo_style custom step ke ebond c_kb[3] f_noise
thermo_modify norm no
timestep 0.02
run 1000
print "RESULT $(ke:%.17g) $(ebond:%.17g) $(f_noise:%.17g)"
"""


@pytest.mark.mpi
@pytest.mark.skipif(NPROC < 2, reason="needs 2 cores")
def test_same_run_on_one_and_two_ranks(tmp_path):
    res = {}
    for np_ in (1, 2):
        d = tmp_path / f"np{np_}"
        d.mkdir()
        write_periodic_data(build_periodic(24, 24), d / "lat.data")
        proc = run_lmp(DECK, d, np_=np_)
        line = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT")][-1]
        res[np_] = np.array(line.split()[1:], dtype=float)
    assert res[1][2] > 0
    assert res[2] == pytest.approx(res[1], rel=1e-9)


def test_bad_noise_input(lmp, tmp_path):
    lattice_deck(lmp, tmp_path)
    with pytest.raises(Exception, match="xi = -1 is out of range; need xi >= 0"):
        lmp.command("fix noise all kelvin/noise -1 100 5")
    with pytest.raises(Exception, match="seed = 0 is out of range; need seed >= 1"):
        lmp.command("fix noise all kelvin/noise 1e-7 100 0")
    with pytest.raises(Exception, match="unknown keyword pink"):
        lmp.command("fix noise all kelvin/noise 1e-7 100 5 pink")
