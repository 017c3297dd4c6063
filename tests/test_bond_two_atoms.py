"""kelvin/break on one bond against exact results: oscillator, damped oscillator, breaking."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import (books, energy_thermo, preamble, read_events, total_energy,
                      two_atoms_data)


def setup_two(lmp, tmp_path, x2, K, eta0, uth=0.1, style_args="", dt=1e-3):
    (tmp_path / "two.data").write_text(two_atoms_data(x2))
    lmp.commands_list(preamble("f f p"))
    lmp.command(f"read_data {tmp_path / 'two.data'}")
    lmp.command(f"bond_style kelvin/break {style_args}")
    lmp.command(f"bond_coeff 1 {K} 1.0 {eta0} {uth}")
    lmp.command(f"timestep {dt}")


def separation_history(lmp, nsteps, every=1):
    """r(t) - r0 sampled every ``every`` steps (velocity Verlet, fix nve)."""
    lmp.command("fix nve all nve")
    lmp.command("run 0 post no")
    out = [lmp.numpy.extract_atom("x")[1, 0] - lmp.numpy.extract_atom("x")[0, 0] - 1.0]
    for _ in range(nsteps // every):
        lmp.command(f"run {every} pre no post no")
        x = lmp.numpy.extract_atom("x")
        out.append(x[1, 0] - x[0, 0] - 1.0)
    return np.array(out)


def test_undamped_frequency(lmp, tmp_path):
    """Two atoms, eta0 = 0: omega = sqrt(2K/m) to 1e-4."""
    K, dt, A = 2.5, 1e-3, 0.02
    setup_two(lmp, tmp_path, 1.0 + A, K, 0.0, dt=dt)
    u = separation_history(lmp, 20000, every=1)
    t = np.arange(len(u)) * dt
    # upward zero crossings, linearly interpolated
    k = np.where((u[:-1] < 0) & (u[1:] >= 0))[0]
    tc = t[k] - u[k] * dt / (u[k + 1] - u[k])
    period = np.mean(np.diff(tc))
    omega = 2 * np.pi / period
    assert len(tc) >= 5
    assert omega == pytest.approx(np.sqrt(2 * K / 1.0), rel=1e-4)


def exact_damped(t, A, K, eta0, m=1.0):
    """Relative coordinate of two masses m: mu u'' + eta0 u' + K u = 0, mu = m/2,
    u(0) = A, u'(0) = 0."""
    mu = m / 2
    g = eta0 / (2 * mu)
    w0sq = K / mu
    if g * g < w0sq:
        wd = np.sqrt(w0sq - g * g)
        return A * np.exp(-g * t) * (np.cos(wd * t) + g / wd * np.sin(wd * t))
    s = np.sqrt(g * g - w0sq)
    s1, s2 = -g + s, -g - s
    c1 = A * s2 / (s2 - s1)
    c2 = A - c1
    return c1 * np.exp(s1 * t) + c2 * np.exp(s2 * t)


@pytest.mark.parametrize("eta0", [0.3, 3.0], ids=["underdamped", "overdamped"])
def test_damped_oscillator(lmp, tmp_path, eta0):
    """Separation follows the exact damped oscillator (reduced mass m/2) to 1e-3."""
    K, A, dt = 1.0, 0.05, 2e-4
    setup_two(lmp, tmp_path, 1.0 + A, K, eta0, dt=dt)
    every = 50
    u = separation_history(lmp, 60000, every=every)
    t = np.arange(len(u)) * dt * every
    ref = exact_damped(t, A, K, eta0)
    assert np.max(np.abs(u - ref)) / A < 1e-3
    # and the books: kinetic + spring + dissipated = initial spring energy
    energy_thermo(lmp)
    lmp.command("run 0 post no")
    assert books(lmp)[0] > 0.5 * 0.5 * K * A * A
    assert total_energy(lmp) == pytest.approx(0.5 * K * A * A, rel=1e-4)


def pull(lmp, tmp_path, speed, style_args="", eta0=0.5, uth=0.1, dt=0.01, nsteps=9000):
    """Atom 1 held, atom 2 moved at constant speed along the bond; forces recorded."""
    setup_two(lmp, tmp_path, 1.0, 1.0, eta0, uth=uth, style_args=style_args, dt=dt)
    lmp.command(f"fix ev all kelvin/break/events 1 {tmp_path / 'events.txt'}")
    lmp.command("group a1 id 1")
    lmp.command("group a2 id 2")
    lmp.command("fix hold a1 move linear 0 0 0")
    lmp.command(f"fix drag a2 move linear {speed} 0 0")
    energy_thermo(lmp)
    lmp.command("run 0 post no")
    f1 = []
    for _ in range(nsteps):
        lmp.command("run 1 pre no post no")
        f1.append(lmp.numpy.extract_atom("f")[0, 0])
    lmp.command("run 0 post no")
    return np.array(f1), books(lmp)[2]


def first_step_beyond(speed, dt, uth):
    """First step n with |r - r0| > u_th for r = r0 + speed * n * dt (fix move's x0 + v t)."""
    n = np.arange(1, 100000)
    stretch = np.abs((1.0 + speed * (n * dt)) - 1.0)
    return int(n[np.argmax(stretch > uth)])


