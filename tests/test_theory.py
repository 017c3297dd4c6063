"""Theory module against the numbers of DESIGN.md and reference/physics-notes.md.

Every expected value below is a literal copied from those documents (sections
1, 2, 5 and 3's Yoffe / crack-line rows of the notes), with a tolerance matched
to the digits quoted.
"""

import numpy as np
import pytest

from viscocrack.analysis import theory as th
approx = pytest.approx


def rel(digits):
    """Relative tolerance for a value quoted to `digits` significant digits."""
    return 0.5 * 10.0 ** (1 - digits)


# --- section 1: lattice constants -------------------------------------------

def test_continuum_constants():
    assert th.area_per_node() == approx(0.8660, abs=5e-5)
    assert th.density() == approx(1 / 0.8660, rel=1e-4)
    assert th.lame_lambda() == approx(0.4330, abs=5e-5)
    assert th.shear_modulus() == approx(0.4330, abs=5e-5)
    assert th.uniaxial_strain_modulus() == approx(1.2990, abs=5e-5)
    assert th.youngs_modulus() == approx(1.1547, abs=5e-5)
    assert th.youngs_modulus() == approx(8 * th.shear_modulus() / 3, rel=1e-12)
    assert th.poisson_ratio() == approx(1 / 3, rel=1e-12)
    # E = 2 mu (1 + nu) must hold for an isotropic solid
    assert th.youngs_modulus() == approx(2 * th.shear_modulus() * (1 + th.poisson_ratio()))
    assert th.viscous_eta(1.0) == approx(0.4330, abs=5e-5)
    assert th.viscous_eta(2.0) == approx(0.8660, abs=5e-5)


def test_scaling_with_units():
    # a, K, m enter as in the formulas: rho ~ m/a^2, c ~ a sqrt(K/m)
    assert th.density(m=2.0, a=3.0) == approx(2 / (np.sqrt(3) / 2 * 9))
    assert th.wave_speed_T(K=4.0, m=1.0, a=2.0) == approx(4 * 0.61237, rel=1e-4)
    assert th.lame_lambda(K=2.0) == approx(0.8660, abs=1e-4)


def test_wave_speeds():
    assert th.wave_speed_L() == approx(1.06066, abs=5e-6)
    assert th.wave_speed_T() == approx(0.61237, abs=5e-6)
    assert th.wave_speed_L() / th.wave_speed_T() == approx(np.sqrt(3), rel=1e-12)
    # c_L^2 = (lambda + 2 mu)/rho, c_T^2 = mu/rho
    assert th.wave_speed_L() ** 2 == approx(th.uniaxial_strain_modulus() / th.density())
    assert th.wave_speed_T() ** 2 == approx(th.shear_modulus() / th.density())


def test_rayleigh_speed():
    cR = th.wave_speed_R()
    assert cR == approx(0.56302, abs=5e-6)
    assert cR / th.wave_speed_T() == approx(0.91940, abs=5e-6)
    assert cR / th.wave_speed_T() == approx(th.CR_OVER_CT, abs=5e-6)
    # matscipy hard-codes c_R = 0.563 for k = a = m = 1
    assert cR == approx(0.563, abs=5e-4)
    # the paper's 0.9325 is the root for c_L = 2 c_T (notes 5.1)
    assert th.rayleigh_root(2.0, 1.0) == approx(th.PAPER_CR_OVER_CT, abs=5e-5)
    assert th.PAPER_CR_OVER_CT / th.CR_OVER_CT - 1 == approx(0.014, abs=1e-3)


def test_omega_max_from_brillouin_zone_scan():
    w2 = th.lattice_modes(th.brillouin_zone_grid(120))[0]
    assert w2.min() == approx(0.0, abs=1e-12)
    assert w2.max() == approx(6.0, rel=1e-9)
    assert np.sqrt(w2.max()) == approx(2.449, abs=5e-4)
    assert th.omega_max() == approx(2.449, abs=5e-4)
    # a finer off-lattice scan never exceeds 6 K/m
    rng = np.random.default_rng(0)
    k = rng.uniform(-8, 8, size=(20000, 2))
    assert th.lattice_modes(k)[0].max() <= 6.0 + 1e-12
    assert th.lattice_modes(k, K=2.0, m=0.5)[0].max() <= 24.0 + 1e-12


