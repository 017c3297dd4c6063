"""Lattice dispersion of the damped triangular lattice along a lattice axis (y), with
and without the time step of an integrator: complex wavenumbers k(omega) of the
continuum and of the lattice, temporal roots of one mode, the group-velocity speed of
a Gaussian pulse, the evanescent near-field root, and Prony's method for a sampled
two-term recurrence.  Pure numpy; the waves scene
(:mod:`viscocrack.workflows.waves`) measures all of these in LAMMPS.

Lattice units K = m = a = 1, time sqrt(m/K); along y the L and T branches decouple
(:func:`viscocrack.analysis.theory.branch_frequency_squared`).
"""

from __future__ import annotations

import math

import numpy as np

from . import stability, theory

__all__ = [
    "AXIS",
    "paper_omega_max",
    "continuum_wavenumber",
    "lattice_wavenumber",
    "discrete_damped_wavenumber",
    "discrete_mode_roots",
    "pulse_centroid_speed",
    "evanescent_wavenumber",
    "order_roots",
    "prony_roots",
]

#: the axis every wave here runs along (the paper's orientation: a lattice axis)
AXIS = "y"


def paper_omega_max(eta0: float = 1.0, K: float = 1.0) -> float:
    """Frequency of the maximum of alpha/omega in the paper's continuum formula,
    omega_max = sqrt(3) M/V [1/time].

    M/V = (lambda + 2 mu)/(psi + 2 eta) = mu/eta = K/eta0 for this lattice, so both
    branches give sqrt(3) K/eta0 (1.732 for eta0 = 1).  This is the paper's unit of
    frequency in its attenuation figure, not the lattice's top phonon frequency
    sqrt(6 K/m).
    """
    if not eta0 > 0:
        raise ValueError(f"eta0 = {eta0} is out of range: need eta0 > 0")
    return math.sqrt(3.0) * K / eta0


def _continuum_MV(branch, eta0, K):
    if branch == "L":
        return theory.uniaxial_strain_modulus(K), 3 * theory.viscous_eta(eta0)
    if branch == "T":
        return theory.shear_modulus(K), theory.viscous_eta(eta0)
    raise ValueError(f"branch must be 'L' or 'T', got {branch!r}")


def continuum_wavenumber(omega, branch="L", eta0=1.0, K=1.0, m=1.0, a=1.0):
    """Complex wavenumber of the viscous continuum, k = omega sqrt(rho/(M - i omega V)).

    M = lambda + 2 mu, V = psi + 2 eta (branch 'L') or M = mu, V = eta ('T'); Im k is
    the paper's alpha (Eq. e:atenvso, :func:`theory.paper_continuum_attenuation`) and
    Re k its dispersion (the same formula with the sign in the bracket changed).
    """
    M, V = _continuum_MV(branch, eta0, K)
    omega = np.asarray(omega, float)
    return omega * np.sqrt(theory.density(m, a) / (M - 1j * omega * V))


def _driven_target(omega, dt, eta0, integrator, K=1.0):
    """w^2 [1/time^2] of the lattice mode that responds at real frequency omega.

    dt = 0: the equation of motion, w^2 = omega^2/(1 - i omega eta0/K).  Otherwise
    the integrator's recurrence with z = exp(-i omega dt) per step:
    verlet (half-step damping)  w^2 (h^2 + E h (1 - 1/z)) = 2 - z - 1/z;
    verlet_predict              w^2 (h^2 + E h (3/2 - 2/z + 1/(2 z^2))) = 2 - z - 1/z
                                (the damping on v(n-1/2) + dt/2 a(n-1));
    heun                      z = R(h lambda), R(x) = 1 + x + x^2/2, with lambda a
                              root of lambda^2 + E w^2 lambda + w^2 = 0.
    """
    omega = np.asarray(omega, float)
    E = eta0 / K
    if dt == 0:
        return omega**2 / (1 - 1j * omega * E)
    h = float(dt)
    z = np.exp(-1j * omega * h)
    if integrator == "verlet":
        w2 = (2 - z - 1 / z) / (h * h + E * h * (1 - 1 / z))
    elif integrator == "verlet_predict":
        w2 = (2 - z - 1 / z) / (h * h + E * h * (1.5 - 2 / z + 0.5 / (z * z)))
    elif integrator == "heun":
        lam = (-1 + np.sqrt(2 * z - 1)) / h
        w2 = -lam**2 / (1 + E * lam)
    else:
        raise ValueError(f"integrator must be 'verlet', 'verlet_predict' or 'heun', "
                         f"got {integrator!r}")
    return w2