@pytest.mark.parametrize("speed", [1.3e-3, -1.3e-3], ids=["tension", "compression"])
def test_breaks_in_first_step_beyond_threshold(lmp, tmp_path, speed):
    dt, uth, eta0 = 0.01, 0.1, 0.5
    f1, nbroken = pull(lmp, tmp_path, speed, eta0=eta0, uth=uth, dt=dt)
    nb = first_step_beyond(speed, dt, uth)
    ev = read_events(tmp_path / "events.txt")
    assert len(ev) == 1 and nbroken == 1
    step, _, id1, id2, *_rest, stretch = ev[0]
    assert (int(step), int(id1), int(id2)) == (nb, 1, 2)
    assert uth < abs(stretch) <= uth + abs(speed) * dt * (1 + 1e-9)
    # before: spring plus dashpot on atom 1, F_1 = [K dr + eta0 n.(v1 - v2)] (-n) with
    # n = -x, n.(v1 - v2) = speed; after: nothing, ever
    before = f1[nb - 2]  # force at step nb - 1
    dr = speed * (nb - 1) * dt
    assert before == pytest.approx(1.0 * dr + eta0 * speed, rel=1e-6)
    assert np.all(f1[nb - 1:] == 0.0)


def test_tension_only_keyword_keeps_compressed_bond(lmp, tmp_path):
    speed, dt = -1.3e-3, 0.01
    f1, nbroken = pull(lmp, tmp_path, speed, style_args="break tension", dt=dt, eta0=0.0)
    assert nbroken == 0
    assert len(read_events(tmp_path / "events.txt")) == 0
    # still a spring at |dr| well beyond u_th: force on atom 1 = -K dr (pushed away, -x)
    dr = speed * len(f1) * dt
    assert abs(dr) > 0.11
    assert f1[-1] == pytest.approx(1.0 * dr, rel=1e-6)


def test_break_off_keyword(lmp, tmp_path):
    f1, nbroken = pull(lmp, tmp_path, 1.3e-3, style_args="break off", eta0=0.0)
    assert nbroken == 0 and f1[-1] > 0.11


def fling(lmp, tmp_path, dt, style_args, V=0.5, K=1.0, uth=0.1):
    """Two free atoms, atom 2 launched away from atom 1 at V (eta0 = 0): atom 1's velocity
    after the bond broke, the books' total energy and the broken-bond energy, the event."""
    setup_two(lmp, tmp_path, 1.0, K, 0.0, uth=uth, style_args=style_args, dt=dt)
    lmp.command(f"fix ev all kelvin/break/events 1 {tmp_path / 'events.txt'}")
    lmp.command("group a2 id 2")
    lmp.command(f"velocity a2 set {V} 0 0")
    lmp.command("fix nve all nve")
    energy_thermo(lmp)
    lmp.command(f"run {int(round(0.6 / dt))} post no")
    v1 = float(lmp.numpy.extract_atom("v")[0, 0])
    return v1, total_energy(lmp), books(lmp), read_events(tmp_path / "events.txt")


def exact_fling(V=0.5, K=1.0, uth=0.1, m=1.0):
    """Relative coordinate xi = (V/w) sin(w t), w = sqrt(2K/m): the bond breaks at
    t_c = asin(u_th w / V) / w; atom 1 then moves at (V/2)(1 - cos(w t_c))."""
    w = np.sqrt(2 * K / m)
    tc = np.arcsin(uth * w / V) / w
    return tc, 0.5 * V * (1 - np.cos(w * tc))


DTS = (0.013, 0.017, 0.023, 0.031, 0.037)


def test_substep_ends_the_bond_impulse_at_the_crossing(lmp, tmp_path):
    """Without substep the impulse ends at the first step past u_th: an error of order dt
    in atom 1's final velocity that jumps with the crossing's phase in the step (0.06-7 %
    here); with substep it ends at the crossing inside the step: second order (measured
    below 7 dt^2 relative at these dt, from 0.0025 to 0.04 below 21 dt^2), the books
    still close, and the event's time is the crossing's."""
    tc, v1_exact = exact_fling()
    E0 = 0.5 * 0.5 ** 2
    plain, sub = [], []
    for k, dt in enumerate(DTS):
        for style, out in (("", plain), ("substep yes", sub)):
            lmp.command("clear")
            d = tmp_path / f"{k}{bool(style)}"
            d.mkdir()
            v1, etot, kb, ev = fling(lmp, d, dt, style)
            assert len(ev) == 1 and kb[2] == 1
            out.append((v1, etot, kb[1], ev[0][1]))
    dts = np.array(DTS)
    err_plain = np.array([abs(p[0] - v1_exact) for p in plain]) / v1_exact
    err_sub = np.array([abs(s[0] - v1_exact) for s in sub]) / v1_exact
    assert err_plain.max() > 0.05
    assert np.all(err_sub < 25 * dts ** 2) and err_sub.sum() < 0.1 * err_plain.sum()
    for (v1, etot, ebr, t_ev), dt in zip(sub, DTS):
        assert etot == pytest.approx(E0, rel=1e-4)
        # the energy that left is U at the crossing, K u_th^2 / 2
        assert ebr == pytest.approx(0.5 * 0.1 ** 2, rel=25 * dt ** 2)
        assert abs(t_ev - tc) < 0.01 * dt


@pytest.mark.parametrize("fixes, hinted", [(("fix 1 all nve", "fix 2 all enforce2d"), True),
                                           (("fix 1 all nve/2d",), False),
                                           (("fix 1 all nve",), False)])
def test_the_fix_nve_2d_hint(tmp_path, fixes, hinted):
    """A 2d run with fix nve + fix enforce2d is told, once, that fix nve/2d does both in
    one pass (benchmarks/PLAIN.md: 1.25x); other integrations are not."""
    from viscocrack.workflows import open_lammps

    log = tmp_path / "log.lammps"
    lmp = open_lammps(log=log)
    try:
        setup_two(lmp, tmp_path, 1.05, 1.0, 0.5)
        for f in fixes:
            lmp.command(f)
        lmp.command("run 2")
        lmp.command("run 2")
    finally:
        lmp.close()
    assert log.read_text().count("fix nve/2d integrates as fix nve + fix enforce2d do") == hinted
