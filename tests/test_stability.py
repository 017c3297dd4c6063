"""Tests of analysis/stability.py: amplification matrices, spectral radii, dt_crit."""

import math

import numpy as np
import pytest

from viscocrack.analysis import stability as st
WMAX = math.sqrt(6.0)
ETA0S = (0.0, 0.5, 1.0, 1.5, 2.0, 7.0)
# physics-notes section 1: central-difference guideline, rounded as printed there
NOTES_DTC = (0.816, 0.457, 0.291, 0.208, 0.160, 0.0475)


# ------------------------------------------------------------ matrices vs update rules


@pytest.mark.parametrize("integrator", st.INTEGRATORS)
@pytest.mark.parametrize("w,dt,eta0", [(0.3, 0.1, 0.0), (2.449, 0.4, 0.5), (1.7, 0.25, 1.0),
                                       (2.0, 0.05, 7.0), (0.9, 0.7, 0.2)])
def test_matrix_equals_one_step_of_update_rules(integrator, w, dt, eta0):
    G = st.amplification_matrix(integrator, w, dt, eta0)
    dim = G.shape[0]
    assert dim == (3 if integrator in ("verlet", "verlet_predict") else 2)
    for y0 in np.eye(dim):  # every column of G
        traj = st.integrate_mode(integrator, w, dt, eta0, y0, 1)
        np.testing.assert_allclose(traj[1], G @ y0, rtol=0, atol=1e-12)