def lattice_wavenumber(target, branch="L", guess=None, K=1.0, m=1.0, a=1.0):
    """Complex k along y with :func:`theory.branch_frequency_squared` (k) = target.

    Newton's method from ``guess`` (default: the acoustic root of the exact
    continuous-time dispersion for a matching frequency), so that the root stays on
    the acoustic branch.  ``target`` is a complex w^2 [1/time^2].
    """
    target = complex(target)
    k = complex(guess if guess is not None else np.sqrt(target) / theory.wave_speed_T(K, m, a))
    for _ in range(60):
        f = complex(theory.branch_frequency_squared(k, AXIS, branch, K, m, a)) - target
        dk = 1e-7 * max(1.0, abs(k))
        df = (complex(theory.branch_frequency_squared(k + dk, AXIS, branch, K, m, a))
              - complex(theory.branch_frequency_squared(k - dk, AXIS, branch, K, m, a))) / (2 * dk)
        step = f / df
        k -= step
        if abs(step) < 1e-15 * max(1.0, abs(k)):
            break
    return k


def discrete_damped_wavenumber(omega, branch="L", eta0=1.0, dt=0.0, integrator="verlet",
                               K=1.0, m=1.0, a=1.0):
    """The exact damped lattice dispersion k(omega) of the time-stepped lattice.

    As :func:`theory.damped_wavenumber` (returned for dt = 0), but the mode's w^2 is
    the one the integrator's recurrence needs to respond at omega
    (:func:`_driven_target`), so that the measured k can be compared with no dt
    error.  Returns a complex scalar, Im k = alpha [1/length].
    """
    k0 = complex(theory.damped_wavenumber(omega, AXIS, branch, eta0, K, m, a))
    if dt == 0:
        return k0
    return lattice_wavenumber(_driven_target(omega, dt, eta0, integrator, K), branch,
                              guess=k0, K=K, m=m, a=a)


def order_roots(s) -> np.ndarray:
    """Roots ordered by decreasing Re s (the slowest decay first), then by decreasing Im s."""
    s = np.asarray(s, complex)
    return s[np.lexsort((-np.round(s.imag, 12), -np.round(s.real, 12)))]


def discrete_mode_roots(k, branch="L", eta0=0.0, dt=0.0, integrator="verlet", K=1.0, m=1.0, a=1.0):
    """Temporal roots s [1/time] of the mode (0, k) of one branch, per integrator.

    dt = 0: the roots of s^2 + (eta0/K) w^2 s + w^2 = 0 (as
    :func:`theory.damped_mode_roots`); otherwise s = ln(z)/dt with z the nonzero
    two largest roots of :func:`stability.characteristic_polynomial`.  Ordered by decreasing
    Re s (the slowest decay first), then by decreasing Im s.
    """
    w2 = float(np.real(theory.branch_frequency_squared(k, AXIS, branch, K, m, a)))
    if dt == 0:
        g = eta0 * w2 / (2 * K)
        r = np.sqrt(complex(g * g - w2))
        s = np.array([-g + r, -g - r])
    else:
        coeffs = stability.characteristic_polynomial(integrator,
                                                     math.sqrt(w2), dt, eta0, K, m)
        # the mode's two roots: the largest (Verlet's third root is 0, predicted
        # Verlet's a small spurious one, -sigma/2 over the product of the two)
        z = np.roots(coeffs)
        z = z[np.argsort(-np.abs(z))][:2]
        s = np.log(z.astype(complex)) / dt
    return order_roots(s)


