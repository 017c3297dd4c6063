"""fix nve/2d predict yes: velocity Verlet whose dashpots see the velocity predicted at
the end of the step, v(n+1/2) + dt/2 f(n)/m, instead of v(n+1/2).  Measured in LAMMPS
against the recurrence of analysis.stability, the exact damped oscillator (second order
where plain Verlet is first), the energy books (whose predicted-Verlet rule is exact for a
mode that decays from rest) and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import books, energy_thermo, total_energy
from test_bond_lattice import energy_series, thermal_lattice
from test_bond_two_atoms import exact_damped, setup_two
from viscocrack.analysis import stability

K, A = 1.0, 0.05
W = np.sqrt(2 * K)      # the relative coordinate of two unit masses: reduced mass 1/2


def two_atom_history(lmp, tmp_path, eta0, dt, nsteps, fix="nve/2d predict yes", every=1):
    """Separation - 1 of two atoms released at rest from 1 + A, every ``every`` steps."""
    setup_two(lmp, tmp_path, 1.0 + A, K, eta0, uth=0.5, dt=dt)
    lmp.command(f"fix int all {fix}")
    lmp.command("run 0 post no")
    out = []
    for _ in range(nsteps // every + 1):
        x = lmp.numpy.extract_atom("x")
        out.append(x[1, 0] - x[0, 0] - 1.0)
        lmp.command(f"run {every} pre no post no")
    return np.array(out)


@pytest.mark.parametrize("eta0", [0.3, 3.0], ids=["underdamped", "overdamped"])
def test_two_atoms_follow_the_predicted_recurrence(lmp, tmp_path, eta0):
    """The separation is the mode recurrence of stability.integrate_mode('verlet_predict')
    to 1e-12 of the amplitude (plain Verlet's is 1e-3 away at this dt)."""
    dt, n = 0.05, 400
    u = two_atom_history(lmp, tmp_path, eta0, dt, n)
    y0 = [A, 0.0, -W * W * A]     # (x, v, f) with unit modal mass, at rest
    ref = stability.integrate_mode("verlet_predict", W, dt, eta0, y0, n)[:, 0]
    plain = stability.integrate_mode("verlet", W, dt, eta0, y0, n)[:, 0]
    assert np.max(np.abs(u - ref)) < 1e-12 * A
    assert np.max(np.abs(plain - ref)) > 1e-4 * A


def test_second_order_in_dt_where_plain_verlet_is_first(tmp_path):
    """Largest error against the exact damped oscillator over 20 time units, halving dt:
    the error falls 4 times with the prediction (3.2e-3, 7.9e-4, 1.9e-4 of A at dt = 0.1,
    0.05, 0.025) and 2 times without it (2.8e-2, 1.3e-2, 6.6e-3)."""
    from viscocrack.workflows import open_lammps

    eta0, T = 0.3, 20.0
    errs = {}
    for fix in ("nve/2d predict yes", "nve/2d"):
        errs[fix] = []
        for dt in (0.1, 0.05, 0.025):
            lmp = open_lammps()
            u = two_atom_history(lmp, tmp_path, eta0, dt, int(round(T / dt)), fix=fix)
            lmp.close()
            t = np.arange(len(u)) * dt
            errs[fix].append(np.max(np.abs(u - exact_damped(t, A, K, eta0))) / A)
    pred, plain = np.array(errs["nve/2d predict yes"]), np.array(errs["nve/2d"])
    assert np.all(pred[:-1] / pred[1:] > 3.5) and np.all(pred[:-1] / pred[1:] < 4.5)
    assert np.all(plain[:-1] / plain[1:] > 1.7) and np.all(plain[:-1] / plain[1:] < 2.3)
    assert pred[1] < 0.1 * plain[1]


def test_books_of_a_mode_decaying_from_rest(tmp_path):
    """Released at rest and left to decay, all the energy goes into the books: to 2e-5 at
    dt = 0.1 and 1e-6 at dt = 0.05 with the predicted-Verlet rule (measured 1.4e-5 and
    8.2e-7; booking dt eta0 (n.du)^2, the rule of plain Verlet, leaves 5.4e-3 and 1.3e-3)."""
    from viscocrack.workflows import open_lammps

    res = []
    for dt in (0.1, 0.05):
        lmp = open_lammps()
        setup_two(lmp, tmp_path, 1.0 + A, K, 0.5, uth=0.5, dt=dt)
        lmp.command("fix int all nve/2d predict yes")
        energy_thermo(lmp)
        lmp.command("run 0 post no")
        e0 = total_energy(lmp)
        lmp.command(f"run {int(round(30 / dt))} post no")
        assert lmp.get_thermo("ke") + lmp.get_thermo("ebond") < 1e-9 * e0    # at rest
        res.append(abs(total_energy(lmp) - e0) / e0)
        lmp.close()
    assert res[0] < 2e-5 and res[1] < 1e-6
    assert res[0] / res[1] > 10


def test_books_of_a_hot_breaking_lattice_close_at_second_order(tmp_path):
    """A thermal lattice in which bonds break at their crossing: the largest excursion of
    ke + ebond + the books, at dt and dt/2, falling as dt^2 and at dt/2 as small as with
    plain Verlet (measured: 4.8e-4 and 1.1e-4 at dt = 0.02 and 0.01, against 2.9e-4 and
    1.1e-4)."""
    from viscocrack.workflows import open_lammps

    res = {}
    for integrator in ("verlet_predict", "verlet"):
        res[integrator] = []
        for dt in (0.02, 0.01):
            lmp = open_lammps()
            thermal_lattice(lmp, tmp_path, T=0.03, eta0=0.5, dt=dt, style_args="substep yes",
                            nx=12, ny=12, integrator=integrator)
            e = energy_series(lmp, int(round(40 / dt)), every=int(round(0.4 / dt)))
            assert books(lmp)[2] > 100
            res[integrator].append(np.max(np.abs(e - e[0])) / e[0])
            lmp.close()
    p, v = res["verlet_predict"], res["verlet"]
    assert p[0] / p[1] > 3.0
    assert p[1] < 1.5 * v[1] and p[1] < 5e-4


def test_a_run_started_with_thermal_velocities_books_its_first_step(tmp_path):
    """A lattice started hot, no breaks, eta0 = 1, dt = 0.1: the stiff modes die within a
    few steps, and what the books miss of them stays.  The first step after a fresh setup
    books the setup's velocities v(0) = u - 2 dd: 1.4e-2 of the energy, near plain
    Verlet's 7.8e-3 (5.2e-2 without the term)."""
    from viscocrack.workflows import open_lammps

    res = {}
    for integrator in ("verlet_predict", "verlet"):
        lmp = open_lammps()
        thermal_lattice(lmp, tmp_path, T=1e-3, eta0=1.0, dt=0.1, style_args="break off",
                        nx=12, ny=12, integrator=integrator)
        e = energy_series(lmp, 80, every=4)
        res[integrator] = np.max(np.abs(e - e[0])) / e[0]
        lmp.close()
    assert res["verlet_predict"] < 2.5 * res["verlet"] and res["verlet_predict"] < 2.5e-2


def test_two_runs_equal_one(lmp, tmp_path):
    """A second run command continues the predictions: the same positions to 1e-12."""
    thermal_lattice(lmp, tmp_path, T=0.02, eta0=1.0, dt=0.02, style_args="substep yes",
                    integrator="verlet_predict")
    lmp.command("run 150")
    lmp.command("run 150")
    x2 = np.array(lmp.numpy.extract_atom("x"))[:, :2]
    tags = np.array(lmp.numpy.extract_atom("id"))
    x2 = x2[np.argsort(tags)]
    lmp.command("clear")
    thermal_lattice(lmp, tmp_path, T=0.02, eta0=1.0, dt=0.02, style_args="substep yes",
                    integrator="verlet_predict")
    lmp.command("run 300")
    assert books(lmp)[2] > 0
    x = np.array(lmp.numpy.extract_atom("x"))[:, :2][np.argsort(np.array(lmp.numpy.extract_atom("id")))]
    box = np.array(lmp.extract_box()[1][:2]) - np.array(lmp.extract_box()[0][:2])
    d = x - x2
    d -= box * np.round(d / box)
    assert np.max(np.abs(d)) < 1e-12


def test_the_prediction_changes_the_trajectory_not_plain_verlet(lmp, tmp_path):
    """predict no is fix nve/2d as before, bit for bit; predict yes is another trajectory."""
    runs = {}
    for fix in ("nve/2d", "nve/2d predict no", "nve/2d predict yes"):
        lmp.command("clear")
        thermal_lattice(lmp, tmp_path, T=0.02, eta0=0.5, dt=0.02, nx=12, ny=12,
                        integrator="verlet")
        lmp.command("unfix nve")
        lmp.command("unfix 2d")
        lmp.command(f"fix int all {fix}")
        lmp.command("run 200")
        runs[fix] = np.array(lmp.numpy.extract_atom("x"))[:, :2].copy()
    assert np.array_equal(runs["nve/2d"], runs["nve/2d predict no"])
    assert np.max(np.abs(runs["nve/2d"] - runs["nve/2d predict yes"])) > 1e-8


@pytest.mark.parametrize("args,message", [
    ("predict", "keyword predict needs a value: yes or no"),
    ("predict maybe", "predict = maybe is not allowed; use yes or no"),
    ("predict yes speed 2", "unknown keyword speed (allowed: predict yes|no)"),
])
def test_bad_keywords_are_named(lmp, tmp_path, args, message):
    setup_two(lmp, tmp_path, 1.0 + A, K, 0.5)
    with pytest.raises(Exception, match=message.replace("(", r"\(").replace(")", r"\)")
                       .replace("|", r"\|")):
        lmp.command(f"fix int all nve/2d {args}")


def test_deck_guards_the_predicted_stability_limit(tmp_path):
    """The crack deck refuses a dt that plain Verlet would take: the predicted scheme's
    limit is plain Verlet's at twice the damping, 0.1602 at eta0 = 1 (0.2910 plain)."""
    import subprocess

    from viscocrack.workflows import launch
    from viscocrack.workflows.deck import deck_path

    for eta0 in (0.0, 0.5, 1.0, 4.0):
        assert stability.dt_crit_closed_form("verlet_predict", eta0) == pytest.approx(
            stability.dt_crit_closed_form("verlet", 2 * eta0), rel=1e-14)
    proc = subprocess.run([launch.lmp_executable(), "-in", str(deck_path("in.crack.lmp")),
                           "-var", "dt", "0.2", "-var", "integrator", "verlet_predict",
                           "-log", "none"], cwd=tmp_path, capture_output=True, text=True,
                          env=launch.lammps_environment())
    assert proc.returncode != 0
    assert ("ERROR: dt = 0.2 exceeds the verlet_predict stability limit dt_crit = 0.1602"
            in proc.stdout)


@pytest.mark.parametrize("fixes,message", [
    (["fix a all nve/2d predict yes", "fix b all nve/2d"],
     "fix b is a second fix nve/2d; with predict yes it must be the only one"),
    (["fix a all nve/2d predict yes", "group one id 1", "fix m one move linear 0.1 0 0"],
     r"fix m \(move\) integrates atoms and is defined after it; define it before"),
])
def test_a_prediction_that_would_be_stale_is_refused(lmp, tmp_path, fixes, message):
    """Atoms outside the group keep, in the prediction, the velocity they have when fix
    nve/2d runs: a later integrating fix would leave theirs a step behind, so it is an
    error at the run; before it, it is not."""
    setup_two(lmp, tmp_path, 1.0 + A, K, 0.5)
    lmp.commands_list(fixes)
    with pytest.raises(Exception, match=message):
        lmp.command("run 1")


def test_a_moving_fix_defined_before_the_prediction_is_accepted(lmp, tmp_path):
    """fix move before fix nve/2d predict yes (the waves scene's drive = move) runs: the
    check refuses only the fixes after it."""
    setup_two(lmp, tmp_path, 1.0 + A, K, 0.5)
    lmp.commands_list(["group one id 1", "group two id 2", "fix m one move linear 0.1 0 0",
                       "fix a two nve/2d predict yes", "run 10"])
    assert lmp.numpy.extract_atom("v")[0, 0] == pytest.approx(0.1)


def test_a_run_that_changes_the_scheme_starts_afresh(lmp, tmp_path):
    """A second run with the prediction switched on is not a continuation of the first: it
    starts as a fresh run from the same state (its setup gives the dashpots v(n), not the
    half-step velocities of the scheme that ran before): the same positions after 200
    steps as a run read from a data file of that state, to 1e-12 (9.2e-7 off when it was
    taken for a continuation)."""
    from viscocrack.workflows import open_lammps

    def scene(handle, data=None):
        if data is None:
            thermal_lattice(handle, tmp_path, T=0.02, eta0=1.0, dt=0.02,
                            style_args="break off", nx=12, ny=12, integrator="verlet")
        else:
            from conftest import preamble
            handle.commands_list(preamble("p p p"))
            handle.command("bond_style kelvin/break break off")
            handle.command(f"read_data {data}")
            handle.command("bond_coeff 1 1.0 1.0 1.0 0.1")
            handle.command("timestep 0.02")

    scene(lmp)
    lmp.command("run 100")
    lmp.command(f"write_data {tmp_path / 'state.data'}")
    lmp.command("unfix nve")
    lmp.command("unfix 2d")
    lmp.command("fix int all nve/2d predict yes")
    lmp.command("run 200")
    ids = np.array(lmp.numpy.extract_atom("id"))
    x = np.array(lmp.numpy.extract_atom("x"))[:, :2][np.argsort(ids)]
    other = open_lammps()
    scene(other, tmp_path / "state.data")
    other.command("fix int all nve/2d predict yes")
    other.command("run 200")
    ids = np.array(other.numpy.extract_atom("id"))
    x_fresh = np.array(other.numpy.extract_atom("x"))[:, :2][np.argsort(ids)]
    other.close()
    assert np.max(np.abs(x - x_fresh)) < 1e-12