@pytest.mark.parametrize("integrator", st.INTEGRATORS)
@pytest.mark.parametrize("K,m", [(1.0, 1.0), (2.0, 0.5), (0.7, 3.0)])
def test_matrix_powers_equal_direct_iteration(integrator, K, m):
    rng = np.random.default_rng(1)
    wmax = st.omega_max(K, m)
    eta0 = 0.8 * math.sqrt(K * m)
    for _ in range(5):
        w = rng.uniform(0.05, 1.0) * wmax
        dt = rng.uniform(0.05, 0.9) * st.dt_crit_closed_form("verlet", eta0, K, m)
        G = st.amplification_matrix(integrator, w, dt, eta0, K, m)
        y0 = rng.normal(size=G.shape[0])
        traj = st.integrate_mode(integrator, w, dt, eta0, y0, 200, K, m)
        y = y0.copy()
        for n in range(1, 201):
            y = G @ y
            scale = max(1.0, np.abs(y).max())
            np.testing.assert_allclose(traj[n], y, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(np.linalg.matrix_power(G, 200) @ y0, traj[-1],
                                   rtol=0, atol=1e-11 * max(1.0, np.abs(y).max()))


def test_verlet_force_uses_half_step_velocity():
    """f_{n+1} = -m w^2 x_{n+1} - m c v_{n+1/2}, not - m c v_{n+1}."""
    w, dt, eta0 = 1.3, 0.3, 1.0
    c = eta0 * w * w
    x, v, f = 0.2, -0.7, 0.4
    traj = st.integrate_mode("verlet", w, dt, eta0, (x, v, f), 1)
    vh = v + 0.5 * dt * f
    x1 = x + dt * vh
    assert traj[1, 2] == pytest.approx(-w * w * x1 - c * vh, abs=1e-15)
    assert traj[1, 1] == pytest.approx(vh + 0.5 * dt * traj[1, 2], abs=1e-15)


@pytest.mark.parametrize("w,dt,eta0", [(0.5, 0.3, 0.0), (2.4, 0.45, 0.5), (2.449, 0.2, 2.0),
                                       (1.0, 0.8, 7.0)])
def test_verlet_3x3_spectrum_is_zero_plus_reduced(w, dt, eta0):
    G3 = st.amplification_matrix_verlet(w, dt, eta0)
    G2 = st.amplification_matrix_verlet_reduced(w, dt, eta0)
    ev3 = np.sort_complex(np.linalg.eigvals(G3))
    ev2 = np.linalg.eigvals(G2)
    assert np.linalg.matrix_rank(G3) == 2
    assert np.min(np.abs(ev3)) < 1e-12
    ev3_nonzero = np.sort_complex(ev3[np.argsort(np.abs(ev3))][1:])
    np.testing.assert_allclose(ev3_nonzero, np.sort_complex(ev2), atol=1e-9)
    assert st.spectral_radius(G3) == pytest.approx(st.spectral_radius(G2), abs=1e-9)


@pytest.mark.parametrize("integrator", st.INTEGRATORS)
@pytest.mark.parametrize("w,dt,eta0", [(0.5, 0.3, 0.0), (2.4, 0.45, 0.5), (2.449, 0.2, 2.0),
                                       (1.0, 0.8, 7.0), (2.0, 1.1, 0.3)])
def test_characteristic_polynomial_matches_matrix(integrator, w, dt, eta0):
    G = st.amplification_matrix(integrator, w, dt, eta0)
    np.testing.assert_allclose(st.characteristic_polynomial(integrator, w, dt, eta0),
                               np.poly(G), atol=1e-12)


def test_heun_matrix_is_taylor_polynomial():
    w, dt, eta0 = 1.9, 0.37, 0.6
    c = eta0 * w * w
    A = np.array([[0.0, 1.0], [-w * w, -c]])
    G = np.eye(2) + dt * A + 0.5 * (dt * A) @ (dt * A)
    np.testing.assert_allclose(st.amplification_matrix_heun(w, dt, eta0), G, atol=1e-15)


def test_spectral_radius_2x2_robust_near_double_roots():
    # tiny dt: both roots near +1; tr^2 - 4 det would give errors ~1e-8
    for integ in ("verlet", "heun"):
        r = st.mode_spectral_radius(integ, 1e-3, 1e-7, 0.5)
        assert r <= 1.0 and r > 1 - 1e-9
    # undamped Verlet at the limit: double root z = -1
    assert st.mode_spectral_radius("verlet", WMAX, 2 / WMAX, 0.0) == pytest.approx(1.0, abs=1e-12)
    rng = np.random.default_rng(0)
    G = rng.normal(size=(50, 2, 2))
    np.testing.assert_allclose(st.spectral_radius(G),
                               np.abs(np.linalg.eigvals(G)).max(-1), rtol=1e-12)


# ----------------------------------------------------------------------- Heun growth


@pytest.mark.parametrize("w,dt", [(0.1, 0.01), (1.0, 0.1), (2.449, 0.2), (WMAX, 0.8165),
                                  (0.5, 1.5), (2.0, 0.005)])
def test_heun_undamped_energy_growth(w, dt):
    expected = 1.0 + (w * dt) ** 4 / 4.0
    G = st.amplification_matrix_heun(w, dt, 0.0)
    assert st.spectral_radius(G) ** 2 == pytest.approx(expected, rel=0, abs=1e-12)
    for method in ("closed", "matrix", "energy"):
        assert st.energy_growth_per_step_heun(w, dt, 0.0, method=method) == pytest.approx(
            expected, rel=0, abs=1e-12)
    # every state gains exactly this factor in one step (energy (v^2 + w^2 x^2)/2)
    for x, v in [(1.0, 0.0), (0.0, 1.0), (0.3, -0.8)]:
        x1, v1 = G @ [x, v]
        ratio = (v1 ** 2 + (w * x1) ** 2) / (v ** 2 + (w * x) ** 2)
        assert ratio == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("eta0", [0.1, 0.5, 1.0, 3.0])
def test_heun_damped_growth_closed_vs_matrix(eta0):
    ws = np.linspace(0.01, WMAX, 97)
    for dt in (0.05, 0.3, 0.9, 1.4):
        closed = st.energy_growth_per_step_heun(ws, dt, eta0)
        matrix = np.array([st.energy_growth_per_step_heun(w, dt, eta0, method="matrix") for w in ws])
        np.testing.assert_allclose(closed, matrix, rtol=1e-10, atol=1e-12)


def test_heun_small_w_modes_are_stable_when_damped():
    # c = eta0 w^2 beats the (w dt)^4/4 growth at small w, even for dt > dt_crit
    eta0 = 0.5
    dt = 2.0 * st.dt_crit("heun", eta0)
    ws = np.linspace(1e-3, 0.9 * st.instability_threshold("heun", dt, eta0), 200)
    assert np.all(st.mode_spectral_radius("heun", ws, dt, eta0) <= 1.0)
    assert st.mode_spectral_radius("heun", WMAX, dt, eta0) > 1.0


# ------------------------------------------------------------------------- dt_crit


def test_verlet_undamped_dt_crit():
    assert st.dt_crit("verlet", 0.0) == pytest.approx(2.0 / math.sqrt(6.0), abs=1e-6)
    assert st.dt_crit("verlet", 0.0) == pytest.approx(0.81650, abs=1e-5)


def test_heun_undamped_has_no_stable_dt():
    assert st.dt_crit("heun", 0.0) == 0.0
    assert st.dt_crit_closed_form("heun", 0.0) == 0.0
    for dt in (1e-3, 0.01, 0.1, 0.5):
        assert st.max_spectral_radius("heun", dt, 0.0) > 1.0


def test_verlet_damped_dt_crit_monotone_decreasing():
    eta0s = np.linspace(0.0, 10.0, 21)
    d = np.array([st.dt_crit("verlet", e) for e in eta0s])
    assert np.all(np.diff(d) < 0)


@pytest.mark.parametrize("integrator", st.INTEGRATORS)
@pytest.mark.parametrize("eta0", [e for e in ETA0S] + [0.3, 0.8, 10.0])
def test_radius_just_below_and_above_dt_crit(integrator, eta0):
    d = st.dt_crit(integrator, eta0)
    if d == 0.0:
        pytest.skip("no stable dt (Heun, eta0 = 0)")
    assert st.max_spectral_radius(integrator, d * (1 - 1e-6), eta0) <= 1.0 + 1e-12
    assert st.max_spectral_radius(integrator, d * (1 - 1e-2), eta0) <= 1.0 + 1e-12
    assert st.max_spectral_radius(integrator, d * (1 + 1e-6), eta0) > 1.0 + 1e-12
    r, w = st.max_spectral_radius(integrator, d * (1 + 1e-3), eta0, return_w=True)
    assert r > 1.0 and w == pytest.approx(WMAX, abs=1e-12)  # first unstable mode: w_max


@pytest.mark.parametrize("integrator", st.INTEGRATORS)
@pytest.mark.parametrize("eta0", [0.05, 0.3, 0.5, 0.6343, 0.8, 2 / WMAX, 0.9, 1.0, 1.5, 2.0, 7.0, 30.0])
def test_closed_forms_match_bisection(integrator, eta0):
    assert st.dt_crit(integrator, eta0) == pytest.approx(
        st.dt_crit_closed_form(integrator, eta0), rel=1e-9)


def test_verlet_equals_central_difference_guideline():
    for e, printed in zip(ETA0S, NOTES_DTC):
        dc = st.dt_central_difference(e)
        assert dc == pytest.approx(printed, abs=5e-4 if printed > 0.1 else 5e-5)
        assert st.dt_crit("verlet", e) == pytest.approx(dc, rel=1e-10)
        assert st.dt_crit_closed_form("verlet", e) == pytest.approx(dc, rel=1e-14)


def test_implicit_damping_verlet_limit_independent_of_eta0():
    for e in ETA0S:
        assert st.dt_crit("verlet_implicit", e) == pytest.approx(2 / WMAX, rel=1e-9)


def test_heun_closed_form_branches_and_maximum():
    # branch boundary eta0 = 2K/w_max: both forms give dt = eta0/K = 2/w_max
    e_b = 2.0 / WMAX
    assert st.dt_crit_closed_form("heun", e_b) == pytest.approx(e_b, rel=1e-12)
    assert st.dt_crit_closed_form("heun", e_b * (1 - 1e-9)) == pytest.approx(e_b, rel=1e-7)
    # Cardano root solves the cubic
    for e in (0.1, 0.5, 0.8):
        h = st.dt_crit_closed_form("heun", e)
        assert h ** 3 - 2 * e * h * h + 2 * e * e * h - 4 * e / 6.0 == pytest.approx(0.0, abs=1e-13)
    # maximum over eta0
    u, tau = st.HEUN_DT_CRIT_MAX
    e_star, d_star = u / WMAX, tau / WMAX
    assert e_star == pytest.approx(0.63433, abs=1e-5) and d_star == pytest.approx(0.89707, abs=1e-5)
    assert st.dt_crit("heun", e_star) == pytest.approx(d_star, rel=1e-9)
    for e in np.linspace(0.01, 10, 200):
        assert st.dt_crit_closed_form("heun", e) <= d_star * (1 + 1e-12)


def test_heun_verlet_crossover():
    e_x = 2.0 / (math.sqrt(15.0) * WMAX)
    d_x = math.sqrt(12.0 / 5.0) / WMAX
    assert st.dt_crit("heun", e_x) == pytest.approx(d_x, rel=1e-9)
    assert st.dt_crit("verlet", e_x) == pytest.approx(d_x, rel=1e-9)
    for e in (0.01, 0.1, 0.2):
        assert st.dt_crit_closed_form("heun", e) < st.dt_crit_closed_form("verlet", e)
    for e in (0.22, 0.5, 1.0, 7.0, 100.0):
        assert st.dt_crit_closed_form("heun", e) > st.dt_crit_closed_form("verlet", e)
    # both tend to 2K/(eta0 w_max^2) for large eta0
    for integ in ("heun", "verlet"):
        assert st.dt_crit_closed_form(integ, 1e4) * 1e4 * 6 / 2 == pytest.approx(1.0, rel=1e-6)


@pytest.mark.parametrize("integrator", st.INTEGRATORS)
@pytest.mark.parametrize("eta0", [0.0, 0.2, 0.5, 1.0, 3.0])
def test_instability_threshold_matches_scan(integrator, eta0):
    ws = np.linspace(1e-3, 12.0, 6001)
    base = st.dt_crit_closed_form(integrator, eta0) or 0.1
    for f in (0.3, 0.8, 1.5, 3.0):
        dt = f * base
        wstar = st.instability_threshold(integrator, dt, eta0)
        r = st.mode_spectral_radius(integrator, ws, dt, eta0)
        assert np.all(r[ws < wstar * (1 - 1e-6)] <= 1.0 + 1e-12)
        grows = ws > wstar * (1 + 1e-6)
        if integrator == "heun" and eta0 == 0:  # growth (w dt)^4/4 below rounding
            grows &= (ws * dt) ** 4 / 4 > 1e-13
        assert np.all(r[grows] > 1.0)
    if integrator != "heun" or eta0 > 0:
        assert st.instability_threshold(integrator, st.dt_crit(integrator, eta0), eta0) == \
            pytest.approx(WMAX, rel=1e-9)


def test_units_scaling():
    # dt scales as sqrt(m/K), eta0 as sqrt(m K)
    K, m = 4.0, 0.25
    for integ in st.INTEGRATORS:
        for e in (0.5, 2.0):
            assert st.dt_crit(integ, e * math.sqrt(m * K), K, m) == pytest.approx(
                math.sqrt(m / K) * st.dt_crit(integ, e), rel=1e-9)


# --------------------------------------------------------------------- growth, table


def test_dt_for_growth():
    tol = 1e-6
    d = st.dt_for_growth(tol)
    assert d == pytest.approx((4 * tol) ** 0.25 / WMAX, rel=1e-14)
    assert st.energy_growth_per_step_heun(WMAX, d) - 1 == pytest.approx(tol, rel=1e-10)
    # numerical path (tiny damping is negligible at this dt)
    assert st.dt_for_growth(tol, eta0=1e-14) == pytest.approx(d, rel=1e-6)
    dtime = st.dt_for_growth(tol, per="time")
    assert (st.energy_growth_per_step_heun(WMAX, dtime) - 1) / dtime == pytest.approx(tol, rel=1e-10)
    assert st.dt_for_growth(tol, eta0=1e-14, per="time") == pytest.approx(dtime, rel=1e-6)
    # with damping, a growth tolerance can only allow a larger dt than dt_crit
    assert st.dt_for_growth(1e-3, eta0=1.0) > st.dt_crit("heun", 1.0)


def test_dt_crit_table():
    rows = st.dt_crit_table()
    assert [r["eta0"] for r in rows] == list(ETA0S)
    for r in rows:
        assert r["verlet"] == pytest.approx(r["central_difference"], rel=1e-10)
        assert r["verlet"] == pytest.approx(r["verlet_closed"], rel=1e-10)
        assert r["heun"] == pytest.approx(r["heun_closed"], rel=1e-9, abs=1e-15)
        assert r["verlet_implicit"] == pytest.approx(2 / WMAX, rel=1e-9)
    heun = {r["eta0"]: r["heun"] for r in rows}
    assert heun[0.0] == 0.0
    assert heun[0.5] == pytest.approx(0.866812, abs=1e-6)
    assert heun[1.0] == pytest.approx((3 - math.sqrt(3)) / 3, abs=1e-12)  # xi = sqrt(3/2)
    assert heun[7.0] == pytest.approx(0.047782, abs=1e-6)
    text = st.format_dt_crit_table(rows)
    assert text.count("\n") == len(rows) + 1


def test_bad_arguments():
    with pytest.raises(ValueError):
        st.dt_crit("rk4", 1.0)
    with pytest.raises(ValueError):
        st.dt_crit("verlet", -1.0)
    with pytest.raises(ValueError):
        st.dt_for_growth(0.0)
    with pytest.raises(ValueError):
        st.energy_growth_per_step_heun(1.0, 0.1, method="bogus")