def _group_velocity(k, branch, K=1.0, m=1.0, a=1.0):
    k = np.asarray(k, float)
    w = lambda q: np.sqrt(np.real(theory.branch_frequency_squared(q, AXIS, branch, K, m, a)))  # noqa: E731
    h = 1e-6
    return (w(k + h) - w(np.maximum(k - h, 0.0))) / (k + h - np.maximum(k - h, 0.0))


def pulse_centroid_speed(branch="L", width=4.0, launch_speed=None, K=1.0, m=1.0, a=1.0):
    """Speed of the centroid of u^2 of the deck's Gaussian pulse [length/time].

    With u_k ~ exp(-k^2 w^2/2) and v = -c du/dY, component k moves right with
    amplitude r = (1 + c k/w(k))/2 and left with l = (1 - c k/w(k))/2; the centroid
    of u^2 moves at sum |u_k|^2 (r^2 - l^2) v_g(k) / sum |u_k|^2 (r^2 + l^2), v_g the
    group velocity of the branch.  Long pulses give c_L or c_T.
    """
    c = launch_speed if launch_speed is not None else (
        theory.wave_speed_L(K, m, a) if branch == "L" else theory.wave_speed_T(K, m, a))
    k = np.linspace(1e-6, min(2 * np.pi / a, 12.0 / width), 20001)
    wk = np.sqrt(np.real(theory.branch_frequency_squared(k, AXIS, branch, K, m, a)))
    weight = np.exp(-(k * width) ** 2)
    r, l = (1 + c * k / wk) / 2, (1 - c * k / wk) / 2
    vg = _group_velocity(k, branch, K, m, a)
    return float(np.sum(weight * (r**2 - l**2) * vg) / np.sum(weight * (r**2 + l**2)))


def prony_roots(q, stride: int) -> np.ndarray:
    """The two per-step roots z of a sampled two-term recurrence (Prony's method).

    ``q`` is sampled every ``stride`` steps; q_{j+1} = a q_j + b q_{j-1} is fitted by
    least squares, zeta^2 - a zeta - b = 0 solved, and z = zeta^(1/stride) taken on
    the principal branch (the stride must keep |arg zeta| < pi).  Returns the roots
    ordered by decreasing |z|.
    """
    q = np.asarray(q, float)
    A = np.stack([q[1:-1], q[:-2]], axis=1)
    (a, b), *_ = np.linalg.lstsq(A, q[2:], rcond=None)
    zeta = np.roots([1.0, -a, -b]).astype(complex)
    z = np.exp(np.log(zeta) / stride)
    return z[np.argsort(-np.abs(z))]


def _branch_z_polynomial(branch, K=1.0, m=1.0, a=1.0):
    """Coefficients (c2, c1, c0) of w^2 = c2 z^2 + c1 z + c0, z = cos(k a/2), along y."""
    z = np.array([-1.0, 0.0, 1.0])
    w2 = np.real(theory.branch_frequency_squared(2 * np.arccos(z) / a, AXIS, branch, K, m, a))
    return np.polyfit(z, w2, 2)


def evanescent_wavenumber(k_acoustic: complex, branch="L", K=1.0, m=1.0, a=1.0):
    """The second root k (Im k > 0) at the frequency of ``k_acoustic``, or None.

    Along y, w^2 is quadratic in z = cos(k a/2) for the L branch (linear for T), so
    at a given frequency the second root has z2 = -c1/c2 - z1.  For L it lies near
    the zone boundary with Im k of 1.2-1.4/a: a near field next to a source.
    """
    c2, c1, _ = _branch_z_polynomial(branch, K, m, a)
    if abs(c2) < 1e-12:
        return None
    z2 = -c1 / c2 - np.cos(k_acoustic * a / 2)
    k2 = 2 * np.arccos(complex(z2)) / a
    return k2 if k2.imag > 0 else -k2
