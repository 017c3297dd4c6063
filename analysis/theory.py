"""Closed-form and semi-analytic theory of the damped triangular spring lattice.

Every physics formula of viscocrack lives here, so that the decks, the analysis
and the tests all use one source. Lattice units by default: K = m = a = 1, time
unit sqrt(m/K); every function takes K, m, a (and eta0 where relevant) as
keyword arguments. "2D" moduli are per unit thickness (force/length).

Orientation (the paper's): one bond direction along y. The three bond
directions are a*(0, 1), a*(sqrt(3)/2, 1/2), a*(sqrt(3)/2, -1/2).

References: ``reference/straight_cracks_paper.tex`` (Pla et al.) and
``reference/physics-notes.md`` (sections 1, 2, 5, 7), where the numbers tested
in ``tests/test_theory.py`` are quoted.
"""
import math
from typing import NamedTuple

import numpy as np
from scipy.optimize import brentq, minimize_scalar

SQRT3 = np.sqrt(3.0)

#: c_R / c_T for this lattice (c_L / c_T = sqrt(3)); see :func:`rayleigh_root`.
CR_OVER_CT = 0.91940
#: The value printed in the paper. It is the Rayleigh root for c_L/c_T = 2
#: (nu = 1/3 put into the 3D plane-strain relation), not for this lattice.
PAPER_CR_OVER_CT = 0.9325

#: PMMA constants of the paper's Table I, converted to SI.
PMMA_TABLE_I = {
    "c_e": 0.28 * 4184.0,    # specific heat, J/(kg K)   (0.28 cal/(g K))
    "kappa": 4.7e-3 * 418.4,  # thermal conductivity, W/(m K) (cal/(cm s K))
    "rho": 1.2e3,            # density, kg/m^3
    "E": 2.9e9,              # Young's modulus, Pa
    "nu": 0.401,             # Poisson ratio
    "G_F": 290.0,            # crack surface energy (fracture energy), N/m
    "f_t": 130e6,            # tensile strength, Pa
    "c_R": 989.0,            # Rayleigh speed, m/s (inconsistent, see notes 5.8)
}

BOND_DIRECTIONS = np.array([[0.0, 1.0], [SQRT3 / 2, 0.5], [SQRT3 / 2, -0.5]])
"""Unit bond vectors n_d; the bond vectors are a * n_d."""


# --- continuum constants -----------------------------------------------------

def area_per_node(a=1.0):
    """Area of the Voronoi cell of one node, sqrt(3) a^2 / 2 [length^2]."""
    return SQRT3 * a**2 / 2


def density(m=1.0, a=1.0):
    """2D mass density rho = m / area = 2 m / (sqrt(3) a^2) [mass/length^2]."""
    return m / area_per_node(a)


def lame_lambda(K=1.0):
    """2D Lame constant lambda = sqrt(3) K / 4 [force/length]."""
    return SQRT3 * K / 4


def shear_modulus(K=1.0):
    """2D shear modulus mu = sqrt(3) K / 4 (= lambda) [force/length]."""
    return SQRT3 * K / 4


def uniaxial_strain_modulus(K=1.0):
    """lambda + 2 mu = 3 sqrt(3) K / 4 [force/length] (P-wave modulus)."""
    return lame_lambda(K) + 2 * shear_modulus(K)


def youngs_modulus(K=1.0):
    """2D Young's modulus E_2D = 2 K / sqrt(3) = 8 mu / 3 [force/length]."""
    return 2 * K / SQRT3


def poisson_ratio():
    """2D Poisson ratio of the central-force triangular lattice, 1/3."""
    return 1.0 / 3.0


def viscous_eta(eta0=1.0):
    """Continuum shear viscosity eta = sqrt(3) eta0 / 4 [force time/length].

    The second viscous coefficient psi equals eta, so the viscous tensor is
    (eta0 / K) times the elastic one.
    """
    return SQRT3 * eta0 / 4