def test_long_wavelength_speeds_from_dispersion():
    # notes: the lattice dispersion at ka = 0.01 gives c_T = 0.612372 (true for k
    # along the bond axis y; along x the (ka)^2 lattice correction is 3e-6)
    w = np.sqrt(th.lattice_modes([0.0, 0.01])[0])
    assert w[0] / 0.01 == approx(0.612372, abs=5e-7)
    for direction in ([1.0, 0.0], [np.sqrt(0.5), np.sqrt(0.5)]):
        w = np.sqrt(th.lattice_modes(0.01 * np.array(direction))[0])
        assert w[0] / 0.01 == approx(0.61237, abs=5e-6)
        assert w[1] / 0.01 == approx(1.06066, abs=1e-5)
    # isotropic at long wavelength, dispersive (slower) at short wavelength
    w = np.sqrt(th.lattice_modes([0.0, 1.0])[0])
    assert w[0] < 0.99 * 0.61237


@pytest.mark.parametrize("axis", ["x", "y"])
def test_branch_formulas_match_dynamical_matrix(axis):
    k = np.linspace(0.05, 3.5, 40)
    kvec = np.stack([k, 0 * k] if axis == "x" else [0 * k, k], axis=-1)
    D = th.dynamical_matrix(kvec)
    iL, iT = (0, 1) if axis == "x" else (1, 0)
    assert np.allclose(D[:, 0, 1], 0.0, atol=1e-14)      # branches decouple
    assert np.allclose(th.branch_frequency_squared(k, axis, "L"), D[:, iL, iL])
    assert np.allclose(th.branch_frequency_squared(k, axis, "T"), D[:, iT, iT])


def test_bad_branch_rejected():
    with pytest.raises(ValueError, match="axis"):
        th.damped_wavenumber(0.1, axis="z")
    with pytest.raises(ValueError, match="branch"):
        th.paper_continuum_attenuation(0.1, branch="S")


@pytest.mark.parametrize("eta0", [0.5, 1.0, 2.0, 7.0])
@pytest.mark.parametrize("axis,branch", [("x", "L"), ("x", "T"), ("y", "L"), ("y", "T")])
def test_damped_wavenumber_solves_eigenproblem(axis, branch, eta0):
    omega = np.linspace(0.01, 0.99, 25) * th.omega_max()
    k = th.damped_wavenumber(omega, axis, branch, eta0=eta0)
    assert np.all(k.real > 0) and np.all(k.imag > 0)
    assert np.all(k.real <= np.pi / (0.5 if axis == "y" else np.sqrt(3) / 2) + 1e-12)
    target = omega**2 / (1 - 1j * omega * eta0)
    kvec = np.stack([k, 0 * k] if axis == "x" else [0 * k, k], axis=-1)
    eig = np.linalg.eigvals(th.dynamical_matrix(kvec))            # complex k
    assert np.min(np.abs(eig - target[:, None]), axis=1) == approx(0.0, abs=1e-10)
    # and the mode u ~ exp(i(kx - wt)) satisfies u'' + (eta0/K) w^2 u' + w^2 u = 0
    w2 = th.branch_frequency_squared(k, axis, branch)
    residual = -omega**2 - 1j * omega * eta0 * w2 + w2
    assert np.abs(residual) == approx(0.0, abs=1e-10)


def test_damped_wavenumber_acoustic_branch_and_undamped_limit():
    omega = np.array([0.01, 0.5, 1.0])
    k = th.damped_wavenumber(omega, "y", "T", eta0=0.0)
    assert np.allclose(k.imag, 0.0)
    assert k.real[0] == approx(0.01 / 0.61237, rel=1e-4)
    assert np.allclose(th.branch_frequency_squared(k.real, "y", "T"), omega**2)
    # above the band top (omega > omega_max) the undamped wave is evanescent
    for axis, branch in [("x", "L"), ("y", "L"), ("y", "T")]:
        k = th.damped_wavenumber(3.0, axis, branch, eta0=0.0)
        assert k.imag > 0.1
        assert th.branch_frequency_squared(k, axis, branch) == approx(9.0, abs=1e-12)


