"""fix kelvin/break/seed with substep yes: a bond is cut at the time the front passes it.

Two atoms, one stretched bond across the cut line; the front passes the bond's midpoint at
tau_b. The bond pulls atom 1 with a nearly constant force F until then, so its momentum
afterwards is F tau_b whatever the phase of tau_b within a step. Cut at the first step
after tau_b (substep no) it is F (t_n - dt/2), off by up to dt/2 of impulse.
"""

from __future__ import annotations

import numpy as np
import pytest

from conftest import books, energy_thermo, total_energy
from test_bond_two_atoms import setup_two
from viscocrack.workflows import open_lammps

K, STRETCH, DT, SPEED = 1.0, 0.1, 0.01, 1.0
F = K * STRETCH
INTEGRATE = {"verlet": "fix nve all nve/2d", "verlet_predict": "fix nve all nve/2d predict yes"}


def momentum_after_cut(lmp, tmp_path, tau_b, integrator, seed_substep, bond_substep="yes",
                       eta0=0.0, split=False):
    """Atom 1's x velocity 10 steps after the front passes the midpoint at tau_b, and the
    change of the total energy (books included) over the run."""
    setup_two(lmp, tmp_path, 1.0 + STRETCH, K, eta0, uth=10.0,
              style_args=f"substep {bond_substep}", dt=DT)
    lmp.command(INTEGRATE[integrator])
    energy_thermo(lmp)
    # the line x = midpoint; the front starts tau_b * SPEED below the midpoint (y = 0)
    lmp.command(f"fix seed all kelvin/break/seed y {0.5 * (1.0 + STRETCH)} {-tau_b * SPEED} "
                f"{SPEED} release 0 substep {seed_substep}")
    lmp.command("run 0")
    e0 = total_energy(lmp)
    steps = int(tau_b / DT) + 10
    if split:    # a run that ends at the step of the cut, and its continuation
        lmp.command(f"run {int(tau_b / DT) + 1}")
        lmp.command(f"run {steps - int(tau_b / DT) - 1}")
    else:
        lmp.command(f"run {steps}")
    assert books(lmp)[2] == 1    # the bond was cut
    v = lmp.numpy.extract_atom("v")
    return float(v[0, 0]), float(v[1, 0]), total_energy(lmp) - e0


PHASES = (0.1, 0.3, 0.5, 0.7, 0.9)


@pytest.fixture
def lmp_factory():
    """Fresh in-process LAMMPS instances, all closed after the test."""
    made = []

    def make():
        made.append(open_lammps())
        return made[-1]

    yield make
    for handle in made:
        handle.close()


@pytest.mark.parametrize("integrator", sorted(INTEGRATE))
def test_cut_at_its_time(lmp_factory, tmp_path, integrator):
    """substep yes: momentum F tau_b to 1 % of one step's impulse F dt at every phase;
    substep no: the step's rounding, up to dt/2 of impulse (the test can tell them apart)."""
    errs = {}
    for seed_substep in ("yes", "no"):
        out = []
        for f in PHASES:
            tau_b = (2 + f) * DT
            v1, v2, de = momentum_after_cut(lmp_factory(), tmp_path, tau_b, integrator,
                                            seed_substep)
            assert v1 + v2 == pytest.approx(0.0, abs=1e-14)    # momentum is conserved
            out.append((v1 - F * tau_b) / (F * DT))
            if seed_substep == "yes":
                # the books take what the spring held at the cut, U at tau_b: what is
                # left is velocity Verlet's own error for a force switched off within a
                # step, (F dt)^2/4 (m = 1) at most (at mid-step, as cut at the step)
                assert abs(de) <= 1.01 * (F * DT) ** 2 / 4, (f, de)
        errs[seed_substep] = np.array(out)
    assert np.max(np.abs(errs["yes"])) < 0.01, errs["yes"]
    assert np.max(np.abs(errs["no"])) > 0.3, errs["no"]
    # rounded to the step, the error runs through a whole step's impulse as the phase does
    assert np.ptp(errs["no"]) > 0.7


@pytest.mark.parametrize("integrator", sorted(INTEGRATE))
def test_run_ends_at_the_cut(lmp_factory, tmp_path, integrator):
    """A run that ends at the step of a timed cut, continued by another: the same as one
    run (the bond's weighted last force drives the next step's first half kick too)."""
    one = momentum_after_cut(lmp_factory(), tmp_path, 2.4 * DT, integrator, "yes", eta0=1.0)
    two = momentum_after_cut(lmp_factory(), tmp_path, 2.4 * DT, integrator, "yes", eta0=1.0,
                             split=True)
    assert two[0] == pytest.approx(one[0], rel=1e-12, abs=1e-16)
    assert two[2] == pytest.approx(one[2], rel=1e-9, abs=1e-15)


def test_substep_needs_the_bond_styles_substep(lmp_factory, tmp_path):
    """With the bond style's substep off, substep yes of the seed cuts at the step, as
    without it: the weight of a crossing belongs to the bond style's breaking rule."""
    a = momentum_after_cut(lmp_factory(), tmp_path, 2.3 * DT, "verlet", "yes", bond_substep="no")
    b = momentum_after_cut(lmp_factory(), tmp_path, 2.3 * DT, "verlet", "no", bond_substep="no")
    assert a[:2] == b[:2]


def test_dashpot_books_with_a_timed_cut(lmp_factory, tmp_path):
    """A damped bond (eta0 = 1) cut within a step: the books close (kinetic + spring +
    dissipated + carried away stays the same) to the undamped bound, within 20 %."""
    for integrator in sorted(INTEGRATE):
        _, _, de = momentum_after_cut(lmp_factory(), tmp_path, 2.4 * DT, integrator, "yes",
                                      eta0=1.0)
        assert abs(de) <= 1.2 * (F * DT) ** 2 / 4, (integrator, de)