def wave_speed_L(K=1.0, m=1.0, a=1.0):
    """Longitudinal speed c_L = a sqrt(9K/8m) [length/time] (1.0607)."""
    return a * np.sqrt(9 * K / (8 * m))


def wave_speed_T(K=1.0, m=1.0, a=1.0):
    """Transverse speed c_T = a sqrt(3K/8m) [length/time] (0.6124)."""
    return a * np.sqrt(3 * K / (8 * m))


def rayleigh_root(c_L, c_T):
    """Rayleigh speed of an isotropic solid with wave speeds c_L > c_T.

    Solves (2 - x)^2 = 4 sqrt(1 - x) sqrt(1 - x c_T^2/c_L^2), x = (c_R/c_T)^2,
    for its root in (0, 1) with Brent's method.

    Returns
    -------
    float
        c_R, in the units of c_T.
    """
    r2 = (c_T / c_L) ** 2
    def rayleigh(x):
        return (2 - x) ** 2 - 4 * np.sqrt(1 - x) * np.sqrt(1 - x * r2)
    x = brentq(rayleigh, 1e-9, 1 - 1e-12, xtol=1e-15)
    return c_T * np.sqrt(x)


def wave_speed_R(K=1.0, m=1.0, a=1.0):
    """Rayleigh speed of the lattice, 0.91940 c_T = 0.5630 [length/time]."""
    return rayleigh_root(wave_speed_L(K, m, a), wave_speed_T(K, m, a))


# --- lattice dynamics --------------------------------------------------------

def omega_max(K=1.0, m=1.0):
    """Largest phonon angular frequency sqrt(6 K/m) [1/time]."""
    return math.sqrt(6.0 * K / m)


def dynamical_matrix(k, K=1.0, m=1.0, a=1.0):
    """D(k) = (K/m) sum_d 2 (1 - cos k.d) n_d n_d^T [1/time^2].

    Parameters
    ----------
    k : array_like, shape (..., 2)
        Wave vectors [1/length]; complex values are allowed (analytic
        continuation, used for damped waves).

    Returns
    -------
    ndarray, shape (..., 2, 2)
    """
    k = np.asarray(k)
    phase = a * k @ BOND_DIRECTIONS.T                       # (..., 3)
    nn = np.einsum("di,dj->dij", BOND_DIRECTIONS, BOND_DIRECTIONS)
    return (K / m) * np.einsum("...d,dij->...ij", 2 * (1 - np.cos(phase)), nn)


def lattice_modes(k, K=1.0, m=1.0, a=1.0):
    """Eigenvalues w^2 [1/time^2] (ascending) and eigenvectors of D(k), real k.

    Returns ``(w2, vectors)`` with shapes (..., 2) and (..., 2, 2); column j
    of ``vectors[...]`` is the polarisation of ``w2[..., j]``.
    """
    return np.linalg.eigh(dynamical_matrix(np.asarray(k, float), K, m, a))


def brillouin_zone_grid(n=120, a=1.0):
    """n x n wave vectors filling one reciprocal cell uniformly [1/length].

    The grid (fractions i/n of the reciprocal basis) contains Gamma and, for
    even n, the M points, so BZ averages and the band maximum are sampled.
    """
    real_basis = a * np.array([[0.0, 1.0], [SQRT3 / 2, 0.5]])
    recip = 2 * np.pi * np.linalg.inv(real_basis).T         # rows b1, b2
    f = np.arange(n) / n
    f1, f2 = np.meshgrid(f, f, indexing="ij")
    return (f1[..., None] * recip[0] + f2[..., None] * recip[1]).reshape(-1, 2)