@pytest.mark.parametrize("eta0", [0.5, 1.0, 2.0])
@pytest.mark.parametrize("axis,branch", [("x", "L"), ("x", "T"), ("y", "L"), ("y", "T")])
def test_lattice_attenuation_approaches_paper_formula(axis, branch, eta0):
    omega = 0.05 * th.omega_max()
    exact = th.damped_wavenumber(omega, axis, branch, eta0=eta0).imag
    paper = th.paper_continuum_attenuation(omega, branch, eta0=eta0)
    assert exact == approx(paper, rel=0.02)
    # and the agreement improves as omega -> 0 (lattice corrections ~ (ka)^2)
    small = 0.005 * th.omega_max()
    err_small = th.damped_wavenumber(small, axis, branch, eta0=eta0).imag / \
        th.paper_continuum_attenuation(small, branch, eta0=eta0) - 1
    assert abs(err_small) < max(abs(exact / paper - 1) / 10, 1e-6)


def test_lattice_attenuation_departs_from_continuum_at_short_wavelength():
    omega = 0.9 * th.omega_max()
    exact = th.damped_wavenumber(omega, "x", "L", eta0=1.0).imag
    paper = th.paper_continuum_attenuation(omega, "L", eta0=1.0)
    assert abs(exact / paper - 1) > 0.1


def test_paper_attenuation_formula_shape():
    # alpha/omega peaks at omega = sqrt(3) (lambda+2mu)/(psi+2eta) = sqrt(3) K/eta0
    omega = np.linspace(0.01, 10, 200001)
    ratio = th.paper_continuum_attenuation(omega, eta0=1.0) / omega
    assert omega[np.argmax(ratio)] == approx(np.sqrt(3), rel=1e-3)
    # low frequency: alpha = eta k^2 / (2 rho c) form, alpha ~ omega^2
    w = 1e-3
    cL = th.wave_speed_L()
    assert th.paper_continuum_attenuation(w, eta0=1.0) == approx(w**2 / (2 * cL), rel=1e-5)


def test_temporal_damping_long_waves():
    # gamma_T = (3/16) eta0 k^2, gamma_L = (9/16) eta0 k^2 (K = m = a = 1)
    k = np.array([0.01, 0.0])
    s = th.damped_mode_roots(k, eta0=2.0)
    assert -s[0, 0].real == approx(3 / 16 * 2.0 * 1e-4, rel=1e-4)
    assert -s[1, 0].real == approx(9 / 16 * 2.0 * 1e-4, rel=1e-4)
    # roots satisfy s^2 + (eta0/K) w^2 s + w^2 = 0
    kk = np.random.default_rng(1).uniform(-4, 4, (50, 2))
    s = th.damped_mode_roots(kk, eta0=1.3)
    w2 = th.lattice_modes(kk)[0][..., None]
    assert np.abs(s**2 + 1.3 * w2 * s + w2).max() < 1e-10
    assert np.all(s.real <= 1e-14)


@pytest.mark.parametrize("eta0,percent", [(0.5, 0), (1.0, 33), (1.5, 72), (2.0, 86), (7.0, 99)])
def test_overdamped_fraction(eta0, percent):
    assert 100 * th.overdamped_fraction(eta0) == approx(percent, abs=0.5)


# --- section 1: stress of the affine state ----------------------------------

def test_affine_stress_uniaxial_strain():
    eps = 1e-3
    s = th.affine_node_stress([[eps, 0.0], [0.0, 0.0]])
    assert s[0, 0] / eps == approx(1.299, abs=5e-4)
    assert s[1, 1] / eps == approx(0.433, abs=5e-4)
    assert s[0, 1] == approx(0.0, abs=1e-15)
    # sigma_par - sigma_perp = -2 mu eps = -(sqrt3/2) K eps (notes section 3)
    assert (s[1, 1] - s[0, 0]) / eps == approx(-np.sqrt(3) / 2, rel=1e-12)
    shear = th.affine_node_stress([[0.0, eps], [eps, 0.0]])
    assert shear[0, 1] / eps == approx(2 * 0.4330, abs=1e-4)   # 2 mu eps_xy


# --- section 2: Griffith / Delta --------------------------------------------

