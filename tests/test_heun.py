"""fix heun (the paper's integrator) and the stability limits of both integrators,
measured in LAMMPS against the amplification-matrix theory of analysis.stability."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import books, energy_thermo, sorted_atoms, total_energy
from test_bond_lattice import energy_series, lattice_deck
from test_bond_two_atoms import exact_damped, setup_two
from viscocrack.analysis import stability


def two_atom_history(lmp, nsteps, every):
    lmp.command("fix int all heun")
    lmp.command("run 0 post no")
    out = []
    for _ in range(nsteps // every + 1):
        x = lmp.numpy.extract_atom("x")
        v = lmp.numpy.extract_atom("v")
        out.append((x[1, 0] - x[0, 0] - 1.0, v[1, 0] - v[0, 0]))
        lmp.command(f"run {every} pre no post no")
    return np.array(out)


def test_heun_undamped_energy_grows_at_predicted_rate(lmp, tmp_path):
    """eta0 = 0: each step multiplies the oscillator energy by 1 + (w dt)^4/4 exactly."""
    K, dt, A = 1.0, 0.05, 0.01
    setup_two(lmp, tmp_path, 1.0 + A, K, 0.0, dt=dt)
    h = two_atom_history(lmp, 2000, 500)
    w = np.sqrt(2 * K)  # relative coordinate: reduced mass 1/2
    energy = 0.5 * K * h[:, 0] ** 2 + 0.25 * h[:, 1] ** 2
    steps = np.arange(len(h)) * 500
    predicted = energy[0] * stability.energy_growth_per_step_heun(w, dt) ** steps
    assert stability.energy_growth_per_step_heun(w, dt) == pytest.approx(1 + (w * dt) ** 4 / 4, rel=1e-12)
    assert energy[-1] / energy[0] > 1.0 + 1e-4  # it does grow
    assert np.allclose(energy, predicted, rtol=1e-9)


@pytest.mark.parametrize("eta0", [0.3, 3.0], ids=["underdamped", "overdamped"])
def test_heun_damped_oscillator(lmp, tmp_path, eta0):
    K, A, dt = 1.0, 0.05, 2e-3
    setup_two(lmp, tmp_path, 1.0 + A, K, eta0, dt=dt)
    h = two_atom_history(lmp, 6000, 50)
    t = np.arange(len(h)) * 50 * dt
    assert np.max(np.abs(h[:, 0] - exact_damped(t, A, K, eta0))) / A < 1e-4
    energy_thermo(lmp)
    lmp.command("run 0 post no")
    assert total_energy(lmp) == pytest.approx(0.5 * K * A * A, rel=1e-4)


def thermal(lmp, tmp_path, integrator, eta0, dt, T=1e-4, style="break off"):
    lattice_deck(lmp, tmp_path, nx=12, ny=12, eta0=eta0, style_args=style, dt=dt)
    lmp.command(f"velocity all create {T} 87287 dist gaussian mom yes rot no loop geom")
    lmp.command("fix int all heun" if integrator == "heun" else "fix int all nve")
    lmp.command("fix 2d all enforce2d")
    energy_thermo(lmp)


@pytest.mark.parametrize("integrator", ["verlet", "heun"])
@pytest.mark.parametrize("eta0", [0.5, 2.0])
def test_stable_below_unstable_above_dt_crit(lmp, tmp_path, integrator, eta0):
    """At 0.9 dt_crit a thermal lattice decays; at 1.1 dt_crit its energy grows per step
    by rho^2, rho the spectral radius of the amplification matrix (within 3 %)."""
    dtc = stability.dt_crit_closed_form(integrator, eta0)
    for f in (0.9, 1.1):
        lmp.command("clear")
        # tiny thermal noise, so 1e30 of growth leaves the bonds far from breaking; the
        # fastest mode then dominates the late growth
        # (stable runs start higher, above the round-off floor of positions ~ 1)
        thermal(lmp, tmp_path, integrator, eta0, f * dtc, T=1e-40 if f > 1 else 1e-14)
        lmp.command("thermo 1")
        lmp.command("run 0 post no")
        ke = [lmp.get_thermo("ke") + lmp.get_thermo("ebond")]
        while len(ke) < 600 and ke[-1] < 1e30 * ke[0]:
            lmp.command("run 1 pre no post no")
            ke.append(lmp.get_thermo("ke") + lmp.get_thermo("ebond"))
        rho = stability.max_spectral_radius(integrator, f * dtc, eta0)
        if f < 1:
            assert rho <= 1 + 1e-9 and ke[-1] < ke[0]
        else:
            late = np.log(ke[len(ke) // 2:])
            growth = np.exp(np.polyfit(np.arange(len(late)), late, 1)[0])
            assert rho > 1 and ke[-1] > 1e6 * ke[0]
            assert growth == pytest.approx(rho ** 2, rel=0.03)


def test_heun_energy_books_close_with_breaking(lmp, tmp_path):
    thermal(lmp, tmp_path, "heun", 0.3, 0.002, T=0.03, style="")
    e = energy_series(lmp, 4000, every=400)
    assert books(lmp)[2] > 10
    assert np.max(np.abs(e - e[0])) / e[0] < 1e-4


def test_heun_two_runs_equal_one(lmp, tmp_path):
    thermal(lmp, tmp_path, "heun", 1.0, 0.02, T=0.02, style="")
    lmp.command("run 200")
    lmp.command("run 200")
    x2 = sorted_atoms(lmp, "x")[:, :2]
    lmp.command("clear")
    thermal(lmp, tmp_path, "heun", 1.0, 0.02, T=0.02, style="")
    lmp.command("run 400")
    d = sorted_atoms(lmp, "x")[:, :2] - x2
    box = np.array(lmp.extract_box()[1][:2]) - np.array(lmp.extract_box()[0][:2])
    d -= box * np.round(d / box)
    assert np.max(np.abs(d)) < 1e-12


def test_heun_refuses_a_second_integrator(lmp, tmp_path):
    lattice_deck(lmp, tmp_path)
    lmp.command("fix a all nve")
    lmp.command("fix b all heun")
    with pytest.raises(Exception, match="also integrates atoms; fix heun must be the only integrator"):
        lmp.command("run 1")


def test_forces_of_other_fixes_enter_both_evaluations(lmp, tmp_path):
    """fix addforce on a free pair: the impulse over n steps is n dt F under Heun too."""
    setup_two(lmp, tmp_path, 1.0, 1.0, 0.0, dt=0.1)
    lmp.command("fix int all heun")
    lmp.command("fix push all addforce 0.0 1.0 0.0")
    lmp.command("run 10")
    v = lmp.numpy.extract_atom("v")[:2, 1]
    assert np.allclose(v, 10 * 0.1 * 1.0, rtol=1e-12)
    lmp.command("run 10")
    assert np.allclose(lmp.numpy.extract_atom("v")[:2, 1], 2.0, rtol=1e-12)


def test_heun_with_noise_continues_exactly(lmp, tmp_path):
    thermal(lmp, tmp_path, "heun", 1.0, 0.02, T=0.0, style="")
    lmp.command("fix noise all kelvin/noise 1e-4 100 5 step")
    lmp.command("run 100")
    lmp.command("run 100")
    x2 = sorted_atoms(lmp, "x")[:, :2]
    lmp.command("clear")
    thermal(lmp, tmp_path, "heun", 1.0, 0.02, T=0.0, style="")
    lmp.command("fix noise all kelvin/noise 1e-4 100 5 step")
    lmp.command("run 200")
    d = sorted_atoms(lmp, "x")[:, :2] - x2
    box = np.array(lmp.extract_box()[1][:2]) - np.array(lmp.extract_box()[0][:2])
    d -= box * np.round(d / box)
    assert np.max(np.abs(d)) < 1e-12


def test_nve_2d_is_nve_plus_enforce2d_bit_for_bit(lmp, tmp_path):
    runs = []
    for fixes in (["fix int all nve", "fix 2d all enforce2d"], ["fix int all nve/2d"]):
        lmp.command("clear")
        lattice_deck(lmp, tmp_path, nx=12, ny=12, eta0=0.5, dt=0.01, style_args="")
        lmp.command("velocity all create 0.03 4928 dist gaussian mom yes rot no loop geom")
        lmp.commands_list(fixes)
        energy_thermo(lmp)
        lmp.command("run 2000")
        runs.append((sorted_atoms(lmp, "x"), books(lmp)))
    assert runs[0][1][2] > 10  # bonds broke
    assert np.array_equal(runs[0][0], runs[1][0])
    assert np.array_equal(runs[0][1], runs[1][1])