# Along x and along y both branches decouple (x: L = D_xx, T = D_yy; y: the
# reverse). With z = cos(beta k a), w^2 m/K = c0 + c1 z + c2 z^2, where
# beta = 1/2 along y (rows a/2 apart) and sqrt(3)/2 along x.
_BRANCHES = {
    ("y", "T"): (0.5, (3.0, -3.0, 0.0)),    # 3 (1 - cos(ka/2))
    ("y", "L"): (0.5, (5.0, -1.0, -4.0)),   # 2 (1 - cos ka) + 1 - cos(ka/2)
    ("x", "L"): (SQRT3 / 2, (3.0, -3.0, 0.0)),  # 3 (1 - cos(sqrt3 ka/2))
    ("x", "T"): (SQRT3 / 2, (1.0, -1.0, 0.0)),  # 1 - cos(sqrt3 ka/2)
}


def _branch(axis, branch):
    try:
        return _BRANCHES[(axis, branch)]
    except KeyError:
        raise ValueError(f"axis must be 'x' or 'y' and branch 'L' or 'T', "
                         f"got axis={axis!r}, branch={branch!r}") from None


def branch_frequency_squared(k, axis="y", branch="T", K=1.0, m=1.0, a=1.0):
    """Closed-form w^2(k) [1/time^2] of one branch for k along a lattice axis.

    ``k`` (scalar wavenumber [1/length], complex allowed) is along ``axis``;
    ``branch`` is 'L' (polarised along k) or 'T' (perpendicular).
    """
    beta, (c0, c1, c2) = _branch(axis, branch)
    z = np.cos(beta * a * np.asarray(k))
    return (K / m) * (c0 + c1 * z + c2 * z**2)


def damped_wavenumber(omega, axis="y", branch="T", eta0=1.0, K=1.0, m=1.0, a=1.0):
    """Complex wavenumber of a wave driven at real frequency omega >= 0.

    A mode exp(i(k x - omega t)) of u'' + (eta0/K) w^2 u' + w^2 u = 0 needs
    w^2(k) = omega^2 / (1 - i omega eta0/K). The branch formula is a
    polynomial in z = cos(beta k a) (see :func:`branch_frequency_squared`),
    so its complex root is found exactly: the root z continuous with z = 1 at
    omega = 0 (the acoustic branch), then k = arccos(z) / (beta a).

    Returns
    -------
    complex ndarray
        k [1/length] with Re k the wavenumber (first zone) and Im k >= 0 the
        spatial amplitude attenuation alpha(omega).
    """
    beta, (c0, c1, c2) = _branch(axis, branch)
    omega = np.asarray(omega, float)
    target = (m / K) * omega**2 / (1 - 1j * omega * eta0 / K)
    if c2 == 0.0:
        z = (target - c0) / c1
    else:   # root -> 1 as target -> 0; principal sqrt keeps it continuous
        z = (-c1 - np.sqrt(c1**2 - 4 * c2 * (c0 - target))) / (2 * c2)
    z = z + 0j
    k = np.arccos(z) / (beta * a)
    # eta0 > 0 gives Im z < 0, hence Im k > 0. Undamped (real target), k* is
    # a root too: above the band pick the evanescent one decaying along +axis.
    return np.where((target.imag == 0) & (k.imag < 0), np.conj(k), k)


def paper_continuum_attenuation(omega, branch="L", eta0=1.0, K=1.0, m=1.0, a=1.0):
    """The paper's continuum attenuation alpha(omega) [1/length], Eq. e:atenvso.

    alpha = omega sqrt(rho/2) [1/sqrt(M^2 + V^2 omega^2)
                               - M/(M^2 + V^2 omega^2)]^(1/2),
    with M = lambda + 2 mu, V = psi + 2 eta for longitudinal waves (the
    paper's case); branch 'T' uses M = mu, V = eta. Valid at long wavelength
    only (k a << 1): the lattice dispersion is ignored. Compare
    :func:`damped_wavenumber` (its imaginary part), which is exact.
    """
    if branch == "L":
        M, V = uniaxial_strain_modulus(K), 3 * viscous_eta(eta0)
    elif branch == "T":
        M, V = shear_modulus(K), viscous_eta(eta0)
    else:
        raise ValueError(f"branch must be 'L' or 'T', got {branch!r}")
    omega = np.asarray(omega, float)
    s = M**2 + V**2 * omega**2
    return omega * np.sqrt(density(m, a) / 2) * np.sqrt(1 / np.sqrt(s) - M / s)