def test_fracture_energy_and_toughness():
    assert th.fracture_energy(0.1) == approx(0.01, rel=1e-12)
    assert th.toughness(1.0) == approx(1.0746, abs=5e-5)
    assert th.toughness(0.1) == approx(0.1075, abs=5e-5)


@pytest.mark.parametrize("W,wphys,eps_c,eps_f,Uc", [
    (12, 9.53, 0.0402, 0.0426, 0.383),
    (25, 20.78, 0.0272, 0.0289, 0.566),
    (50, 42.44, 0.0190, 0.0202, 0.808),
])
def test_griffith_table(W, wphys, eps_c, eps_f, Uc):
    assert th.strip_width(W) == approx(wphys, abs=5e-3)
    assert th.griffith_strain(W, 0.1) == approx(eps_c, abs=5e-5)
    assert th.griffith_strain(W, 0.1, clamped=False) == approx(eps_f, abs=5e-5)
    assert th.griffith_opening(W, 0.1) == approx(Uc, abs=5e-4)
    assert th.griffith_opening(W, 0.1) == approx(2 * 0.1 * np.sqrt((W - 1) / 3), rel=1e-12)
    assert th.delta(eps_c, W, 0.1) == approx(1.0, abs=3e-3)


def test_delta_of_paper_runs():
    assert th.delta(0.03, 50, 0.1) == approx(1.58, abs=6e-3)   # 1.575, quoted '~1.58'
    assert th.delta(0.024, 50, 0.1) == approx(1.26, abs=5e-3)
    assert th.delta(0.028, 50, 0.1) == approx(1.47, abs=5e-3)
    assert th.delta(0.029, 12, 0.1) < 1.0          # the paper's collapse range
    # lateral-free grips lower G by 8/9
    ratio = th.strip_energy_release(0.03, 50, clamped=False) / th.strip_energy_release(0.03, 50)
    assert ratio == approx(8 / 9, rel=1e-12)
    # G = (3/4) K U^2 / ((N-1) a) with U = eps W_phys
    U = 0.03 * th.strip_width(50)
    assert th.strip_energy_release(0.03, 50) == approx(0.75 * U**2 / 49, rel=1e-12)


def test_collapse_intercept():
    # (eps^2 W)_0 = 2 K u_th^2 / (a (lambda + 2 mu)): 0.0154 (W physical), 0.0178 (N-1)
    for W in (12, 25, 50):
        assert th.griffith_strain(W) ** 2 * th.strip_width(W) == approx(0.0154, abs=5e-5)
        assert th.griffith_strain(W) ** 2 * (W - 1) == approx(0.0178, abs=5e-5)


# --- section 1: time-step limits --------------------------------------------

def test_verlet_limit():
    assert th.verlet_dt_crit_undamped() == approx(0.8165, abs=5e-5)
    assert th.verlet_dt_crit_undamped(K=4.0) == approx(0.8165 / 2, abs=5e-5)


@pytest.mark.parametrize("eta0,dt", [(0.0, 0.816), (0.5, 0.457), (1.0, 0.291),
                                     (1.5, 0.208), (2.0, 0.160), (7.0, 0.0475)])
def test_central_difference_limit(eta0, dt):
    assert th.central_difference_dt_crit(eta0) == approx(dt, rel=rel(3))


# --- section 3 rows / 5.5: Yoffe speed and crack-line field -----------------

def test_yoffe_speed():
    vY = th.yoffe_speed()
    assert vY / th.wave_speed_T() == approx(0.6284, abs=5e-5)
    assert vY / th.wave_speed_R() == approx(0.6835, abs=5e-5)
    assert vY / th.wave_speed_R() == approx(0.684, abs=5e-4)
    # c_L = 2 c_T: 0.673 c_T = 0.722 c_R
    assert th.yoffe_speed(2.0, 1.0) == approx(0.673, abs=5e-4)
    assert th.yoffe_speed(2.0, 1.0) / th.rayleigh_root(2.0, 1.0) == approx(0.722, abs=5e-4)


@pytest.mark.parametrize("frac,deg", [(0.6, 0.0), (0.7, 21.9), (0.8, 52.9), (0.85, 60.8), (0.9, 66.8)])
def test_hoop_stress_angle(frac, deg):
    theta = th.hoop_stress_max_angle(frac * th.wave_speed_R())
    assert np.degrees(theta) == approx(deg, abs=0.05)


