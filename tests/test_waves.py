"""The waves scene (inputs/in.waves.lmp) through the real LAMMPS: wave speeds, the
lattice dispersion, temporal damping and the attenuation of driven plane waves,
against viscocrack.analysis.theory.  Lattice units K = m = a = 1."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import run_lmp
from viscocrack.analysis import theory
from viscocrack.analysis import dispersion as D
from viscocrack.workflows import waves as W
from viscocrack.workflows.deck import deck_path
from viscocrack.workflows.periodic import build_periodic
from viscocrack.workflows.datafile import write_periodic_data

SPEED = {"L": theory.wave_speed_L(), "T": theory.wave_speed_T()}


# ---- wave speeds -----------------------------------------------------------------


@pytest.mark.parametrize("pol", ["L", "T"])
def test_wave_speed_from_standing_wave(tmp_path, pol):
    """omega/k of the longest standing wave of a 64-row lattice (k = 0.098/a) is c_L or
    c_T within 1 % (the lattice dispersion makes it 4e-4 low for L, 1e-4 for T), and
    omega is the exact branch frequency (Verlet's phase error at dt = 0.05 is 1e-6)."""
    r = W.run_standing(W.StandingWave(ny=64, n=1, pol=pol, dt=0.05), tmp_path)
    assert r.speed == pytest.approx(SPEED[pol], rel=1e-2)
    assert abs(r.speed / SPEED[pol] - 1) < 5e-3
    assert r.omega == pytest.approx(r.params.omega0, rel=1e-5)
    assert abs(r.s[0].real) < 1e-9  # undamped


@pytest.mark.parametrize("pol", ["L", "T"])
def test_pulse_speed(tmp_path, pol):
    """A Gaussian pulse (w = 3a) launched at c: its centroid moves at c within 1 % and
    at the spectrum-weighted lattice group velocity within 1e-4."""
    r = W.run_pulse(W.Pulse(ny=200, pol=pol, width=3.0, dt=0.05), tmp_path)
    assert r.speed == pytest.approx(SPEED[pol], rel=1e-2)
    assert r.speed == pytest.approx(r.speed_lattice, rel=1e-4)


def test_plain_lmp_standing_wave(tmp_path):
    """The deck runs with the wheel's plain lmp and -var: q(0) = amp and q(t) oscillates
    at the exact branch frequency (Prony fit of the output file)."""
    data = write_periodic_data(build_periodic(4, 32), tmp_path / "w.data")
    k = 2 * np.pi * 3 / 32
    run_lmp(f"include {deck_path('in.waves.lmp')}\n", tmp_path, extra=[
        "-var", "data", str(data), "-var", "mode", "standing", "-var", "pol", "T",
        "-var", "kwave", repr(k), "-var", "nsteps", "2000", "-var", "every", "10",
        "-var", "dt", "0.02", "-var", "out", "q.out"])
    rows = np.loadtxt(tmp_path / "q.out")
    assert rows[0, 2] == pytest.approx(1e-3, rel=1e-12)
    z = D.prony_roots(rows[:, 2], 10)
    omega = abs(np.angle(z[0])) / 0.02
    w = np.sqrt(theory.branch_frequency_squared(k, "y", "T"))
    assert omega == pytest.approx(w, rel=1e-4)


# ---- dispersion and temporal damping ----------------------------------------------


@pytest.mark.parametrize("pol", ["L", "T"])
def test_short_wavelength_standing_wave(tmp_path, pol):
    """k = 2.36/a (wavelength 2.7a, far from the continuum: c k is 24 % off for L):
    omega equals the exact branch within 1e-3; inverting Verlet's recurrence gives the
    branch's w^2 within 1e-5 (a check of the bond force against D(k) with no dt error)."""
    r = W.run_standing(W.StandingWave(ny=64, n=24, pol=pol, dt=0.02, periods=2), tmp_path)
    assert r.omega == pytest.approx(r.params.omega0, rel=1e-3)
    assert r.omega == pytest.approx(abs(r.s_discrete[0].imag), rel=1e-6)
    assert r.w2_inferred == pytest.approx(r.w2_theory, rel=1e-5)
    assert abs(r.omega / (SPEED[pol] * r.params.k) - 1) > 0.05


@pytest.mark.parametrize("pol,n,integrator", [("L", 8, "verlet"), ("T", 16, "verlet"),
                                              ("L", 32, "heun"), ("L", 8, "verlet_predict"),
                                              ("L", 32, "verlet_predict")],
                         ids=["L-underdamped-verlet", "T-underdamped-verlet", "L-overdamped-heun",
                              "L-underdamped-predict", "L-overdamped-predict"])
def test_damped_standing_wave(tmp_path, pol, n, integrator):
    """eta0 = 1, dt = 0.01: both temporal roots s (decay -Re s, frequency Im s) against
    theory.damped_mode_roots within 2 % (Verlet's half-step damping is first order in dt:
    0.3-0.5 % here), against the integrator's exact roots within 1e-5, and the
    dashpot recovered from the recurrence is eta0 within 1e-5 (for predicted Verlet from
    its cubic; its roots are within 2e-3 of the exact ones: 1.1e-5 underdamped, 1.5e-4
    and 1.2e-3 overdamped, where plain Verlet's are 1.8e-3, 1.5e-2 and 4.1e-2)."""
    p = W.StandingWave(ny=64, n=n, pol=pol, eta0=1.0, dt=0.01, integrator=integrator, periods=3)
    r = W.run_standing(p, tmp_path)
    kvec = np.array([0.0, p.k])
    w2 = theory.lattice_modes(kvec)[0]
    branch = int(np.argmin(np.abs(w2 - r.w2_theory)))  # which eigenvalue is this branch
    th = theory.damped_mode_roots(kvec, eta0=1.0)[branch]
    assert np.allclose(np.sort_complex(r.s_theory), np.sort_complex(th), rtol=1e-10)
    for s, s_th, s_dt in zip(r.s, r.s_theory, r.s_discrete):
        assert s.real == pytest.approx(s_th.real, rel=2e-2)
        assert abs(s.imag) == pytest.approx(abs(s_th.imag), rel=2e-2, abs=1e-9)
        assert s == pytest.approx(s_dt, rel=1e-5)
        if integrator == "verlet_predict":
            assert s == pytest.approx(s_th, rel=2e-3)
    assert r.eta0_inferred == pytest.approx(1.0, rel=1e-5)


# ---- driven damped plane waves ----------------------------------------------------


def test_driven_wave_attenuation(tmp_path):
    """L wave along y at omega = 0.6 omega_max (eta0 = 1, velocity Verlet, omega dt = 0.005):
    alpha and Re k within 2 % of theory.damped_wavenumber (the dt error is 0.2 %),
    within 1e-4 of the same dispersion at the run's dt, both sides of the source
    alike; the paper's continuum alpha is 6 % lower at this frequency."""
    p = W.DrivenWave(omega=0.6 * D.paper_omega_max(1.0), pol="L", eta0=1.0, window_time=20.0)
    r = W.run_driven(p, tmp_path)
    k = complex(theory.damped_wavenumber(p.omega, "y", "L", 1.0))
    assert r.alpha == pytest.approx(k.imag, rel=2e-2)
    assert r.k.real == pytest.approx(k.real, rel=2e-2)
    assert r.alpha == pytest.approx(r.k_discrete.imag, rel=1e-4)
    assert r.k.real == pytest.approx(r.k_discrete.real, rel=1e-4)
    assert r.k_plus == pytest.approx(r.k_minus, rel=1e-4)
    assert r.residual < 1e-3 and abs(r.k_previous - r.k) < 1e-4 * abs(r.k)
    assert r.alpha / theory.paper_continuum_attenuation(p.omega, "L", 1.0) - 1 > 0.04


def test_driven_wave_predicted_verlet_is_second_order(tmp_path):
    """The wave of test_driven_wave_attenuation with predicted dashpot velocities: alpha and
    Re k match the damped lattice dispersion at the run's dt (the recurrence of
    dispersion._driven_target) within 1e-4, and theory.damped_wavenumber itself within
    5e-5 (measured: alpha 1.0e-5 and Re k 4.5e-6 off; plain Verlet's alpha is 2.2e-3 off at
    this dt, 0.0048)."""
    p = W.DrivenWave(omega=0.6 * D.paper_omega_max(1.0), pol="L", eta0=1.0, window_time=20.0,
                     integrator="verlet_predict")
    r = W.run_driven(p, tmp_path)
    k = complex(theory.damped_wavenumber(p.omega, "y", "L", 1.0))
    assert r.alpha == pytest.approx(r.k_discrete.imag, rel=1e-4)
    assert r.k.real == pytest.approx(r.k_discrete.real, rel=1e-4)
    assert r.alpha == pytest.approx(k.imag, rel=5e-5)
    assert r.k.real == pytest.approx(k.real, rel=5e-5)


def test_driven_wave_heun_moving_source(tmp_path):
    """T wave at omega = omega_max with fix heun (second order in dt; omega dt = 0.01):
    alpha and Re k match theory.damped_wavenumber itself within 1e-4 (4e-5 here); the
    same wave driven by a prescribed displacement (fix move, velocity Verlet) gives
    the k of the damped lattice dispersion at its dt within 1e-4."""
    wm = D.paper_omega_max(1.0)
    r = W.run_driven(W.DrivenWave(omega=wm, pol="T", integrator="heun", phase=0.01,
                                  window_time=20.0), tmp_path / "heun")
    k = complex(theory.damped_wavenumber(wm, "y", "T", 1.0))
    assert r.alpha == pytest.approx(k.imag, rel=1e-4)
    assert r.k.real == pytest.approx(k.real, rel=1e-4)
    m = W.run_driven(W.DrivenWave(omega=wm, pol="T", drive="move", window_time=20.0),
                     tmp_path / "move")
    assert m.k == pytest.approx(m.k_discrete, rel=1e-4)


# ---- theory helpers of the scene (no LAMMPS) ---------------------------------------


@pytest.mark.parametrize("branch", ["L", "T"])
def test_continuum_wavenumber_is_the_papers_formula(branch):
    w = np.linspace(0.01, 5, 50)
    k = D.continuum_wavenumber(w, branch, eta0=0.7)
    assert np.allclose(k.imag, theory.paper_continuum_attenuation(w, branch, eta0=0.7), rtol=1e-12)
    # the paper's omega_max is where its alpha/omega peaks
    wm = D.paper_omega_max(0.7)
    f = np.linspace(0.5, 1.5, 20001) * wm
    peak = f[np.argmax(theory.paper_continuum_attenuation(f, branch, eta0=0.7) / f)]
    assert peak == pytest.approx(wm, rel=1e-4)


@pytest.mark.parametrize("branch", ["L", "T"])
def test_lattice_meets_continuum_at_long_wavelength(branch):
    """theory.damped_wavenumber -> the continuum as omega -> 0 (eta0 = 1): within 0.5 %
    at 0.1 omega_max and 0.05 % at 0.01 omega_max, but 9 % apart at 0.8 omega_max."""
    wm = D.paper_omega_max(1.0)
    for f, tol in ((0.01, 5e-4), (0.1, 5e-3)):
        kl = complex(theory.damped_wavenumber(f * wm, "y", branch, 1.0))
        kc = complex(D.continuum_wavenumber(f * wm, branch, 1.0))
        assert kl.imag == pytest.approx(kc.imag, rel=tol)
        assert kl.real == pytest.approx(kc.real, rel=tol)
    kl = complex(theory.damped_wavenumber(0.8 * wm, "y", branch, 1.0))
    assert kl.imag / complex(D.continuum_wavenumber(0.8 * wm, branch, 1.0)).imag - 1 > 0.05


@pytest.mark.parametrize("integrator", ["verlet", "verlet_predict", "heun"])
def test_discrete_dispersion_tends_to_the_exact_one(integrator):
    w = 1.0
    k0 = complex(theory.damped_wavenumber(w, "y", "L", 1.0))
    errs = [abs(D.discrete_damped_wavenumber(w, "L", 1.0, dt, integrator) / k0 - 1)
            for dt in (0.02, 0.01)]
    order = np.log2(errs[0] / errs[1])
    assert order == pytest.approx(1.0 if integrator == "verlet" else 2.0, abs=0.1)
    s = D.discrete_mode_roots(1.3, "T", 0.5, 1e-4, integrator)
    assert np.allclose(s, D.discrete_mode_roots(1.3, "T", 0.5), rtol=1e-3)


def test_prony_recovers_two_roots():
    z = np.array([0.97 * np.exp(0.05j), 0.97 * np.exp(-0.05j)])
    n = np.arange(0, 400, 5)
    q = np.real(0.3 * z[0] ** n + 0.3 * z[1] ** n)
    assert np.allclose(np.sort_complex(D.prony_roots(q, 5)), np.sort_complex(z), rtol=1e-10)


def test_pulse_speed_tends_to_c():
    for pol in ("L", "T"):
        assert D.pulse_centroid_speed(pol, width=100.0) == pytest.approx(SPEED[pol], rel=2e-5)
        assert D.pulse_centroid_speed(pol, width=3.0) < SPEED[pol]


# ---- bad input ----------------------------------------------------------------------


@pytest.mark.parametrize("cls,kwargs,message", [
    (W.DrivenWave, dict(omega=1.0, eta0=0.0), "DrivenWave.eta0 = 0.0 is out of range: need eta0 > 0"),
    (W.DrivenWave, dict(omega=-1.0), "DrivenWave.omega = -1.0 is out of range: need omega > 0"),
    (W.DrivenWave, dict(omega=1.0, pol="X"), "DrivenWave.pol = 'X' is out of range"),
    (W.DrivenWave, dict(omega=1.0, drive="move", integrator="heun"),
     "DrivenWave.drive = 'move' is out of range: need 'force' with integrator 'heun'"),
    (W.StandingWave, dict(eta0=1.0, dt=0.3), "StandingWave.dt = 0.3 is out of range: need dt < 0.2910"),
    (W.StandingWave, dict(ny=16, n=16), "StandingWave.n = 16 is out of range: need 1 <= n < ny"),
    (W.Pulse, dict(ny=50, width=4.0), "Pulse.ny = 50 is out of range"),
])
def test_bad_parameters(cls, kwargs, message):
    with pytest.raises(ValueError) as err:
        cls(**kwargs)
    assert message in str(err.value)


@pytest.mark.parametrize("var,value,message", [
    ("mode", "sloshing", "mode = sloshing is not allowed; use standing, pulse or driven"),
    ("pol", "Z", "pol = Z is not allowed; use L (along y) or T (along x)"),
    ("dt", "0.5", "dt = 0.5 exceeds the verlet stability limit dt_crit = 0.2910"),
    ("integrator", "rk4", "integrator = rk4 is not allowed; use verlet, verlet_predict or heun"),
    ("drive", "move", "drive = move needs integrator = verlet"),
])
def test_deck_refuses_bad_variables(tmp_path, var, value, message):
    data = write_periodic_data(build_periodic(4, 8), tmp_path / "w.data")
    extra = ["-var", "integrator", "heun", "-var", "mode", "driven"] if var == "drive" else []
    proc = run_lmp(f"include {deck_path('in.waves.lmp')}\n", tmp_path, check=False, extra=[
        "-var", "data", str(data), "-var", "eta0", "1.0", "-var", var, value] + extra)
    assert proc.returncode == 2, proc.stdout[-2000:]
    assert message in proc.stdout