def damped_mode_roots(k, eta0=1.0, K=1.0, m=1.0, a=1.0):
    """Temporal roots s of s^2 + (eta0/K) w^2 s + w^2 = 0 for real k [1/time].

    A mode u ~ exp(s t); Re s < 0 is the decay rate. For k of shape (..., 2)
    returns shape (..., 2 branches, 2 roots), roots ordered (+, -) in
    s = -g +/- sqrt(g^2 - w^2), g = eta0 w^2 / (2K). Long waves decay at
    g_T = 3 eta0 k^2 a^2/(16 m), g_L = 9 eta0 k^2 a^2/(16 m).
    """
    w2 = np.clip(lattice_modes(k, K, m, a)[0], 0.0, None)
    g = eta0 * w2 / (2 * K)
    root = np.sqrt(g**2 - w2 + 0j)
    return np.stack([-g + root, -g - root], axis=-1)


def overdamped_fraction(eta0=1.0, K=1.0, m=1.0, a=1.0, n=240):
    """Fraction of Brillouin-zone modes (both branches) with w > 2K/eta0.

    Sampled on :func:`brillouin_zone_grid` with n x n points.
    """
    if eta0 <= 0:
        return 0.0
    w2 = lattice_modes(brillouin_zone_grid(n, a), K, m, a)[0]
    return float(np.mean(w2 > (2 * K / eta0) ** 2))


# --- fracture ----------------------------------------------------------------

def fracture_energy(u_th=0.1, K=1.0, a=1.0):
    """Gamma = K u_th^2 / a [energy/length]: 2 bonds per length a, each
    storing K u_th^2 / 2 at breaking (both crack faces together)."""
    return K * u_th**2 / a


def strip_width(W, a=1.0):
    """Physical width W_phys = (W - 1) sqrt(3) a / 2 of a strip of W node
    columns [length]."""
    return (np.asarray(W, float) - 1) * SQRT3 * a / 2


def strip_energy_release(eps, W, K=1.0, a=1.0, clamped=True):
    """Energy release rate of a long crack in a strip under fixed grips.

    G = (1/2) M eps^2 W_phys [energy/length], M = lambda + 2 mu for grips
    clamped laterally (uniaxial strain far ahead), M = E_2D if the grips
    leave lateral motion free (uniaxial stress; 8/9 of the clamped G).
    """
    M = uniaxial_strain_modulus(K) if clamped else youngs_modulus(K)
    return 0.5 * M * np.asarray(eps, float) ** 2 * strip_width(W, a)


def delta(eps, W, u_th=0.1, K=1.0, a=1.0, clamped=True):
    """Loading parameter Delta = sqrt(G / Gamma) (Marder-Gross), dimensionless."""
    G = strip_energy_release(eps, W, K, a, clamped)
    return np.sqrt(G / fracture_energy(u_th, K, a))


def griffith_strain(W, u_th=0.1, K=1.0, a=1.0, clamped=True):
    """Strain eps_G at which Delta = 1 (G = Gamma), dimensionless."""
    M = uniaxial_strain_modulus(K) if clamped else youngs_modulus(K)
    return np.sqrt(2 * fracture_energy(u_th, K, a) / (M * strip_width(W, a)))


def griffith_opening(W, u_th=0.1, K=1.0, a=1.0):
    """Griffith grip opening U_c = eps_G W_phys = 2 u_th sqrt((W-1)/3) [length]
    (clamped grips)."""
    return griffith_strain(W, u_th, K, a) * strip_width(W, a)


