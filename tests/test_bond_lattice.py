"""kelvin/break in a periodic triangular lattice: stress, energy books, restart, errors."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

from conftest import books, energy_thermo, preamble, sorted_atoms, total_energy
from viscocrack.analysis import theory
from viscocrack.workflows.periodic import build_periodic
from viscocrack.workflows.datafile import write_periodic_data

AREA = theory.area_per_node()  # sqrt(3)/2 a^2


def lattice_deck(lmp, tmp_path, nx=12, ny=12, strain=(0.0, 0.0), eta0=0.0, uth=0.1,
                 style_args="", dt=0.01, newton="on off"):
    data = write_periodic_data(build_periodic(nx, ny, strain=strain), tmp_path / "lat.data")
    lmp.commands_list(preamble("p p p", newton=newton))
    lmp.command(f"read_data {data}")
    lmp.command(f"bond_style kelvin/break {style_args}")
    lmp.command(f"bond_coeff 1 1.0 1.0 {eta0} {uth}")
    lmp.command(f"timestep {dt}")


def test_uniaxial_strain_stress(lmp, tmp_path):
    """sigma = stress/atom / (sqrt(3)/2 a^2): sigma_xx = 1.2990 K eps, sigma_yy = 0.4330 K eps."""
    eps = 1e-4
    lattice_deck(lmp, tmp_path, strain=(eps, 0.0))
    lmp.command("compute s all stress/atom NULL bond")
    lmp.command("dump d all custom 1 /dev/null c_s[1]")
    lmp.command("run 0")
    s = np.array(lmp.numpy.extract_compute("s", 1, 2))
    sxx, syy, sxy = s[:, 0] / AREA, s[:, 1] / AREA, s[:, 3] / AREA
    assert np.allclose(sxx, theory.uniaxial_strain_modulus() * eps, rtol=1e-3, atol=0)
    assert np.allclose(syy, theory.lame_lambda() * eps, rtol=1e-3, atol=0)
    assert np.all(np.abs(sxy) < 1e-3 * eps)
    assert theory.uniaxial_strain_modulus() == pytest.approx(1.2990, abs=1e-4)
    assert theory.lame_lambda() == pytest.approx(0.4330, abs=1e-4)


@pytest.mark.parametrize("virial", ["total", "elastic"])
def test_dashpot_stress_under_strain_rate(lmp, tmp_path, virial):
    """Affine strain rate R: the dashpot part of the stress is eta0 R times the elastic
    moduli (damping matrix = eta0/K stiffness); virial elastic leaves it out of stress/atom.
    Velocities v = R x are affine only away from the periodic x boundary, so the check
    uses atoms whose bonds all lie inside the box."""
    eta0, rate, eps = 0.7, 1e-3, 2e-4
    lattice_deck(lmp, tmp_path, strain=(eps, 0.0), eta0=eta0, style_args=f"virial {virial}")
    lx = lmp.extract_box()[1][0] - lmp.extract_box()[0][0]
    lmp.command(f"velocity all ramp vx 0 {rate * lx} x 0 {lx} sum no units box")
    lmp.command("compute s all stress/atom NULL bond")
    lmp.command("compute kba all kelvin/break/atom")
    lmp.command("dump d all custom 1 /dev/null c_s[1] c_kba[4]")
    lmp.command("run 0")
    x = np.array(lmp.numpy.extract_atom("x"))[: lmp.extract_global("nlocal"), 0]
    inside = (x > 1.5) & (x < lx - 1.5)
    assert inside.sum() > 50
    s = np.array(lmp.numpy.extract_compute("s", 1, 2))[inside] / AREA
    dmp = np.array(lmp.numpy.extract_compute("kba", 1, 2))[inside, 3:6] / AREA
    strain_rate = rate
    assert np.allclose(dmp[:, 0], theory.uniaxial_strain_modulus() * eta0 * strain_rate, rtol=2e-3)
    assert np.allclose(dmp[:, 1], theory.lame_lambda() * eta0 * strain_rate, rtol=2e-3)
    elastic = s[:, 0] - (dmp[:, 0] if virial == "total" else 0.0)
    assert np.allclose(elastic, theory.uniaxial_strain_modulus() * eps, rtol=2e-3)


#: the integrating fixes, by the integrator names of analysis.stability
INTEGRATE = {"verlet": ["fix nve all nve", "fix 2d all enforce2d"],
             "verlet_predict": ["fix nve all nve/2d predict yes"]}


def thermal_lattice(lmp, tmp_path, T, eta0, dt, style_args="", nx=16, ny=16, newton="on off",
                    integrator="verlet"):
    lattice_deck(lmp, tmp_path, nx=nx, ny=ny, eta0=eta0, style_args=style_args, dt=dt,
                 newton=newton)
    lmp.command(f"velocity all create {T} 4928 dist gaussian mom yes rot no loop geom")
    lmp.commands_list(INTEGRATE[integrator])
    energy_thermo(lmp)


def energy_series(lmp, nsteps, every):
    lmp.command("run 0 post no")
    out = [total_energy(lmp)]
    for _ in range(nsteps // every):
        lmp.command(f"run {every} pre no post no")
        out.append(total_energy(lmp))
    return np.array(out)


def test_undamped_energy_error_scales_as_dt_squared(lmp, tmp_path):
    errs = []
    for dt in (0.08, 0.04):
        lmp.command("clear")
        thermal_lattice(lmp, tmp_path, T=1e-3, eta0=0.0, dt=dt, style_args="break off")
        e = energy_series(lmp, int(round(40 / dt)), every=int(round(0.4 / dt)))
        errs.append(np.max(np.abs(e - e[0])) / e[0])
    ratio = errs[0] / errs[1]
    assert 3.4 < ratio < 4.6, (errs, ratio)


def test_damped_energy_books_close(lmp, tmp_path):
    """kinetic + elastic + dissipated is constant to 1e-4 relative (eta0 = 0.5)."""
    thermal_lattice(lmp, tmp_path, T=1e-3, eta0=0.5, dt=0.005, style_args="break off")
    e = energy_series(lmp, 4000, every=100)
    assert books(lmp)[0] > 0.3 * e[0]  # a good part has been dissipated
    assert np.max(np.abs(e - e[0])) / e[0] < 1e-4


def test_breaking_energy_books_close(lmp, tmp_path):
    """... and with breaking, adding the energy carried away by broken bonds."""
    thermal_lattice(lmp, tmp_path, T=0.03, eta0=0.3, dt=0.002)
    e = energy_series(lmp, 5000, every=250)
    d = books(lmp)
    assert d[2] > 20 and d[1] > 0  # bonds did break
    assert np.max(np.abs(e - e[0])) / e[0] < 1e-4


def test_restart_continues_exactly(tmp_path):
    """write_restart at step N, read_restart and run to 2N: positions as the uninterrupted
    run to 1e-12 (the dashpots of the first evaluation see the same half-step velocities)."""
    from viscocrack.workflows import open_lammps

    def start(lmp):
        thermal_lattice(lmp, tmp_path, T=0.02, eta0=1.0, dt=0.01)

    ref = open_lammps()
    start(ref)
    ref.command("run 1000")
    x_ref = sorted_atoms(ref, "x")[:, :2]
    d_ref = books(ref)
    ref.close()

    first = open_lammps()
    start(first)
    first.command("run 500")
    first.command(f"write_restart {tmp_path / 'half.restart'}")
    first.close()

    second = open_lammps()
    second.command(f"read_restart {tmp_path / 'half.restart'}")
    second.command("comm_modify vel yes")
    second.command("fix nve all nve")
    second.command("fix 2d all enforce2d")
    energy_thermo(second)
    second.command("run 500")
    x = sorted_atoms(second, "x")[:, :2]
    d = books(second)
    second.close()
    assert d_ref[2] > 0  # bonds broke, so the breaking state went through the restart too
    box = np.array([16 * np.sqrt(3) / 2, 16.0])
    dx = x - x_ref
    dx -= box * np.round(dx / box)
    assert np.max(np.abs(dx)) < 1e-12
    assert d == pytest.approx(d_ref, rel=1e-10)


def test_two_runs_equal_one(lmp, tmp_path):
    thermal_lattice(lmp, tmp_path, T=0.02, eta0=1.0, dt=0.01)
    lmp.command("run 300")
    lmp.command("run 300")
    x2 = sorted_atoms(lmp, "x")[:, :2]
    lmp.command("clear")
    thermal_lattice(lmp, tmp_path, T=0.02, eta0=1.0, dt=0.01)
    lmp.command("run 600")
    d = sorted_atoms(lmp, "x")[:, :2] - x2
    box = np.array(lmp.extract_box()[1][:2]) - np.array(lmp.extract_box()[0][:2])
    d -= box * np.round(d / box)  # the same atom may sit in another periodic image
    assert np.max(np.abs(d)) < 1e-12


def _step_of_a_crossing_break(tmp_path, after=40, within=100, integrator="verlet"):
    """The first step after ``after`` at which a bond of the substep-yes thermal lattice
    breaks (its weighted last force is in that step's f)."""
    from viscocrack.workflows import open_lammps

    probe = open_lammps()
    thermal_lattice(probe, tmp_path, T=0.02, eta0=1.0, dt=0.01, style_args="substep yes",
                    integrator=integrator)
    probe.command(f"run {after}")
    n0 = books(probe)[2]
    for _ in range(within):
        probe.command("run 1 pre no post no")
        if books(probe)[2] > n0:
            break
    step = probe.extract_global("ntimestep")
    probe.close()
    assert step < after + within
    return step


@pytest.mark.parametrize("integrator", ["verlet", "verlet_predict"])
@pytest.mark.parametrize("split", ["restart", "two runs"])
def test_a_continuation_at_a_crossing_break_step_is_exact(tmp_path, split, integrator):
    """With substep yes a bond that breaks at step N gives that step's f a weighted last
    force, which drives the first half kick of step N+1 too; a run continued at N (from a
    restart written at N, or a second run command) recomputes f(N) without the bond and
    must add that force back (the restart keeps it), and book that step's dashpot heat as
    the run left it: positions as the uninterrupted run to 1e-12 (4e-5 off without the
    force; the resumed crack of test_resume broke one step early).  With predicted
    dashpot velocities the setup gives the dashpots the prediction of step N again (the
    books keep v(N) minus it); without, the positions were 2e-5 off."""
    from viscocrack.workflows import open_lammps

    n = _step_of_a_crossing_break(tmp_path, integrator=integrator)

    def start(lmp):
        thermal_lattice(lmp, tmp_path, T=0.02, eta0=1.0, dt=0.01, style_args="substep yes",
                        integrator=integrator)

    ref = open_lammps()
    start(ref)
    ref.command(f"run {n + 300}")
    x_ref, d_ref = sorted_atoms(ref, "x")[:, :2], books(ref)
    ref.close()

    first = open_lammps()
    start(first)
    first.command(f"run {n}")
    d_at = books(first)
    if split == "two runs":
        second = first
    else:
        first.command(f"write_restart {tmp_path / 'at_break.restart'}")
        first.close()
        second = open_lammps()
        second.command(f"read_restart {tmp_path / 'at_break.restart'}")
        second.command("comm_modify vel yes")
        second.commands_list(INTEGRATE[integrator])
        energy_thermo(second)
    # the books at step N as the run left them (the heat of f(N) still pending 1/4)
    second.command("run 0 post no")
    assert books(second) == pytest.approx(d_at, rel=1e-12)
    second.command("run 300")
    x, d = sorted_atoms(second, "x")[:, :2], books(second)
    second.close()
    assert d_ref[2] > d_at[2] > 0
    box = np.array([16 * np.sqrt(3) / 2, 16.0])
    dx = x - x_ref
    dx -= box * np.round(dx / box)
    assert np.max(np.abs(dx)) < 1e-12
    assert d == pytest.approx(d_ref, rel=1e-10)


# ---- bad input: LAMMPS errors that name the command, the value and the range ----------

BAD_COEFFS = [
    ("1 1.0 1.0 0.5", "takes 4 values after the type (K r0 eta0 u_th), got 3"),
    ("1 1.0 1.0 0.5 0.1 7", "got 5"),
    ("1 0 1.0 0.5 0.1", "K = 0 is out of range; need K > 0"),
    ("1 -2 1.0 0.5 0.1", "K = -2 is out of range; need K > 0"),
    ("1 1.0 0 0.5 0.1", "r0 = 0 is out of range; need r0 > 0"),
    ("1 1.0 1.0 -0.1 0.1", "eta0 = -0.1 is out of range; need eta0 >= 0"),
    ("1 1.0 1.0 0.5 -0.1", "u_th = -0.1 is out of range; need 0 <= u_th < inf"),
    ("1 1.0 1.0 0.5 abc", "Expected floating point parameter instead of 'abc'"),
    ("3 1.0 1.0 0.5 0.1", "Numeric index 3 is out of bounds (1-1)"),
]


@pytest.mark.parametrize("coeffs,message", BAD_COEFFS, ids=[m for _, m in BAD_COEFFS])
def test_bad_bond_coeff(lmp, tmp_path, coeffs, message):
    lattice_deck(lmp, tmp_path)
    with pytest.raises(Exception, match="bond_coeff|Bond coeff|bond coefficients|Numeric index|Expected") as err:
        lmp.command(f"bond_coeff {coeffs}")
    assert message in str(err.value)


@pytest.mark.parametrize("args,message", [
    ("foo", "unknown keyword foo; allowed keywords are break, virial, substep and simd"),
    ("break sometimes", "break = sometimes is not allowed; use both, tension or off"),
    ("virial partial", "virial = partial is not allowed; use total or elastic"),
    ("break", "keyword break needs a value"),
    ("substep maybe", "substep = maybe is not allowed; use yes or no"),
    ("break both substep", "keyword substep needs a value: yes or no"),
    ("simd avx", "simd = avx is not allowed; use yes or no"),
])
def test_bad_bond_style_keywords(lmp, tmp_path, args, message):
    lattice_deck(lmp, tmp_path)
    with pytest.raises(Exception) as err:
        lmp.command(f"bond_style kelvin/break {args}")
    assert message in str(err.value)


def test_missing_ghost_velocities(lmp, tmp_path):
    lattice_deck(lmp, tmp_path)
    lmp.command("comm_modify vel no")
    lmp.command("fix nve all nve")
    with pytest.raises(Exception) as err:
        lmp.command("run 1")
    assert "add 'comm_modify vel yes'" in str(err.value)


def test_needs_atom_style_bond(lmp):
    lmp.command("units lj")
    lmp.command("atom_style atomic")
    lmp.command("region b block 0 1 0 1 -0.5 0.5")
    lmp.command("create_box 1 b")
    with pytest.raises(Exception) as err:
        lmp.command("bond_style kelvin/break")
    assert "Bond_style command when no bonds allowed" in str(err.value)


@pytest.mark.parametrize("newton", ["on off", "on on"])
def test_per_atom_books_sum_to_the_totals(lmp, tmp_path, newton):
    """Heat map, broken-bond energy and broken counts per atom add up to the global books."""
    thermal_lattice(lmp, tmp_path, T=0.03, eta0=0.3, dt=0.002, newton=newton)
    lmp.command("compute kba all kelvin/break/atom")
    lmp.command("dump d all custom 500 /dev/null c_kba[1]")
    lmp.command("run 1000")
    per_atom = np.array(lmp.numpy.extract_compute("kba", 1, 2))[:, :3]
    d = books(lmp)
    assert d[2] > 10
    assert per_atom[:, 0].sum() == pytest.approx(d[0], rel=1e-12)
    assert per_atom[:, 1].sum() == pytest.approx(d[1], rel=1e-12)
    assert per_atom[:, 2].sum() == pytest.approx(2 * d[2], rel=1e-12)  # both atoms count a bond


# ---- the packed bond kernel: the AVX2 build and the generic one give the same bits ------

def _cpu_has_avx2() -> bool:
    try:
        return " avx2" in pathlib.Path("/proc/cpuinfo").read_text()
    except OSError:
        return False


FCC_3D = """
units lj
dimension 3
atom_style bond
boundary p p p
newton {newton}
comm_modify vel yes
atom_modify map array
lattice fcc 1.4142136
region box block 0 5 0 5 0 5
create_box 1 box bond/types 1 extra/bond/per/atom 12 extra/special/per/atom 12
create_atoms 1 box
mass 1 1.0
bond_style kelvin/break {style}
bond_coeff 1 1.0 1.0 0.3 0.1
pair_style zero 1.5
pair_coeff * *
special_bonds lj/coul 0.0 1.0 1.0
create_bonds many all all 1 0.99 1.01
pair_style none
special_bonds lj/coul 1.0 1.0 1.0
velocity all create 0.03 4928 dist gaussian mom yes rot no loop geom
fix nve all nve
timestep 0.002
"""


def _kernel_run(tmp_path, simd, newton, dim):
    from viscocrack.workflows import open_lammps

    log = tmp_path / f"log.{dim}d.{newton.replace(' ', '')}.{simd}"
    lmp = open_lammps(log=log)
    if dim == 2:
        thermal_lattice(lmp, tmp_path, T=0.03, eta0=0.3, dt=0.002, style_args=f"simd {simd}",
                        newton=newton)
    else:
        lmp.commands_string(FCC_3D.format(newton=newton, style=f"simd {simd}"))
        energy_thermo(lmp)
    lmp.command("run 1500")
    out = sorted_atoms(lmp, "x"), sorted_atoms(lmp, "v"), books(lmp)
    lmp.close()
    return out, log.read_text()


@pytest.mark.parametrize("dim,newton", [(2, "on off"), (2, "on on"), (3, "on off")])
def test_packed_kernel_gives_the_generic_bits(tmp_path, dim, newton):
    """simd yes (AVX2 lanes where the CPU has them) and simd no (the generic build) give
    bit-identical positions, velocities and books through a run in which bonds break.
    The AVX2 build has no FMA, whose rounding would differ."""
    (x1, v1, d1), log1 = _kernel_run(tmp_path, "yes", newton, dim)
    (x0, v0, d0), log0 = _kernel_run(tmp_path, "no", newton, dim)
    assert "generic bond kernel" in log0
    if not _cpu_has_avx2():
        pytest.skip("this CPU has no AVX2: both runs used the generic kernel")
    assert "avx2 bond kernel" in log1
    assert d1[2] > 10  # bonds broke, so the break path ran in both
    assert np.array_equal(x1, x0)
    assert np.array_equal(v1, v0)
    assert np.array_equal(d1, d0)