def test_static_limit_of_dynamic_field():
    # v -> 0: Williams field, Sigma = cos(t/2)[1 -/+ sin(t/2) sin(3t/2)], sin cos cos
    t = np.linspace(-2.5, 2.5, 11)
    s11, s22, s12 = th.mode_I_angular_stress(t, 1e-4)
    c, s = np.cos(t / 2), np.sin(t / 2)
    assert np.allclose(s11, c * (1 - s * np.sin(1.5 * t)), atol=1e-6)
    assert np.allclose(s22, c * (1 + s * np.sin(1.5 * t)), atol=1e-6)
    assert np.allclose(s12, c * s * np.cos(1.5 * t), atol=1e-6)


def test_crack_line_ratio_table():
    table = [1.007, 1.029, 1.070, 1.134, 1.235, 1.395, 1.674, 2.240, 3.938]
    cR = th.wave_speed_R()
    got = [th.dynamic_crack_line_ratio(f * cR) for f in np.arange(1, 10) / 10]
    assert got == approx(table, abs=5e-4)
    assert th.dynamic_crack_line_ratio(0.0) == 1.0


# --- section 5: PMMA mapping and Table I ------------------------------------

def test_corrected_mapping_reproduces_continuum():
    rho, cT, eta, a, d = 1.2e3, 929.0, 0.05, 1e-6, 1e-3
    p = th.lattice_to_physical(rho, cT, eta, a, d)
    # the lattice with these parameters has the material's c_T, mu d, rho d, eta d
    assert th.wave_speed_T(p.K, p.m, a) == approx(cT, rel=1e-12)
    assert th.shear_modulus(p.K) == approx(rho * cT**2 * d, rel=1e-12)
    assert th.density(p.m, a) == approx(rho * d, rel=1e-12)
    assert th.viscous_eta(p.eta0) == approx(eta * d, rel=1e-12)
    q = th.paper_lattice_to_physical(rho, cT, eta, a, d)
    for good, bad in zip(p, q):
        assert good / bad == approx(4 / np.sqrt(3), rel=1e-12)
        assert good / bad == approx(2.309, abs=5e-4)
    # the paper's factors cancel in c_T and kinematic viscosity
    assert th.wave_speed_T(q.K, q.m, a) == approx(cT, rel=1e-12)
    assert q.eta0 / q.m == approx(p.eta0 / p.m, rel=1e-12)


def test_characteristic_length():
    assert th.characteristic_length() * 1e6 == approx(59.3, abs=0.05)
    assert th.characteristic_length(nu=0.0) * 1e6 == approx(49.8, abs=0.05)
    assert th.characteristic_length(f_t=129e6) * 1e6 == approx(60.2, abs=0.05)
    # 60.2 um needs E = 2.944 GPa ("2.94" in the notes)
    E_needed = 2.9e9 * 60.2e-6 / th.characteristic_length()
    assert E_needed / 1e9 == approx(2.94, abs=5e-3)


def test_table_I_consistency():
    t = th.PMMA_TABLE_I
    cgs = (t["kappa"] / 418.4) * (t["rho"] / 1e3) * (t["c_e"] / 4184.0)
    assert 1 / cgs == approx(633, abs=0.5)                 # not 6.3e3
    assert (t["kappa"] / (t["rho"] * t["c_e"])) * 1e4 == approx(0.0140, abs=5e-5)  # cm^2/s
    E, nu, rho = t["E"], t["nu"], t["rho"]
    cT = np.sqrt(E / (2 * (1 + nu)) / rho)
    assert cT == approx(929, abs=0.5)
    strain = th.rayleigh_root(cT * np.sqrt(2 * (1 - nu) / (1 - 2 * nu)), cT)
    stress = th.rayleigh_root(cT * np.sqrt(2 / (1 - nu)), cT)
    assert strain == approx(875, abs=0.5)
    assert stress == approx(859, abs=0.5)
    assert strain * np.sqrt(3.7e9 / E) == approx(t["c_R"], rel=0.01)   # needs E ~ 3.7 GPa