def toughness(u_th=0.1, K=1.0, a=1.0):
    """Static toughness K_Ic = sqrt(E_2D Gamma) [force/length^(1/2)]."""
    return np.sqrt(youngs_modulus(K) * fracture_energy(u_th, K, a))


def affine_node_stress(strain, K=1.0, a=1.0):
    """Virial stress of a bulk node under a uniform strain tensor (2 x 2).

    sigma = (1/A) sum over the 3 bond directions of K a^2 (n.eps.n) n n^T
    [force/length], with A = :func:`area_per_node`; tension positive.
    """
    eps = np.asarray(strain, float)
    sn = np.einsum("di,ij,dj->d", BOND_DIRECTIONS, eps, BOND_DIRECTIONS)
    nn = np.einsum("di,dj->dij", BOND_DIRECTIONS, BOND_DIRECTIONS)
    return K * a**2 * np.einsum("d,dij->ij", sn, nn) / area_per_node(a)


# --- time-step limits --------------------------------------------------------

def verlet_dt_crit_undamped(K=1.0, m=1.0):
    """Velocity-Verlet stability limit without damping, 2/omega_max [time]
    (0.8165 sqrt(m/K))."""
    return 2 / omega_max(K, m)


def central_difference_dt_crit(eta0=1.0, K=1.0, m=1.0):
    """Standard central-difference bound with stiffness-proportional damping.

    dt_c = (2/w_max) (sqrt(1 + xi^2) - xi), xi = eta0 w_max / (2K) [time].
    A guideline only: how LAMMPS evaluates the velocity-dependent force
    (half-step velocities) changes the exact limit, which is derived for the
    implemented integrators elsewhere.
    """
    w = omega_max(K, m)
    xi = eta0 * w / (2 * K)
    return (2 / w) * (np.sqrt(1 + xi**2) - xi)


# --- steady dynamic mode-I crack (Freund / Yoffe) ----------------------------

def _speeds(c_L, c_T):
    """Default to the lattice's wave speeds (lattice units)."""
    return (wave_speed_L() if c_L is None else c_L,
            wave_speed_T() if c_T is None else c_T)


def mode_I_angular_stress(theta, v, c_L=None, c_T=None):
    """Angular functions of the steady dynamic mode-I singular field (Freund).

    sigma_ij = K_I / sqrt(2 pi r) * Sigma_ij(theta, v), with x1 along the
    crack motion and theta measured from it; normalised so Sigma_22 = 1 on the
    crack line ahead of the tip. Default speeds: the lattice's c_L, c_T.

    Returns
    -------
    (Sigma_11, Sigma_22, Sigma_12) : arrays like theta, dimensionless
    """
    c_L, c_T = _speeds(c_L, c_T)
    th = np.asarray(theta, float)
    ad, as_ = np.sqrt(1 - (v / c_L) ** 2), np.sqrt(1 - (v / c_T) ** 2)
    D = 4 * ad * as_ - (1 + as_**2) ** 2

    def polar(alpha, c):       # r_c / r = gamma, half angle of the scaled point
        gamma = np.sqrt(1 - (v * np.sin(th) / c) ** 2)
        half = 0.5 * np.arctan2(alpha * np.sin(th), np.cos(th))
        return np.cos(half) / np.sqrt(gamma), np.sin(half) / np.sqrt(gamma)

    cd, sd = polar(ad, c_L)
    cs, ss = polar(as_, c_T)
    s11 = ((1 + as_**2) * (1 + 2 * ad**2 - as_**2) * cd - 4 * ad * as_ * cs) / D
    s22 = (4 * ad * as_ * cs - (1 + as_**2) ** 2 * cd) / D
    s12 = 2 * ad * (1 + as_**2) * (sd - ss) / D
    return s11, s22, s12