def test_bad_keyword_value(lmp, tmp_path):
    setup_two(lmp, tmp_path, 1.1, K, 0.0, uth=10.0)
    with pytest.raises(Exception, match="substep = maybe is not allowed; use yes or no"):
        lmp.command("fix seed all kelvin/break/seed y 0.55 -0.1 1.0 substep maybe")


@pytest.mark.parametrize("kw", [{"substep": False}, {"integrator": "heun"}])
def test_crack_params_refuse_a_timed_cut_that_would_not_be_one(kw):
    from viscocrack.workflows.params import CrackParams

    CrackParams(seed_substep=True)
    with pytest.raises(ValueError, match="seed_substep = True is out of range.*needs substep"):
        CrackParams(seed_substep=True, **kw)


def _pairs_data(n, dy, x2):
    atoms = [f"{2 * k + 1} 1 1 0.0 {k * dy!r} 0.0\n{2 * k + 2} 1 1 {x2!r} {k * dy!r} 0.0"
             for k in range(n)]
    bonds = [f"{k + 1} 1 {2 * k + 1} {2 * k + 2}" for k in range(n)]
    return (f"pairs of atoms across x = {x2 / 2}\n\n{2 * n} atoms\n1 atom types\n{n} bonds\n"
            f"1 bond types\n\n-10 10 xlo xhi\n-1 {n * dy + 1!r} ylo yhi\n-0.5 0.5 zlo zhi\n\n"
            "Masses\n\n1 1.0\n\nAtoms # bond\n\n" + "\n".join(atoms) + "\n\nBonds\n\n"
            + "\n".join(bonds) + "\n")


@pytest.mark.parametrize("newton", ["on", "off"])
def test_many_cuts_per_step_across_blocks(lmp, tmp_path, newton):
    """200 stretched pairs along the cut line, 30 cuts a step: the bond loop takes the
    queued cuts in blocks of 32 bonds, each at its own time (every pair's momentum is
    that of the exact oscillation until tau_b, to 1e-3 of a step's impulse), whatever
    the block boundaries."""
    from conftest import preamble

    n, dy, speed = 200, 0.013, 30.0
    x2 = 1.0 + STRETCH
    (tmp_path / "pairs.data").write_text(_pairs_data(n, dy, x2))
    lmp.commands_list(preamble("f f p", newton=f"on {newton}"))
    lmp.command(f"read_data {tmp_path / 'pairs.data'}")
    lmp.command("bond_style kelvin/break substep yes")
    lmp.command(f"bond_coeff 1 {K} 1.0 0.0 10.0")
    lmp.command(f"timestep {DT}")
    lmp.command("fix nve all nve/2d")
    energy_thermo(lmp)
    start = -0.37 * DT * speed    # the first cut at 0.37 of step 1
    lmp.command(f"fix seed all kelvin/break/seed y {x2 / 2} {start} {speed} release 0 substep yes")
    lmp.command(f"run {int((n * dy - start) / speed / DT) + 5}")
    assert books(lmp)[2] == n
    ids = lmp.numpy.extract_atom("id")
    v = lmp.numpy.extract_atom("v")[np.argsort(ids)]
    tau = (np.arange(n) * dy - start) / speed
    # the pair's stretch oscillates as STRETCH cos(w t), w^2 = 2K/m, until its cut
    w = np.sqrt(2 * K)
    err = (v[0::2, 0] - 0.5 * STRETCH * w * np.sin(w * tau)) / (F * DT)
    assert np.max(np.abs(err)) < 1e-3, err
    assert np.allclose(v[0::2, 0], -v[1::2, 0], rtol=0, atol=1e-15)


def _flung_apart(lmp, tmp_path, uth, cut_at=None):
    """Two atoms flung apart (stretch rate 2V) from a stretch of 0.1; the bond breaks by
    its threshold uth, and with cut_at the seed also cuts it at that time."""
    V = 0.05
    setup_two(lmp, tmp_path, 1.0 + STRETCH, K, 0.0, uth=uth, style_args="substep yes", dt=DT)
    lmp.commands_list(["group a1 id 1", "group a2 id 2", f"velocity a1 set {-V} 0 0",
                       f"velocity a2 set {V} 0 0", "fix nve all nve/2d"])
    energy_thermo(lmp)
    if cut_at is not None:
        lmp.command(f"fix seed all kelvin/break/seed y {0.5 * (1.0 + STRETCH)} "
                    f"{-cut_at * SPEED} {SPEED} release 0 substep yes")
    lmp.command("run 10")
    assert books(lmp)[2] == 1
    return float(lmp.numpy.extract_atom("v")[0, 0])


def test_a_bond_breaks_at_the_earlier_of_its_cut_and_its_crossing(lmp_factory, tmp_path):
    """Threshold crossed at about 2.3 dt, cut scheduled at 2.8 dt (the same step): the
    bond breaks at the crossing, as without the seed; cut at 2.8 dt alone it would act
    half a step longer."""
    uth = STRETCH + 0.1 * 2.3 * DT        # the stretch grows at about 2V = 0.1
    threshold = _flung_apart(lmp_factory(), tmp_path, uth)
    both = _flung_apart(lmp_factory(), tmp_path, uth, cut_at=2.8 * DT)
    cut = _flung_apart(lmp_factory(), tmp_path, 10.0, cut_at=2.8 * DT)
    assert both == threshold
    assert abs(cut - threshold) > 0.3 * F * DT
    # and a cut before the crossing wins
    early = _flung_apart(lmp_factory(), tmp_path, uth, cut_at=2.1 * DT)
    assert early == _flung_apart(lmp_factory(), tmp_path, 10.0, cut_at=2.1 * DT)