def _hoop(theta, v, c_L, c_T):
    s11, s22, s12 = mode_I_angular_stress(theta, v, c_L, c_T)
    s, c = np.sin(theta), np.cos(theta)
    return s11 * s**2 + s22 * c**2 - 2 * s12 * s * c


def yoffe_speed(c_L=None, c_T=None):
    """Speed at which the hoop-stress maximum leaves theta = 0 (Yoffe).

    Root of d^2 sigma_thetatheta / d theta^2 at theta = 0 (the hoop stress is
    even in theta). For this lattice 0.6284 c_T = 0.6835 c_R [length/time].
    """
    c_L, c_T = _speeds(c_L, c_T)
    h = 1e-3
    def curvature(v):
        return _hoop(h, v, c_L, c_T) - _hoop(0.0, v, c_L, c_T)
    return brentq(curvature, 0.3 * c_T, rayleigh_root(c_L, c_T) * (1 - 1e-6),
                  xtol=1e-12)


def hoop_stress_max_angle(v, c_L=None, c_T=None):
    """Angle theta in [0, pi) [rad] of the largest hoop stress at speed v."""
    c_L, c_T = _speeds(c_L, c_T)
    grid = np.linspace(0.0, 0.95 * np.pi, 400)
    i = int(np.argmax(_hoop(grid, v, c_L, c_T)))
    if i == 0:
        return 0.0
    res = minimize_scalar(lambda t: -_hoop(t, v, c_L, c_T), method="bounded",
                          bounds=(grid[i - 1], grid[i + 1]),
                          options={"xatol": 1e-10})
    return float(res.x)


def dynamic_crack_line_ratio(v, c_L=None, c_T=None):
    """sigma_parallel / sigma_perp of the singular field ahead of a crack at v.

    Equals 1 for v -> 0 and grows without bound as v -> c_R (1.070 at 0.3 c_R,
    1.395 at 0.6 c_R). Dimensionless.
    """
    if v == 0:
        return 1.0
    s11, s22, _ = mode_I_angular_stress(0.0, v, c_L, c_T)
    return float(s11 / s22)


# --- mapping to physical units (PMMA) ----------------------------------------

class LatticeParameters(NamedTuple):
    """Lattice parameters of a physical sheet: m [kg], K [N/m], eta0 [N s/m]."""
    m: float
    K: float
    eta0: float


def lattice_to_physical(rho, c_T, eta, a, d):
    """Lattice parameters (m, K, eta0) that represent a physical sheet.

    Corrected relations (node area sqrt(3) a^2 / 2): m = (sqrt(3)/2) rho a^2 d,
    mu d = sqrt(3) K / 4 with mu = rho c_T^2, eta d = sqrt(3) eta0 / 4.

    Parameters
    ----------
    rho : density [kg/m^3];  c_T : transverse speed [m/s];
    eta : shear viscosity [Pa s];  a : lattice spacing [m];  d : thickness [m]
    """
    m = (SQRT3 / 2) * rho * a**2 * d
    K = 4 * rho * c_T**2 * d / SQRT3
    eta0 = 4 * eta * d / SQRT3
    return LatticeParameters(m, K, eta0)


def paper_lattice_to_physical(rho, c_T, eta, a, d):
    """The paper's relations m = 3 rho a^2 d/8, K = 8 c_T^2 m/(3 a^2),
    eta0 = eta d; each is 4/sqrt(3) too small. For comparison only."""
    m = 3 * rho * a**2 * d / 8
    return LatticeParameters(m, 8 * c_T**2 * m / (3 * a**2), eta * d)


def characteristic_length(E=PMMA_TABLE_I["E"], G_F=PMMA_TABLE_I["G_F"],
                          f_t=PMMA_TABLE_I["f_t"], nu=PMMA_TABLE_I["nu"]):
    """l_ch = E G_F / ((1 - nu^2) f_t^2) [m]; Table I gives 59.3 um (the
    paper prints 60.2 um)."""
    return E * G_F / ((1 - nu**2) * f_t**2)
